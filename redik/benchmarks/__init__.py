"""Benchmarks that are commands, not tests: ``python -m redik.benchmarks.ik``."""
