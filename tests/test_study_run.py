"""The study's execution: a local pool and a real Dask LocalCluster give the same bits, a
killed worker and a killed study lose nothing, a record is never silently replaced."""

import json
import os
import signal

import numpy as np
import pyarrow.parquet as pq
import pytest

from reports.cli import main
from reports.config.costs import evaluate
from reports.config.scenarios import parse_config
from reports.control.registry import search_bounds
from reports.control.simulators import make_simulator
from reports.optimizers import minimize
from reports.study import store
from reports.study.execute import run_study
from reports.study.runner import make_tasks
from reports.study.spec import load_spec

distributed = pytest.importorskip("distributed")

# Columns that legitimately differ between two runs of the same task.
TIMING = ("wall_time_s",)


def _rows(run):
    rows = store.table_rows(run.tasks, run.records)
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def _same_bits(rows_a, rows_b):
    """Rows equal, floats compared by their bits (NaN equal to NaN)."""
    assert len(rows_a) == len(rows_b)
    for a, b in zip(rows_a, rows_b, strict=True):
        assert a.keys() == b.keys()
        for key in a:
            x, y = a[key], b[key]
            if isinstance(x, float) or (isinstance(x, list) and x and isinstance(x[0], float)):
                assert np.array_equal(np.asarray(x).view(np.int64), np.asarray(y).view(np.int64)), (
                    key
                )
            else:
                assert x == y, key


@pytest.fixture(scope="module")
def spec():
    return load_spec("quick")


@pytest.fixture(scope="module")
def reference(spec, tmp_path_factory):
    """The quick study on the local process pool, undisturbed."""
    out = tmp_path_factory.mktemp("pool")
    run = run_study(spec, out, workers=2, progress=False)
    assert run.complete and not run.failures and run.n_run == spec.n_tasks
    return out, run


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as c:
        yield c


def test_a_task_is_the_tuning_that_tune_would_do(spec, reference):
    """An independent path: the task's best cost and gains from minimize on make_simulator."""
    _, run = reference
    task = run.tasks[0]
    record = run.records[task.key]
    scenarios, tuning = parse_config(spec.made.config)
    sim = make_simulator(task.controller, scenarios[task.case], duration=task.duration)

    def batch(X):
        parameters = tuning.cost_parameters(task.cost)
        return np.array([evaluate(r, task.cost, parameters) for r in sim.simulate_batch(X)])

    res = minimize(
        task.optimizer,
        batch,
        search_bounds(task.controller, tuning),
        budget=task.budget,
        seed=task.seed,
        settings=spec.settings[task.optimizer],
    )
    assert record["result"]["best_cost"] == res.fun
    assert record["result"]["gains"] == res.x.tolist()
    assert record["result"]["nfev"] == task.budget
    history = record["result"]["best_so_far"]
    assert len(history) == task.budget and history[-1] == res.fun
    assert all(b <= a for a, b in zip(history, history[1:], strict=False))
    # The held-out Case II evaluation is a rollout of the best gains with the disturbance.
    case2 = make_simulator(task.controller, scenarios["II"], duration=task.duration)
    want = case2.simulate(res.x).metrics["rmse_cartesian"][0]
    held = [e for e in record["result"]["evaluations"] if e["case"] == "II"]
    assert held[0]["rmse_cartesian"] == want


def test_table_has_a_row_per_tuning_and_per_evaluation(spec, reference):
    out, run = reference
    rows = store.table_rows(run.tasks, run.records)
    store.write_table(out, rows)
    table = pq.read_table(out / "results.parquet")
    assert table.num_rows == spec.n_tasks * (1 + len(spec.evaluate))
    kinds = table.column("row").to_pylist()
    assert kinds.count("tuning") == spec.n_tasks
    assert table.schema.field("rmse_cartesian").metadata == {b"unit": b"m"}
    assert set(table.column("code_version").to_pylist()) == {run.tasks[0].code_version}
    tuning = [r for r in table.to_pylist() if r["row"] == "tuning"]
    assert all(len(r["best_so_far"]) == spec.budget and len(r["gains"]) == 9 for r in tuning)
    # Rollouts: the budget, the best gains once more, and each evaluation.
    assert {r["rollouts"] for r in tuning} == {spec.budget + 1 + len(spec.evaluate)}


def test_local_cluster_equals_the_local_pool_bit_for_bit(spec, reference, cluster, tmp_path):
    _, ref = reference
    run = run_study(spec, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert run.complete and run.n_run == spec.n_tasks
    hosts = {r["timing"]["pid"] for r in run.records.values()}
    assert len(hosts) >= 1
    _same_bits(_rows(run), _rows(ref))


def test_a_killed_cluster_worker_loses_nothing(spec, reference, cluster, tmp_path):
    _, ref = reference
    killed = []
    with distributed.Client(cluster) as client:
        pids = client.run(os.getpid)  # worker address -> pid

        def kill_one(task, record):
            if killed:
                return
            # After the first record, kill the other worker while it runs a task of the study.
            busy = {a for a, keys in client.processing().items() if keys}
            victim = next(a for a in pids if pids[a] != record["timing"]["pid"])
            killed.append((pids[victim], victim in busy))
            os.kill(pids[victim], signal.SIGKILL)

        run = run_study(spec, tmp_path, scheduler=cluster.scheduler_address, progress=False,
                        on_record=kill_one)  # fmt: skip
        assert killed and killed[0][1], "the killed worker had no task in flight"
        assert run.complete and not run.failures
        _same_bits(_rows(run), _rows(ref))
        client.wait_for_workers(2, timeout=60)
        assert killed[0][0] not in set(client.run(os.getpid).values())


def test_a_killed_study_resumes_with_the_same_table(spec, reference, tmp_path):
    out, ref = reference
    first = run_study(spec, tmp_path, workers=2, progress=False, stop_after=3)
    assert first.interrupted and len(list((tmp_path / "tasks").iterdir())) >= 3
    stored = {p.name: p.read_bytes() for p in (tmp_path / "tasks").iterdir()}
    second = run_study(spec, tmp_path, workers=2, progress=False)
    assert second.complete
    assert second.n_skipped == len(stored) and second.n_run == spec.n_tasks - len(stored)
    for name, data in stored.items():  # the finished records were kept, untouched
        assert (tmp_path / "tasks" / name).read_bytes() == data
    _same_bits(_rows(second), _rows(ref))


def test_a_killed_local_worker_process_is_replaced(spec, reference, tmp_path):
    _, ref = reference
    killed = []

    def kill_one(task, record):
        if not killed:
            killed.append(record["timing"]["pid"])
            # The process that sent this record is idle or on its next task: kill it.
            os.kill(record["timing"]["pid"], signal.SIGKILL)

    run = run_study(spec, tmp_path, workers=2, progress=False, on_record=kill_one)
    assert killed and run.complete and not run.failures
    assert run.resubmitted >= 1  # the pool broke and its lost tasks ran again
    _same_bits(_rows(run), _rows(ref))


def test_a_different_result_is_refused(spec, reference, tmp_path):
    _, ref = reference
    task = ref.tasks[0]
    record = json.loads(json.dumps(ref.records[task.key]))
    store.write_record(tmp_path, task, record)
    store.write_record(tmp_path, task, record)  # the same result again: accepted
    record["result"]["best_cost"] *= 1 + 1e-15
    with pytest.raises(store.RecordConflictError, match=task.key):
        store.write_record(tmp_path, task, record)


def test_recheck_refuses_a_tampered_record(spec, reference, tmp_path):
    _, ref = reference
    task = ref.tasks[-1]
    tampered = json.loads(json.dumps(ref.records[task.key]))
    tampered["result"]["gains"][0] += 1.0
    store.write_record(tmp_path, task, tampered)
    assert run_study(spec, tmp_path, tasks=[task], workers=1, progress=False).n_run == 0
    with pytest.raises(store.RecordConflictError):
        run_study(spec, tmp_path, tasks=[task], workers=1, progress=False, recheck=True)


def test_cli_writes_table_summary_and_figures(reference, tmp_path, capsys):
    out, _ = reference
    code = main(["study", "--spec", "quick", "--out", str(out), "--no-progress"])
    assert code == 0
    text = capsys.readouterr().out
    assert "rollouts to run" in text and "estimated" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["size"]["tasks"] == 8
    for name in summary["figures"]:
        assert (out / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for table in summary["tables"]:
        assert all("unit" in c for c in table["columns"])
    assert pq.read_table(out / "results.parquet").num_rows == 24


def test_cli_refuses_a_bad_spec_in_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('controllers = ["t1"]\noptimizers = ["sso"]\nconditions = ["ideal"]\n'
                   'costs = ["rmse_cartesian"]\nseeds = [0]\nbudgets = 3\n')  # fmt: skip
    with pytest.raises(SystemExit) as exit_info:
        main(["study", "--spec", str(bad), "--out", str(tmp_path / "o")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "budgets" in err and "Traceback" not in err


def test_task_keys_follow_the_cell_and_the_code_version(spec):
    tasks = make_tasks(spec, "v1")
    assert len({t.key for t in tasks}) == len(tasks) == spec.n_tasks
    assert [t.key for t in make_tasks(spec, "v1")] == [t.key for t in tasks]
    assert not {t.key for t in make_tasks(spec, "v2")} & {t.key for t in tasks}
