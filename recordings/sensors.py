"""The virtual rig's sensor chain: anti-alias filter, sampling, offset, noise, 16-bit conversion.

A true signal at the plant's rate (an integer multiple of the recording's) passes a 4th-order
Butterworth low-pass at 0.4·fs (causal, as an analogue filter is, applied to every channel alike),
is sampled at fs, gets a constant offset and white noise, and is converted to 16 bits over the
sensor's range. Each stage can be switched off (:class:`SensorEffects`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

BITS = 16
AA_ORDER = 4
AA_CUTOFF = 0.4  # of the recording's sample rate


@dataclass(frozen=True)
class Sensor:
    """One transducer, figures in SI."""

    noise_rms: float  # white noise at the output
    offset_max: float  # the offset is drawn once per run, uniform in ±offset_max
    range_lo: float  # conversion range
    range_hi: float
    relative_noise: float = 0.0  # noise as a fraction of the reading (flow meter)

    @property
    def lsb(self) -> float:
        """One step of the converter."""
        return (self.range_hi - self.range_lo) / 2**BITS


# Figures from DESIGN.md §The virtual rig ("typical sensor figures to start from"), stated in
# docs/recordings.md: accelerometers 0.01 m/s² r.m.s. noise and up to 0.03 m/s² offset,
# displacement 0.05 mm, load cell 1 N, pressure 500 Pa, flow meter 1 % of reading.
SENSORS: dict[str, Sensor] = {
    "a_platform": Sensor(0.01, 0.03, -40.0, 40.0),
    "a_seat": Sensor(0.01, 0.03, -40.0, 40.0),
    "x_platform": Sensor(5e-5, 0.0, -0.15, 0.15),
    "z": Sensor(5e-5, 0.0, 0.0, 0.3),
    "h_as": Sensor(5e-5, 0.0, 0.0, 0.2),
    "s_d": Sensor(5e-5, 0.0, -0.1, 0.1),
    "v_d": Sensor(1e-3, 0.0, -2.0, 2.0),
    "F": Sensor(1.0, 0.0, -10000.0, 10000.0),
    "F_d": Sensor(1.0, 0.0, -20000.0, 20000.0),
    "p_as": Sensor(500.0, 0.0, 0.0, 1.2e6),
    "p_add": Sensor(500.0, 0.0, 0.0, 1.2e6),
    "mdot": Sensor(0.0, 0.0, -0.02, 0.02, relative_noise=0.01),
}
# the friction test's own short-stroke transducer ("the displacement sensor was installed", §3.4,
# Fig. 5a): ±10 mm about ride height, a tenth of the long-stroke sensor's noise
SHORT_STROKE_Z = Sensor(5e-6, 0.0, 0.124, 0.144)


@dataclass(frozen=True)
class SensorEffects:
    """Which stages of the chain act (all of them on a realistic rig)."""

    anti_alias: bool = True
    offsets: bool = True
    noise: bool = True
    quantisation: bool = True


def measure(true: dict[str, np.ndarray], plant_rate: float, fs: float, effects: SensorEffects,
            rng: np.random.Generator, fitted: dict[str, Sensor] | None = None) -> dict[str, np.ndarray]:
    """Each channel as its sensor records it at ``fs`` from the true signal at ``plant_rate``.

    ``fitted`` replaces the default sensor of some channels (a test's own transducer).
    """
    chosen = SENSORS | (fitted or {})
    factor = round(plant_rate / fs)
    if abs(factor * fs - plant_rate) > 1e-9 * plant_rate:
        raise ValueError(f"plant rate {plant_rate} Hz is not a multiple of the sample rate {fs} Hz")
    sos = sps.butter(AA_ORDER, AA_CUTOFF * fs, "lowpass", fs=plant_rate, output="sos")
    out = {}
    for name, x in true.items():
        s = chosen[name]
        y = x
        if effects.anti_alias:
            # start the filter settled on the first value, as a rig that was on before the run
            y, _ = sps.sosfilt(sos, x, zi=sps.sosfilt_zi(sos) * x[0])
        y = np.array(y[::factor], dtype=float)
        if effects.offsets and s.offset_max > 0:
            y += rng.uniform(-s.offset_max, s.offset_max)
        if effects.noise:
            if s.noise_rms > 0:
                y += rng.normal(0.0, s.noise_rms, y.size)
            if s.relative_noise > 0:
                y *= 1.0 + rng.normal(0.0, s.relative_noise, y.size)
        if effects.quantisation:
            y = s.range_lo + np.round((np.clip(y, s.range_lo, s.range_hi) - s.range_lo) / s.lsb) * s.lsb
        out[name] = y
    return out
