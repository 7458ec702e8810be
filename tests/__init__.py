"""The test suite: one folder per package of redik, cross-cutting tests at the top."""
