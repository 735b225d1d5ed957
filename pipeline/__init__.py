"""Orchestration: the command line behind the make targets, and the stage order."""

__version__ = "0.1.0"  # the package's version (pyproject.toml reads it)
