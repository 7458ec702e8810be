"""Tests of redik.model.collision."""
