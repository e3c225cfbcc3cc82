"""Behaviour of sso.minimize: determinism, bounds, faults, resume, executors, options.

The box, the picklable costs and the result check shared by the ``test_sso_*`` modules.
"""

from __future__ import annotations

import dataclasses

import numpy as np

import sso
from sso.testfunctions import sphere

BOX9 = [(-5.12, 5.12)] * 9


def point_sphere(x):
    """Module-level (picklable) scalar cost for the process pool."""
    return float(sphere(x))


def batch_sphere(X):
    return np.array([point_sphere(x) for x in X])


def assert_same_result(a: sso.SSOResult, b: sso.SSOResult) -> None:
    """Bit-for-bit equality of every field, history included."""
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if f.name == "history":
            for g in dataclasses.fields(va):
                np.testing.assert_array_equal(
                    getattr(va, g.name), getattr(vb, g.name), err_msg=g.name, strict=True
                )
        elif isinstance(va, np.ndarray):
            np.testing.assert_array_equal(va, vb, err_msg=f.name, strict=True)
        else:
            assert va == vb, f.name
