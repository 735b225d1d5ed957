"""Orchestration: the command line behind the make targets, and the stage order."""

import os

__version__ = "0.1.0"  # the package's version (pyproject.toml reads it)

# One OpenBLAS thread unless the user says otherwise (before numpy loads it): this pipeline's
# matrices are small, where OpenBLAS's threads cost more than they give (measured on 2 cores,
# 2026-12-20: the LQ limit's Riccati and Lyapunov solves 2.4x faster on one thread, the
# optimisation's surfaces and objective 1.4x; identification and validation 3-4 %), and its cores
# are already busy with the batched kernel's and the validation's own threads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
