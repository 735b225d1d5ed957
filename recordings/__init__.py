"""Rig recordings: the MCAP format (read, write, check), CSV import, the test catalogue,
ISO 7096 excitations, and the virtual rig that records every test of the paper."""

from recordings.format import FORMAT_VERSION, RecordingError, TestMeta
from recordings.io import Recording, read, read_meta, write

__all__ = ["FORMAT_VERSION", "Recording", "RecordingError", "TestMeta", "read", "read_meta", "write"]
