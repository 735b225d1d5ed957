"""Orchestration: the command line behind the make targets, and the stage order."""
