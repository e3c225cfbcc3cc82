"""Bad input to sso.minimize: refused before any evaluation; malformed costs raise clearly."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from _sso_cases import BOX9, point_sphere

import sso


@pytest.mark.parametrize(
    ("bounds", "kwargs", "match"),
    [
        ([(0.0, 1.0), (1.0, 1.0)], {}, "low < high"),
        ([(0.0, 1.0), (2.0, 1.0)], {}, "low < high"),
        ([(0.0, np.inf)], {}, "finite"),
        ([(np.nan, 1.0)], {}, "finite"),
        ([0.0, 1.0], {}, "shape"),
        (np.zeros((0, 2)), {}, "shape"),
        ([(0.0, 1.0)], {"n_spiders": 1}, "n_spiders"),
        ([(0.0, 1.0)], {"pf": 1.5}, "pf"),
        ([(0.0, 1.0)], {"max_nfev": 10}, "max_nfev"),
        ([(0.0, 1.0)], {"boundary": "wrap"}, "boundary"),
        ([(0.0, 1.0)], {"distance": "cosine"}, "distance"),
        ([(0.0, 1.0)], {"vectorized": True, "executor": ThreadPoolExecutor(1)}, "exclusive"),
    ],
)
def test_bad_input_raises_before_any_evaluation(bounds, kwargs, match):
    calls = []
    with pytest.raises(ValueError, match=match):
        sso.minimize(lambda x: calls.append(x) or 0.0, bounds, **kwargs)
    assert calls == []


def test_checkpoint_directory_must_exist(tmp_path):
    calls = []
    with pytest.raises(ValueError, match="does not exist"):
        sso.minimize(
            lambda x: calls.append(x) or 0.0, BOX9, checkpoint=tmp_path / "missing" / "c.pkl"
        )
    assert calls == []


def test_n_spiders_type_checked():
    with pytest.raises(TypeError):
        sso.minimize(point_sphere, BOX9, n_spiders=2.5)


@pytest.mark.parametrize(
    ("fun", "vectorized", "exc"),
    [
        (lambda X: np.zeros((len(X), 1)), True, ValueError),
        (lambda X: np.zeros(len(X) - 1), True, ValueError),
        (lambda X: 0.0, True, ValueError),
        (lambda x: np.zeros(2), False, ValueError),
        (lambda x: "cost", False, TypeError),
    ],
)
def test_wrong_shapes_from_fun_raise_clearly(fun, vectorized, exc):
    with pytest.raises(exc, match="fun"):
        sso.minimize(fun, BOX9, vectorized=vectorized, n_iterations=2)
