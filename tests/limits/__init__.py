"""Tests of redik.limits."""
