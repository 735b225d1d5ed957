"""Rig recordings: MCAP format, CSV import, test catalogue, excitations, virtual rig (issue 3)."""
