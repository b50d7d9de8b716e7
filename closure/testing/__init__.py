"""Differential testing: case generators, hypothesis strategies, the method harness, case files, campaigns."""
