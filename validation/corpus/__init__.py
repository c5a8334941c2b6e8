"""Corpus audit (issue 13)."""
