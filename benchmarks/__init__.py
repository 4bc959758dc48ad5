"""Benchmarks of fjmanip against the alternatives a user would reach for (not a test suite)."""
