"""it2rrr export: standalone C that compiles with plain cc and reproduces the Python outputs."""

import json
import shutil
import subprocess

import numpy as np
import pytest

from model import Robot3RRR
from reports.controllers import controller
from reports.records import TuneRecord
from reports.stages.export import export

GAINS = {
    "t1": [5.4, 20.9, 11.2, 0.2, 0.5, 1.4, 10.0, 10.2, 5.4],
    "it2": [33.6, 35.2, 37.4, 1.6, 2.4, 0.3, 41.1, 0.3, 50.0],
}

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")


def test_exported_c_reproduces_python(tmp_path):
    for kind, gains in GAINS.items():
        TuneRecord.given(kind, gains).write(tmp_path / f"tune_{kind}.json")
    out = export(tmp_path)
    build = subprocess.run(
        ["make", "-s", "-C", str(out), "CFLAGS=-O2 -std=c99 -Wall -pedantic -Werror"],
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
