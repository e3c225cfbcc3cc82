"""The study's results: one atomic JSON record per finished task, and the Parquet table.

Every finished task is written at once to ``DIR/tasks/<coordinates>_<key>.json``
(:func:`write_record`), so a killed study loses only the tasks in flight and a rerun skips
the finished ones. A record is never replaced by a different result: writing one whose
``result`` differs from the file already there raises :class:`RecordConflictError`.
``DIR/results.parquet`` (:func:`write_table`) is the tidy table of the whole study: one row
per tuning (``row = "tuning"``: its best cost, the metrics of its best gains on the tuning
case, the best cost so far after every evaluation) and one per held-out evaluation
(``row = "evaluation"``), in task order. Non-finite numbers follow :mod:`reports.files.io`
(JSON ``null``): a ``null`` cost is ``+inf`` (an infeasible run), a ``null`` metric NaN.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from reports.files.io import atomic_write_bytes, read_json, to_jsonable
from reports.study.runner import METRICS, RECORD_SCHEMA, Task

if TYPE_CHECKING:  # pyarrow (the ``study`` extra) is imported where the table is made or read
    import pyarrow as pa

__all__ = [
    "RecordConflictError",
    "TABLE_UNITS",
    "read_record",
    "read_table",
    "table_rows",
    "finished",
    "write_record",
    "write_table",
]

#: Columns of the results table with a unit (SI), as stored in the schema's field metadata.
TABLE_UNITS: dict[str, str] = {
    "budget": "evaluations", "duration": "s", "best_cost": "cost unit",
    **{k: v for k, v in METRICS.items() if k != "cost"}, "cost_value": "cost unit",
    "best_so_far": "cost unit", "wall_time_s": "s", "rollouts": "rollouts",
}  # fmt: skip
_STRINGS = ("row", "task", "controller", "optimizer", "condition", "cost", "cost_unit", "case",
            "eval_condition", "code_version", "reason")  # fmt: skip
_INTS = ("seed", "budget", "nfev", "n_failed", "rollouts")
_FLOATS = ("duration", "best_cost", "cost_value", *[k for k in METRICS if k != "cost"],
           "wall_time_s")  # fmt: skip


class RecordConflictError(ValueError):
    """A task's new record differs from the one already stored for the same key."""


def _path(out: Path, task: Task) -> Path:
    return Path(out) / "tasks" / task.file_name


#: The parts of a task record the study reads (:func:`table_rows`, :func:`write_record`),
#: checked by :func:`read_record`: top-level keys, then those of its tables.
_RECORD_KEYS = ("key", "code_version", "task", "result", "timing")
_TABLE_KEYS = {
    "task": (),
    "result": ("gains", "gain_names", "best_cost", "cost_unit", "nfev", "n_failed",
               "best_so_far", "tuned", "evaluations"),
    "timing": ("wall_time_s", "rollouts"),
}  # fmt: skip
_RUN_KEYS = ("feasible", "reason", "cost", *[k for k in METRICS if k != "cost"])


def _missing(data: dict[str, Any]) -> str | None:
    """The first part of a task record that is missing or of the wrong kind, or None."""
    for key in _RECORD_KEYS:
        if key not in data:
            return key
    for table, keys in _TABLE_KEYS.items():
        if not isinstance(data[table], dict):
            return f"{table} (not a table)"
        for key in keys:
            if key not in data[table]:
                return f"{table}.{key}"
    result = data["result"]
    if not isinstance(result["tuned"], dict):
        return "result.tuned (not a table)"
    if not isinstance(result["evaluations"], list):
        return "result.evaluations (not a list)"
    runs = [("result.tuned", result["tuned"])]
    runs += [(f"result.evaluations[{i}]", e) for i, e in enumerate(result["evaluations"])]
    for where, run in runs:
        if not isinstance(run, dict):
            return f"{where} (not a table)"
        extra = ("case", "condition") if where != "result.tuned" else ()
        for key in (*_RUN_KEYS, *extra):
            if key not in run:
                return f"{where}.{key}"
    return None


def read_record(path: Path) -> dict[str, Any]:
    """Read one task record, refusing another layout or an incomplete record.

    Parameters
    ----------
    path : Path
        A file of ``DIR/tasks``.

    Raises
    ------
    ValueError
        When the file is not a readable UTF-8 JSON object, not a record of layout
        :data:`reports.study.runner.RECORD_SCHEMA`, or lacks a part the study reads (the
        file and the part are named).
    FileNotFoundError
        When the file does not exist.
    """
    data = read_json(path)
    if data.get("schema") != RECORD_SCHEMA:
        raise ValueError(f"{path}: not a study task record of layout {RECORD_SCHEMA}")
    if (missing := _missing(data)) is not None:
        raise ValueError(
            f"{path}: an incomplete study task record (no {missing}); remove it to rerun its task"
        )
    return data


def finished(out: Path, tasks: Sequence[Task]) -> dict[str, dict[str, Any]]:
    """Return the stored records of ``tasks``, by key (the finished tasks).

    Parameters
    ----------
    out : Path
        The study folder.
    tasks : sequence of Task
        The study's tasks.
    """
    records = {}
    for task in tasks:
        path = _path(out, task)
        if path.is_file():
            record = read_record(path)
            if record.get("key") != task.key:
                raise ValueError(f"{path}: its key {record.get('key')!r} is not {task.key!r}")
            records[task.key] = record
    return records


def write_record(out: Path, task: Task, record: dict[str, Any]) -> Path:
    """Write a finished task's record atomically, or check it against the stored one.

    Parameters
    ----------
    out : Path
        The study folder.
    task : Task
        The task the record is of.
    record : dict
        What :func:`reports.study.runner.run_task` returned.

    Raises
    ------
    RecordConflictError
        When a record is stored for this task with another ``result``: results are never
        overwritten (the code or the machine is not deterministic; the file is named).
    """
    path = _path(out, task)
    data = to_jsonable(record)
    if path.is_file():
        stored = read_record(path)
        if stored["result"] != data["result"] or stored["task"] != data["task"]:
            raise RecordConflictError(
                f"{path}: task {task.key} ran again and gave a different result than the stored "
                "one; refusing to overwrite it (remove the file to accept the new result)"
            )
        return path
    text = json.dumps(data, indent=1, allow_nan=False) + "\n"
    return atomic_write_bytes(path, text.encode("utf-8"))


def _cost(value: Any) -> float:
    return math.inf if value is None else float(value)


def _metric(value: Any) -> float:
    return math.nan if value is None else float(value)


def table_rows(tasks: Iterable[Task], records: dict[str, dict[str, Any]]) -> list[dict]:
    """The rows of the results table (see the module docstring), in task order.

    Parameters
    ----------
    tasks : iterable of Task
        The study's tasks; those without a record are left out.
    records : dict
        Records by task key.
    """
    rows = []
    for task in tasks:
        if task.key not in records:
            continue
        record = records[task.key]
        r = record["result"]
        common = {
            "task": task.key, "controller": task.controller, "optimizer": task.optimizer,
            "condition": task.condition, "cost": task.cost, "seed": task.seed,
            "budget": task.budget, "duration": task.duration, "cost_unit": r["cost_unit"],
            "gains": [float(g) for g in r["gains"]], "gain_names": list(r["gain_names"]),
            "best_cost": _cost(r["best_cost"]), "nfev": r["nfev"], "n_failed": r["n_failed"],
            "code_version": record["code_version"],
        }  # fmt: skip
        runs = [("tuning", task.case, task.condition, r["tuned"])]
        runs += [("evaluation", e["case"], e["condition"], e) for e in r["evaluations"]]
        for kind, case, condition, run in runs:
            row = dict(common, row=kind, case=case, eval_condition=condition)
            row["feasible"] = bool(run["feasible"])
            row["reason"] = run["reason"]
            row["cost_value"] = _cost(run["cost"])
            row.update({k: _metric(run[k]) for k in METRICS if k != "cost"})
            tuning_row = kind == "tuning"
            row["best_so_far"] = [_cost(c) for c in r["best_so_far"]] if tuning_row else None
            row["wall_time_s"] = float(record["timing"]["wall_time_s"]) if tuning_row else None
            row["rollouts"] = int(record["timing"]["rollouts"]) if tuning_row else None
            rows.append(row)
    return rows


def _schema() -> pa.Schema:
    import pyarrow as pa

    def field(name: str, kind: pa.DataType) -> pa.Field:
        unit = TABLE_UNITS.get(name)
        return pa.field(name, kind, metadata={"unit": unit} if unit else None)

    fields = [field(n, pa.string()) for n in _STRINGS]
    fields += [field(n, pa.int64()) for n in _INTS]
    fields += [field(n, pa.float64()) for n in _FLOATS]
    fields += [field("feasible", pa.bool_()), field("gains", pa.list_(pa.float64())),
               field("gain_names", pa.list_(pa.string())),
               field("best_so_far", pa.list_(pa.float64()))]  # fmt: skip
    return pa.schema(fields)


def write_table(out: Path, rows: list[dict[str, Any]]) -> Path:
    """Write ``DIR/results.parquet`` atomically (pyarrow), the units in the schema.

    Parameters
    ----------
    out : Path
        The study folder.
    rows : list of dict
        From :func:`table_rows`.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = _schema()
    table = pa.Table.from_pylist(rows, schema=schema)
    buffer = io.BytesIO()
    pq.write_table(table, buffer)
    return atomic_write_bytes(Path(out) / "results.parquet", buffer.getvalue())


def read_table(out: Path) -> pa.Table:
    """Read ``DIR/results.parquet``.

    Parameters
    ----------
    out : Path
        The study folder.
    """
    import pyarrow.parquet as pq

    path = Path(out) / "results.parquet"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run it2rrr study first")
    return pq.read_table(path)
