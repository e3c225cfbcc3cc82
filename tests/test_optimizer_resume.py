"""Optimizer checkpoints: stopped runs resume bit for bit; foreign or corrupt logs are refused."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from _optimizer_cases import BOX3, NAMES, SMALL, assert_same, run, sphere3

from reports.optimizers import minimize


class Interrupting:
    """The sphere, interrupted (as by Ctrl-C) at call ``at``; counts the rows it evaluates."""

    def __init__(self, at: int | None = None) -> None:
        self.at, self.calls, self.rows = at, 0, 0

    def __call__(self, X):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        self.rows += len(X)
        return sphere3(X)


@pytest.mark.parametrize("name", NAMES)
def test_interrupted_run_resumes_bit_identical(name, tmp_path):
    reference = run(name)
    path = tmp_path / "run.npz"
    with pytest.raises(KeyboardInterrupt):
        run(name, Interrupting(at=5), checkpoint=path)
    logged = np.load(path)["x"].shape[0]
    assert 0 < logged < 137
    resumed_cost = Interrupting()
    resumed = run(name, resumed_cost, checkpoint=path)
    assert_same(resumed, reference)
    assert resumed_cost.rows == 137 - logged  # the logged costs were replayed, not evaluated
    assert resumed.n_evaluated == 137 - logged and reference.n_evaluated == 137
    assert path.exists() and np.load(path)["x"].shape[0] == 137

    again = Interrupting()
    replayed = run(name, again, checkpoint=path)
    assert_same(replayed, reference)  # a finished log: no evaluation
    assert again.rows == 0 and replayed.n_evaluated == 0


@pytest.mark.parametrize("name", NAMES)
def test_run_stopped_by_the_callback_resumes_bit_identical(name, tmp_path):
    path = tmp_path / "run.npz"
    stopped = run(name, checkpoint=path, callback=lambda info: info.iteration == 3)
    assert stopped.nfev < 137
    with ThreadPoolExecutor(max_workers=2) as pool:
        assert_same(run(name, checkpoint=path, executor=pool), run(name))


def test_checkpoint_of_another_run_is_refused(tmp_path):
    path = tmp_path / "run.npz"
    run("random", budget=60, checkpoint=path)
    for kw, word in [
        ({"seed": 1}, "seed"),
        ({"budget": 61}, "budget"),
        ({"settings": {"batch_size": 12}}, "settings"),
    ]:
        with pytest.raises(ValueError, match=word):
            run("random", **{"budget": 60, "checkpoint": path, **kw})
    with pytest.raises(ValueError, match="optimizer"):
        minimize("de", sphere3, BOX3, budget=60, seed=0, checkpoint=path)
    with pytest.raises(ValueError, match="bounds"):
        minimize("random", sphere3, BOX3[:2], budget=60, seed=0, checkpoint=path,
                 settings=SMALL["random"])  # fmt: skip


def test_tampered_or_corrupt_checkpoint(tmp_path):
    path = tmp_path / "run.npz"
    run("cmaes", budget=40, checkpoint=path)
    with np.load(path) as z:
        data = dict(z)
    data["x"][17, 1] = np.nextafter(data["x"][17, 1], np.inf)
    np.savez(path, **data)
    with pytest.raises(RuntimeError, match="does not belong to this run"):
        run("cmaes", budget=40, checkpoint=path)
    path.write_bytes(b"not an npz")
    with pytest.raises(ValueError, match=str(path.name)):
        run("cmaes", budget=40, checkpoint=path)
    with pytest.raises(ValueError, match="folder"):
        run("cmaes", budget=40, checkpoint=tmp_path / "missing" / "run.npz")
    assert sorted(os.listdir(tmp_path)) == ["run.npz"]  # no temporary file left
