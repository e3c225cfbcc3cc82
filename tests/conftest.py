"""Hypothesis profiles: ``ci`` derandomizes, so that a CI run is a function of the code."""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
