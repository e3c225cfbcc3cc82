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


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True
    )


def test_unwritable_outputs_are_refused_before_any_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    for out in (blocker / "tune.json", tmp_path):
        done = _cli("tune", "--controller", "pd", "--out", str(out), "--budget", "3")
        assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
        assert "it2rrr tune: error:" in done.stderr
    done = _cli("simulate", "--controller", "pd", "--case", "I", "--gains", "1,1,1,1,1,1,1,1,1",
                "--out", str(blocker / "run.npz"))  # fmt: skip
    assert done.returncode == 2 and "is a file, not a folder" in done.stderr


def test_gains_from_a_file_that_is_not_a_record_is_refused(tmp_path):
    bad = tmp_path / "tune_pd.json"
    bad.write_text("[1, 2, 3]")
    done = _cli("simulate", "--controller", "pd", "--case", "I", "--gains-from", str(bad))
    assert done.returncode == 2 and "expected a JSON object" in done.stderr
    assert "Traceback" not in done.stderr


def test_an_all_infeasible_tuning_writes_nothing_and_exits_3(tmp_path):
    from reports.config.scenarios import DEFAULT_CONFIG

    config = tmp_path / "violent.toml"
    text = DEFAULT_CONFIG.read_text()
    # Case I with a disturbance no gains in the box can hold: every rollout diverges.
    config.write_text(text.replace("disturbance_amplitude = 0.0", "disturbance_amplitude = 1e6"))
    out = tmp_path / "tune_pd.json"
    done = _cli("tune", "--controller", "pd", "--optimizer", "random", "--budget", "4",
                "--config", str(config), "--out", str(out), "--no-progress")  # fmt: skip
    assert done.returncode == 3, done.stderr
    assert "infeasible" in done.stderr and not out.exists()
    assert not list(tmp_path.glob(".*checkpoint*"))


def test_a_missing_config_is_named_without_a_traceback(tmp_path):
    done = _cli("simulate", "--controller", "pd", "--case", "I", "--gains", "1,1,1,1,1,1,1,1,1",
                "--config", str(tmp_path / "absent.toml"))  # fmt: skip
    assert done.returncode == 2, done.stderr
    assert "absent.toml" in done.stderr and "Traceback" not in done.stderr
