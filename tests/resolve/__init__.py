"""Tests of redik.resolve."""
