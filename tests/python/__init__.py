"""Tests of the Python package scripts/tribosim (python3 -m unittest tests.python.test_tribosim)."""
