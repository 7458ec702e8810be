"""Tests of redik.solvers."""
