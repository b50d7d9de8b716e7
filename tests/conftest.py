"""Hypothesis profiles: "ci" (chosen when the CI variable is set) draws the same
examples on every run, so a landing does not depend on luck; "dev" (the default)
draws new ones each run, to keep looking; "deep" looks 10x longer
(`HYPOTHESIS_PROFILE=deep python -m pytest`). No profile has a deadline: tests assert
properties, never times, and a loaded machine must not fail them."""

import os

from hypothesis import HealthCheck, settings

# a loaded machine makes generation slow, not wrong
_QUIET = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}

settings.register_profile("ci", derandomize=True, print_blob=True, **_QUIET)
settings.register_profile("dev", print_blob=True, **_QUIET)
settings.register_profile("deep", max_examples=1000, print_blob=True, **_QUIET)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))

import importlib.util  # noqa: E402

import pytest  # noqa: E402

#: the compiled batch kernel needs numba; without it check_batch runs the numpy kernel and the
#: tests marked ``numba`` (or looping over `KERNELS`) test only that one
HAVE_NUMBA = importlib.util.find_spec("numba") is not None
KERNELS = ("numba", "numpy") if HAVE_NUMBA else ("numpy",)


def pytest_configure(config):
    config.addinivalue_line("markers", "numba: needs the compiled batch kernel (skipped without numba)")


def pytest_collection_modifyitems(config, items):
    if HAVE_NUMBA:
        return
    skip = pytest.mark.skip(reason="numba is not installed: the compiled kernel is not tested")
    for item in items:
        if "numba" in item.keywords:
            item.add_marker(skip)
