"""it2rrr export: standalone C that compiles with plain cc and reproduces the Python outputs."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from test_c_closed_loop import write_tune_records

from model import Robot3RRR
from reports.cli import main
from reports.control.registry import CONTROLLERS as REGISTRY
from reports.control.registry import controller, report_controllers
from reports.records.typed import TuneRecord
from reports.stages import export as export_stage
from reports.stages.export import export

#: The controllers the report pipeline builds (the registry's in_report entries).
CONTROLLERS = {name: REGISTRY[name] for name in report_controllers()}

GAINS = {
    "t1": [5.4, 20.9, 11.2, 0.2, 0.5, 1.4, 10.0, 10.2, 5.4],
    "it2": [33.6, 35.2, 37.4, 1.6, 2.4, 0.3, 41.1, 0.3, 50.0],
}

needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")


def _records(build):
    """Tune records of every registered controller, t1 and it2 with :data:`GAINS`."""
    write_tune_records(build)
    for kind, gains in GAINS.items():
        TuneRecord.given(kind, gains).write(build / f"tune_{kind}.json")


@needs_cc
def test_exported_c_reproduces_python(tmp_path, monkeypatch):
    _records(tmp_path)
    monkeypatch.chdir(tmp_path.parent)  # a relative build folder, as make export passes
    out = export(Path(tmp_path.name), realtime_periods=2000)
    assert out == tmp_path.resolve() / "export"
    build = subprocess.run(
        ["make", "-s", "-j2", "-C", str(out), "CFLAGS=-O2 -std=c99 -Wall -pedantic -Werror"],
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stderr
    printed = subprocess.run([str(out / "example")], capture_output=True, text=True, check=True)
    values = {
        line.split()[0]: np.array([float(x) for x in line.split()[1:]])
        for line in printed.stdout.splitlines()
    }
    # The same inputs as main.c, through the Python path.
    e, de = [0.01, -0.02, 0.005], [-0.1, 0.05, 0.2]
    law = controller("it2").fuzzy().pd_function
    g = GAINS["it2"]
    tau = np.array([float(law(e[i], de[i], g[i], g[3 + i], g[6 + i])) for i in range(3)])
    np.testing.assert_allclose(values["tau"], tau, rtol=1e-12, atol=1e-12)
    robot = Robot3RRR()
    a = np.ravel(np.asarray(robot.forward_dynamics([0.135, 0.30], [0.1, -0.05], tau)))
    np.testing.assert_allclose(values["a"], a, rtol=1e-12, atol=1e-12)
    tau_id = robot.inverse_dynamics([0.135, 0.30], [0.1, -0.05], [1.0, -0.5], 0.0)
    np.testing.assert_allclose(values["tau_id"], np.ravel(np.asarray(tau_id)), rtol=1e-12)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["controllers"]["t1_joint2"]["k_p"] == GAINS["t1"][1]
    # The C closed loop of these gains matched the Python loop, and the budget was measured.
    loop = manifest["closed_loop"]
    assert loop["check"] == "closed_loop_check.json" and loop["realtime"] == "realtime.json"
    for name in (loop["source"], loop["harness"], *loop["tables"].values()):
        assert (out / name).is_file()
    check = json.loads((out / loop["check"]).read_text())
    assert check["compiled"] and check["within_tolerance"]
    fuzzy = {kind for kind, spec in CONTROLLERS.items() if spec.fuzzy is not None}
    assert set(check["runs"]) == fuzzy >= {"t1", "it2"}
    assert set(check["runs"]["t1"]) == {"I", "II"}
    for cases in check["runs"].values():
        for run in cases.values():
            assert run["max_position_error_m"] <= 1e-9 and run["max_torque_error_Nm"] <= 1e-6
    realtime = json.loads((out / loop["realtime"]).read_text())
    assert realtime["measured"] and realtime["n_periods"] == 2000
    assert set(realtime["controllers"]) == fuzzy
    # The exported Makefile builds and runs the closed loop from the export alone.
    done = subprocess.run(["make", "-s", "-C", str(out), "loops", "CONTROLLERS=it2", "CASES=II"],
                          capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    printed = np.loadtxt(out / "loop_it2_caseII.txt")
    assert printed.shape == (6000, 15)
    # The interchange files of every fuzzy controller, one per joint and format.
    expected = {f"it2_joint{j}.{ext}" for ext in ("fis", "fml") for j in (1, 2, 3)}
    assert set(manifest["interchange"]["it2"]) == expected
    for names in manifest["interchange"].values():
        assert all((out / name).is_file() for name in names)


def test_export_without_a_compiler_says_so_and_runs_nothing(tmp_path, monkeypatch, capsys):
    _records(tmp_path)
    monkeypatch.setattr(export_stage, "find_compiler", lambda: None)
    assert main(["export", "--build", str(tmp_path), "--realtime-periods", "10"]) == 0
    out = tmp_path / "export"
    check = json.loads((out / "closed_loop_check.json").read_text())
    realtime = json.loads((out / "realtime.json").read_text())
    assert check["compiled"] is False and realtime["measured"] is False
    assert "no C compiler" in check["reason"] and "nothing was compiled or run" in check["reason"]
    assert "runs" not in check and "controllers" not in realtime
    assert "not measured: no C compiler" in capsys.readouterr().out
    assert (out / "closed_loop.c").is_file() and (out / "trajectory_caseII.txt").is_file()


def test_export_refuses_a_nonpositive_period_count(tmp_path, capsys):
    assert main(["export", "--build", str(tmp_path), "--realtime-periods", "0"]) == 2
    assert "--realtime-periods must be >= 1" in capsys.readouterr().err


def test_export_without_tuned_gains_says_what_is_missing(tmp_path):
    with pytest.raises(FileNotFoundError, match="tune_t1.json"):
        export(tmp_path)


def test_tuned_gains_of_the_wrong_controller_or_invalid_are_refused(tmp_path):
    path = tmp_path / "tune_t1.json"
    TuneRecord.given("it2", GAINS["it2"]).write(path)
    with pytest.raises(ValueError, match="holds gains of 'it2', not 't1'"):
        TuneRecord.read(path, "t1")
    data = json.loads(path.read_text())
    path.write_text(json.dumps(dict(data, controller="t1", gains=[-1.0] + GAINS["t1"][1:])))
    with pytest.raises(ValueError, match="K_p1 = -1.0 is negative"):
        TuneRecord.read(path, "t1")
    path.write_text(json.dumps(dict(data, schema_version=1)))
    with pytest.raises(ValueError, match="schema version 1"):
        TuneRecord.read(path)
    TuneRecord.given("t1", GAINS["t1"]).write(path)
    assert list(TuneRecord.read(path, "t1").gains) == GAINS["t1"]
