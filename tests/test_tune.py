"""it2rrr tune: deterministic, complete outputs, bad arguments refused."""

import json
import subprocess
import sys

import numpy as np


def _tune(out, *extra):
    return subprocess.run(
        [sys.executable, "-m", "reports.cli", "tune", "--controller", "t1", "--out", str(out),
         "--n-spiders", "4", "--n-iterations", "1", "--no-progress", *extra],
        capture_output=True,
        text=True,
    )  # fmt: skip


def test_same_seed_gives_bit_identical_tuning(tmp_path):
    first, second = tmp_path / "a" / "tune_t1.json", tmp_path / "b" / "tune_t1.json"
    for out in (first, second):
        done = _tune(out)
        assert done.returncode == 0, done.stderr
    a, b = json.loads(first.read_text()), json.loads(second.read_text())
    assert a["gains"] == b["gains"] and a["cost"] == b["cost"]
    assert a["best_cost_history"] == b["best_cost_history"]
    assert len(a["gains"]) == 9 and a["nit"] == 1 and a["nfev"] >= 8
    assert all(0.01 <= g <= 50.0 for g in a["gains"])
    history = np.load(first.with_name("tune_t1_history.npz"))
    assert history["positions"].shape == (a["nfev"], 9)
    assert np.min(history["costs"]) == a["cost"]
    assert not list(first.parent.glob(".*checkpoint*")), "checkpoint left after a finished run"
    other = _tune(tmp_path / "c" / "tune_t1.json", "--seed", "7")
    assert other.returncode == 0
    assert json.loads((tmp_path / "c" / "tune_t1.json").read_text())["gains"] != a["gains"]


def test_bad_tune_arguments_exit_with_usage(tmp_path):
    done = _tune(tmp_path / "t.json", "--cost", "nonsense")
    assert done.returncode == 2 and "usage:" in done.stderr


def test_bad_settings_found_past_argparse_get_a_clean_error(tmp_path):
    done = _tune(tmp_path / "t.json", "--n-spiders", "1")
    assert done.returncode == 2
    assert "it2rrr tune: error:" in done.stderr and "Traceback" not in done.stderr
    config = tmp_path / "bad.toml"
    config.write_text("[trajectory]\nstart = [0.1]\n")
    done = _tune(tmp_path / "t.json", "--config", str(config))
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr


def test_interrupted_tuning_resumes_to_the_uninterrupted_result(tmp_path):
    import os
    import signal
    import time

    args = ["--n-spiders", "4", "--n-iterations", "8", "--no-progress"]
    reference = tmp_path / "ref" / "tune_t1.json"
    assert _tune(reference, "--n-iterations", "8").returncode == 0
    out = tmp_path / "run" / "tune_t1.json"
    command = [sys.executable, "-m", "reports.cli", "tune", "--controller", "t1",
               "--out", str(out), *args]  # fmt: skip
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not list(out.parent.glob(".*checkpoint*")) and time.monotonic() < deadline:
        if process.poll() is not None:
            break
        time.sleep(0.005)
    os.kill(process.pid, signal.SIGKILL)  # the harshest interruption: no cleanup at all
    process.wait()
    assert process.returncode == -signal.SIGKILL, "tuning ended before it could be interrupted"
    assert not out.exists() and list(out.parent.glob(".*checkpoint*"))
    resumed = _tune(out, "--n-iterations", "8")
    assert resumed.returncode == 0, resumed.stderr
    a, b = json.loads(reference.read_text()), json.loads(out.read_text())
    assert a["gains"] == b["gains"] and a["best_cost_history"] == b["best_cost_history"]
    assert a["nfev"] == b["nfev"]


def test_every_optimizer_spends_exactly_the_budget(tmp_path):
    spent = {}
    for name in ("sso", "de", "cmaes", "random"):
        out = tmp_path / f"tune_{name}.json"
        done = subprocess.run(
            [sys.executable, "-m", "reports.cli", "tune", "--controller", "pd", "--optimizer",
             name, "--budget", "37", "--out", str(out), "--no-progress"],
            capture_output=True, text=True,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        record = json.loads(out.read_text())
        assert record["optimizer"] == name and record["controller"] == "pd"
        spent[name] = record["nfev"]
        history = np.load(out.with_name(f"tune_{name}_history.npz"))
        assert history["costs"].shape == (37,) and np.min(history["costs"]) == record["cost"]
    assert spent == {"sso": 37, "de": 37, "cmaes": 37, "random": 37}


def test_paper_budget_is_an_sso_run_of_the_configured_iterations(tmp_path):
    out = tmp_path / "tune_pd.json"
    done = subprocess.run(
        [sys.executable, "-m", "reports.cli", "tune", "--controller", "pd", "--paper-budget",
         "--quick", "--out", str(out), "--no-progress"], capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    record = json.loads(out.read_text())
    assert record["nit"] == 2 and record["optimizer_settings"]["n_spiders"] == 6
    refused = subprocess.run(
        [sys.executable, "-m", "reports.cli", "tune", "--controller", "pd", "--paper-budget",
         "--optimizer", "de", "--out", str(out)], capture_output=True, text=True,
    )  # fmt: skip
    assert refused.returncode == 2 and "--paper-budget" in refused.stderr
