"""Experiments on top of the toolkit: benchmarks, the paper's examples reproduced, figures."""
