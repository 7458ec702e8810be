"""Tests of redik.sim."""
