"""Identification stages, one lmfit stage per component test (issue 4)."""
