"""The CPU fingerprint tool (benchmarks/cpu_fingerprint.py): it runs, is repeatable, compares."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from model.codegen import find_compiler

# benchmarks/ is not an installed package: importable from the checkout's root (as under
# `python -m pytest`) but not on sys.path under a bare `pytest`.
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from benchmarks import cpu_fingerprint as fp  # noqa: E402

TOOL = ROOT / "benchmarks" / "cpu_fingerprint.py"
# One configuration, a small probe and the smallest tuning: a few seconds in all.
SMALL = ["--only", "pd/ideal", "--probe-size", "200", "--tune-budget", str(fp.MIN_TUNE_BUDGET)]

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(TOOL), *args], capture_output=True, text=True, cwd=ROOT, timeout=600
    )


@pytest.fixture(scope="module")
def fingerprint_json(tmp_path_factory) -> Path:
    """The tool's JSON on one configuration, written by the command line."""
    run = _run("--json", *SMALL)
    assert run.returncode == 0, run.stderr
    path = tmp_path_factory.mktemp("fingerprint") / "here.json"
    path.write_text(run.stdout, encoding="utf-8")
    return path


def test_the_json_holds_every_stage_probe_and_machine_key(fingerprint_json):
    data = json.loads(fingerprint_json.read_text(encoding="utf-8"))
    stages = data["configurations"]["pd/ideal"]["stages"]
    assert list(stages) == list(fp.STAGES)
    hashes = [v for k, v in stages.items() if k not in ("rmse", "tune_best")]
    assert all(len(h) == 16 and int(h, 16) >= 0 for h in hashes)
    rmse = float.fromhex(stages["rmse"])
    assert math.isfinite(rmse) and rmse == pytest.approx(
        data["configurations"]["pd/ideal"]["rmse_mm"] * 1e-3, rel=1e-15
    )
    assert math.isfinite(float.fromhex(stages["tune_best"]))
    assert {"math.sin", "math.atan2", "math.acos", "numpy.exp", "numpy.einsum"} <= set(
        data["probes"]
    )
    # The vendored libm that the compiled code links, and SSO's own exp.
    assert {"portable.sin", "portable.atan2", "portable.exp", "sso.exp"} <= set(data["probes"])
    assert data["probes"]["portable.sin"] != data["probes"]["math.sin"]  # not glibc renamed
    machine = data["machine"]
    assert {"fma", "avx2", "avx512f"} <= set(machine["cpu_flags"])
    assert machine["glibc"] and machine["numpy"]["version"] == np.__version__
    assert "simd_extensions" in machine["numpy"]["show_runtime"]
    assert data["gains"]["pd"] == fp.default_gains()["pd"]


def test_two_runs_on_this_machine_give_the_same_fingerprint(fingerprint_json):
    first = json.loads(fingerprint_json.read_text(encoding="utf-8"))
    again = fp.fingerprint([("pd", "ideal")], probe_size=200, tune_budget=fp.MIN_TUNE_BUDGET)
    assert (
        again["configurations"]["pd/ideal"]["stages"]
        == (first["configurations"]["pd/ideal"]["stages"])
    )
    assert again["probes"] == first["probes"]
    found = fp.compare(first, json.loads(json.dumps(again)))
    assert found["first_stage"] is None and found["stages"] == {} and found["probes"] == []


def _doctored(source: Path, target: Path, **changes: str) -> Path:
    data = json.loads(source.read_text(encoding="utf-8"))
    for stage, value in changes.items():
        data["configurations"]["pd/ideal"]["stages"][stage] = value
    target.write_text(json.dumps(data), encoding="utf-8")
    return target


def test_compare_names_the_first_differing_stage(fingerprint_json, tmp_path):
    same = _run("--compare", str(fingerprint_json), str(fingerprint_json))
    assert same.returncode == 0 and "every stage agrees" in same.stdout
    later = _doctored(fingerprint_json, tmp_path / "later.json", periods_100="0" * 16)
    run = _run("--compare", str(fingerprint_json), str(later))
    assert run.returncode == 1
    assert "first differing stage: periods_100 (in pd/ideal)" in run.stdout
    # Two doctored stages: the one the simulator makes first is named.
    both = _doctored(later, tmp_path / "both.json", noise="f" * 16)
    run = _run("--compare", str(fingerprint_json), str(both))
    assert run.returncode == 1 and "first differing stage: noise (in pd/ideal)" in run.stdout
    assert "pd/ideal: noise, periods_100" in run.stdout


def test_compare_refuses_a_file_that_is_no_fingerprint(fingerprint_json, tmp_path):
    other = tmp_path / "other.json"
    other.write_text('{"format": "something else"}', encoding="utf-8")
    run = _run("--compare", str(fingerprint_json), str(other))
    assert run.returncode == 2 and str(other) in run.stderr and "format" in run.stderr
    data = json.loads(fingerprint_json.read_text(encoding="utf-8"))
    del data["configurations"]["pd/ideal"]["stages"]["noise"]
    short = tmp_path / "short.json"
    short.write_text(json.dumps(data), encoding="utf-8")
    run = _run("--compare", str(fingerprint_json), str(short))
    assert run.returncode == 2 and "'noise'" in run.stderr


def test_the_hash_sees_one_ulp_and_the_shape():
    x = np.linspace(0.0, 1.0, 12)
    nudged = x.copy()
    nudged[7] = np.nextafter(nudged[7], 2.0)
    assert fp.array_hash(x) != fp.array_hash(nudged)
    assert fp.array_hash(x) != fp.array_hash(x.reshape(3, 4))
    view = x.reshape(3, 4).T  # a strided view hashes as its values, not its memory layout
    assert fp.array_hash(view) == fp.array_hash(np.ascontiguousarray(view))
