"""Tests of redik.ros."""
