"""Tests of redik.benchmarks."""
