"""The simulation read through the measurement's own noise: a peak-to-peak of a noisy record
exceeds the motion's, so the simulated travel is compared as the transducer would read it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from validation.metrics import peak_to_peak
from validation.shaker import as_read


def test_the_simulated_travel_is_read_through_the_transducers_noise():
    """EM6's size of motion (11 mm peak to peak, here a slowly modulated sine) read by a 0.05 mm
    transducer: the noise's extremes near the peaks add to the measured travel, so the exactly
    right model's noise-free travel falls short by that share; read the same way it agrees to
    within a third of it (two independent noise draws differ in their extremes)."""
    t = np.arange(180_000) / 1000.0  # s, at 1 kHz
    rng = np.random.default_rng(3)
    motion = 0.0055 * np.sin(2 * np.pi * 2.0 * t) * (1 + 0.05 * np.sin(2 * np.pi * 0.01 * t))
    measured = motion + rng.normal(0.0, 5e-5, t.size)
    read, sigma, share = as_read(motion, measured, Path("run.mcap"))
    assert abs(sigma / 5e-5 - 1) < 0.1  # the noise as the recording shows it
    clean_error = peak_to_peak(motion) / peak_to_peak(measured) - 1
    read_error = peak_to_peak(read) / peak_to_peak(measured) - 1
    assert clean_error < -0.004  # the noise-free simulation is short by the noise's share
    assert abs(read_error) < abs(clean_error) / 3, (clean_error, read_error)
    assert share == np.float64(share) and abs(share - (1 - peak_to_peak(motion) / peak_to_peak(read))) < 1e-12
    again = as_read(motion, measured, Path("run.mcap"))[0]
    assert np.array_equal(read, again)  # seeded by the file: the same inputs give the same figures


def test_the_noise_is_estimated_beside_a_fast_motion_at_a_labs_rate():
    """A 5 Hz, 5 mm motion at 200 Hz: its second differences carry as much motion as noise (the
    estimate 25 % high); the fourth, which the comparison uses, give the 0.05 mm within 5 %."""
    t = np.arange(36_000) / 200.0
    measured = 0.005 * np.sin(2 * np.pi * 5.0 * t) + np.random.default_rng(1).normal(0.0, 5e-5, t.size)
    sigma = as_read(np.zeros_like(t), measured, Path("lab.mcap"))[1]
    assert abs(sigma / 5e-5 - 1) < 0.05, sigma
