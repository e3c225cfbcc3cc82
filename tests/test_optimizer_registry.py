"""The optimizer registry: its entries, one module per optimizer, missing libraries, imports."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from _optimizer_cases import NAMES, RESTARTED, ROOT, run, sphere3

import reports
import reports.optimizers
from reports.files.extras import EXTRAS, MissingExtraError
from reports.files.sources import module_sources
from reports.optimizers import OPTIMIZERS


@pytest.mark.parametrize("name", [n for n, opt in OPTIMIZERS.items() if opt.extra])
def test_a_missing_library_is_named_before_any_evaluation(name, monkeypatch):
    opt = OPTIMIZERS[name]
    for module in opt.modules:
        monkeypatch.setitem(sys.modules, module, None)  # as if not installed
    calls = []
    want = rf"needs the '{opt.extra}' extra \(missing: {opt.modules[0]}\).*it2rrr\[{opt.extra}\]"
    with pytest.raises(MissingExtraError, match=want):
        run(name, lambda X: calls.append(X) or sphere3(X))
    assert calls == []


def test_the_registry_order_and_entries():
    assert NAMES[:4] == ["sso", "de", "cmaes", "random"]  # the report's order
    orders = [opt.order for opt in OPTIMIZERS.values()]
    assert orders == sorted(orders) and len(set(orders)) == len(orders)
    labels = [opt.label for opt in OPTIMIZERS.values()]
    assert all(labels) and len(set(labels)) == len(labels)
    assert {"de", "cmaes"} <= set(RESTARTED) and "sso" not in RESTARTED
    for name, opt in OPTIMIZERS.items():
        assert opt.name == name and opt.parse_settings(opt.small)
        if opt.extra is not None:
            assert set(opt.modules) <= set(EXTRAS[opt.extra].values()), name


def test_one_module_per_optimizer_each_in_the_import_graph():
    """Every optimizer is one module of the package; the import graph runs them all."""
    package = Path(reports.optimizers.__file__).parent
    modules = {type(opt).__module__ for opt in OPTIMIZERS.values()}
    assert len(modules) == len(OPTIMIZERS)
    sources = set(module_sources(["reports.optimizers"]))
    for module in modules:
        assert package / f"{module.rsplit('.', 1)[1]}.py" in sources


def test_a_new_optimizer_module_is_registered_by_itself(tmp_path):
    """A copy of the package with one more module: the registry lists it, in its order."""
    import shutil

    copy = tmp_path / "reports"
    shutil.copytree(Path(reports.__file__).parent, copy,
                    ignore=shutil.ignore_patterns("__pycache__", "build"))  # fmt: skip
    (copy / "optimizers" / "_probe.py").write_text(PROBE)
    code = (
        "from reports.optimizers import OPTIMIZERS, minimize, ProbeSettings; "
        "print(list(OPTIMIZERS)); "
        "print(minimize('probe', lambda X: (X**2).sum(axis=1), [(-1.0, 2.0)] * 2, budget=25, "
        "seed=0, settings=ProbeSettings(batch_size=4)).nfev)"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                         capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 0, out.stderr
    order = sorted([(opt.order, name) for name, opt in OPTIMIZERS.items()] + [(50, "probe")])
    assert out.stdout.split("\n")[:2] == [str([name for _, name in order]), "25"]


# One more optimizer (random batches, a stand-in for e.g. scipy's Nelder-Mead): one module.
PROBE = """
from dataclasses import dataclass

import numpy as np

from ._base import Optimizer


@dataclass(frozen=True)
class ProbeSettings:
    batch_size: int = 5


class Probe(Optimizer):
    name, label, settings, order = "probe", "probe", ProbeSettings, 50
    small = {"batch_size": 3}

    def _search(self, b, s, seed):
        rng = np.random.default_rng(seed)
        while True:
            b.evaluate(b.lower + rng.random((s.batch_size, b.dim)) * (b.upper - b.lower))
            b.end_iteration()


OPTIMIZER = Probe()
"""


def test_importing_the_registry_imports_no_robot_and_no_library():
    code = (
        "import sys, reports.optimizers; "
        "print(sorted({m.split('.')[0] for m in sys.modules} & "
        "{'model', 'fuzzy', 'casadi', 'scipy', 'cma'}))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
