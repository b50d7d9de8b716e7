"""Hypothesis profiles: "ci" (chosen when the CI variable is set) draws the same
examples on every run, so a landing does not depend on luck; "dev" (the default)
draws new ones each run, to keep looking; "deep" looks 10x longer
(`HYPOTHESIS_PROFILE=deep python -m pytest`)."""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.register_profile("deep", max_examples=1000, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))
