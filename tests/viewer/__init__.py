"""Tests of redik.viewer."""
