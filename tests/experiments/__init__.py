"""Tests of redik.experiments."""
