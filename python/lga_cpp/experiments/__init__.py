"""Experiments as functions: the CLI and the tests call the same code."""
