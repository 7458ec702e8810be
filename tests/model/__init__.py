"""Tests of redik.model."""
