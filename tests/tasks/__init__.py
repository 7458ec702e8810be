"""Tests of redik.tasks."""
