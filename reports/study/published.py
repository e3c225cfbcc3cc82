"""A study's committed results: published under ``reports/results/NAME``, verified, reported.

A study that runs longer than a reader would wait is run once and its tidy results committed
(``it2rrr study --spec NAME --publish``): ``results.parquet`` (one row per tuning and per
held-out evaluation, every float as computed), the run's ``summary.json``, and
``provenance.json``: the code version and git commit, the SHA-256 of the study file and of
the scenario file, the CPU, the wall time. Everything else (statistics, tables, figures) is
recomputed from the table by whoever reads it (:func:`report_summary`), so a change of the
analysis code does not stale the results; a change of the code that *makes* them does: its
code version (:func:`reports.study.runner.code_version`) is then no longer the published one,
and the report says so.

:func:`verify_published` reruns tasks of the published table and requires each new row equal,
bit for bit, to the published one (the timing column aside). Single runs of the chaotic tuned
loops can differ in their last digits between CPU kinds, so a failed verification on another
CPU is an outcome to report, not an error of the results.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import shutil
import struct
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from reports.files.io import atomic_write_bytes, read_json, write_json_atomic
from reports.files.paths import REPO_ROOT
from reports.files.provenance import cpu_model, git_commit
from reports.study.runner import Task, code_version

__all__ = [
    "PUBLISHED_ROOT", "PUBLISHED_SCHEMA", "compare_rows", "publish", "published_folder",
    "published_rows", "report_summary", "verify_published",
]  # fmt: skip

#: Where committed study results live, one folder per study name.
PUBLISHED_ROOT = REPO_ROOT / "reports" / "results"
PUBLISHED_SCHEMA = "it2rrr-published-study/1"
#: Columns that measure the run, not its result: left out of a verification.
TIMING_COLUMNS = frozenset({"wall_time_s"})


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _relative(path: str | os.PathLike[str]) -> str:
    path = Path(path).resolve()
    try:
        return path.relative_to(REPO_ROOT.resolve()).as_posix()
    except ValueError:
        return str(path)


def published_folder(name: str, root: Path | None = None) -> Path:
    """The folder of study ``name``'s committed results (it may not exist).

    Parameters
    ----------
    name : str
        The study's name.
    root : Path, optional
        The committed results' root (default :data:`PUBLISHED_ROOT`).
    """
    return Path(PUBLISHED_ROOT if root is None else root) / name


def publish(spec: Any, out: Path, root: Path | None = None) -> Path:
    """Copy a finished study's table and summary into ``root/NAME`` with their provenance.

    Parameters
    ----------
    spec : reports.study.spec.StudySpec
        The study.
    out : Path
        Its build folder (``results.parquet`` and ``summary.json`` of a complete run).
    root : Path
        The committed results' root (default :data:`PUBLISHED_ROOT`).

    Returns
    -------
    Path
        The published folder.

    Raises
    ------
    ValueError
        When the study is not complete, or its summary is not of this code version.
    """
    out = Path(out)
    summary = read_json(out / "summary.json")
    if not summary.get("complete"):
        size = summary.get("size", {})
        raise ValueError(
            f"{out}: the study is not complete ({size.get('finished')} of "
            f"{size.get('tasks')} tasks): finish it (rerun it2rrr study) first"
        )
    version = code_version()
    if summary.get("code_version") != version:
        raise ValueError(
            f"{out}: its results are of code version {summary.get('code_version')}, "
            f"this checkout's is {version}: rerun the study before publishing"
        )
    dest = published_folder(spec.name, root)
    dest.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(dest / "results.parquet", (out / "results.parquet").read_bytes())
    write_json_atomic(dest / "summary.json", summary)
    write_json_atomic(dest / "provenance.json", {
        "schema": PUBLISHED_SCHEMA, "study": spec.name, "code_version": version,
        "git_commit": summary.get("git_commit") or git_commit(),
        "spec": _relative(spec.path), "spec_sha256": _sha256(Path(spec.path)),
        "scenarios": spec.made.config_path,
        "scenarios_sha256": _sha256(REPO_ROOT / spec.made.config_path)
        if (REPO_ROOT / spec.made.config_path).is_file() else None,
        "cpu": summary.get("cpu") or cpu_model(), "workers": summary.get("workers"),
        "wall_time_s": summary.get("wall_time_s"), "task_time_s": summary.get("task_time_s"),
        **_records_span(out), "size": summary.get("size"),
    })  # fmt: skip
    return dest


def _records_span(out: Path) -> dict[str, Any]:
    """When the run wrote its first and its last task record (UTC), and the span between.

    The wall time of the run that computed the tasks: ``summary.json`` has the last run's,
    which is a few seconds when a rerun found every task finished.
    """
    import datetime as dt

    times = sorted(p.stat().st_mtime for p in (Path(out) / "tasks").glob("*.json"))
    if not times:
        return {"first_record": None, "last_record": None, "records_span_s": None}

    def iso(t: float) -> str:
        return dt.datetime.fromtimestamp(t, dt.UTC).isoformat(timespec="seconds")

    return {"first_record": iso(times[0]), "last_record": iso(times[-1]),
            "records_span_s": times[-1] - times[0]}  # fmt: skip


def published_rows(folder: Path) -> list[dict[str, Any]]:
    """The rows of a published (or any) study folder's ``results.parquet``.

    Parameters
    ----------
    folder : Path
        The folder.
    """
    from reports.study.store import read_table

    return read_table(Path(folder)).to_pylist()


def _same(a: Any, b: Any) -> bool:
    """Equal bit for bit: floats by their IEEE-754 bits (NaN equal to NaN), lists elementwise."""
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack("<d", a) == struct.pack("<d", b) or (math.isnan(a) and math.isnan(b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


#: The columns that name the code version (the task key is a hash over it), left out of the
#: comparison of a task rerun by another code version.
VERSION_COLUMNS = ("task", "code_version")


def compare_rows(
    old: list[dict[str, Any]], new: list[dict[str, Any]], across_versions: bool = False
) -> str | None:
    """The first difference between two lists of one task's rows, or None when identical.

    Parameters
    ----------
    old, new : list of dict
        Rows of the results table (the same task), in table order.
    across_versions : bool
        The new rows come from another code version: :data:`VERSION_COLUMNS` are not
        compared (every number still is).
    """
    skip = set(TIMING_COLUMNS) | (set(VERSION_COLUMNS) if across_versions else set())
    if len(old) != len(new):
        return f"{len(new)} rows against {len(old)} published"
    for i, (a, b) in enumerate(zip(old, new, strict=True)):
        for column in sorted(set(a) | set(b)):
            if column in skip:
                continue
            if not _same(a.get(column), b.get(column)):
                return (f"row {i} ({a.get('row')}, Case {a.get('case')}, "
                        f"{a.get('eval_condition')}): {column} is {b.get(column)!r}, "
                        f"published {a.get(column)!r}")  # fmt: skip
    return None


def _roundtrip(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows as a published table gives them back (through Parquet)."""
    from reports.study.store import read_table, write_table

    with tempfile.TemporaryDirectory() as tmp:
        write_table(Path(tmp), rows)
        return read_table(Path(tmp)).to_pylist()


def verify_published(
    spec: Any, tasks: list[Task], folder: Path, count: int, seed: int, **run_options: Any
) -> dict[str, Any]:
    """Rerun ``count`` tasks of a published table at random; compare their rows bit for bit.

    Parameters
    ----------
    spec : reports.study.spec.StudySpec
        The study.
    tasks : list of Task
        Its tasks (:func:`reports.study.runner.make_tasks`, this checkout's code version).
    folder : Path
        The published folder.
    count : int
        Tasks to rerun.
    seed : int
        Seed of the choice.
    **run_options
        Passed to :func:`reports.study.execute.run_study` (``workers``, ``progress``...).

    Returns
    -------
    dict
        ``checked``, ``identical``, ``seed``, ``cpu``, ``tasks`` (``file_name``, ``identical``,
        ``difference``), ``across_versions`` (None, or the published code version when this
        checkout's differs: its tasks are then matched to the published ones by everything
        but the code version, and every number of their rows compared) and ``reason``
        (None, or why nothing could be checked: the scenario or study file differs from the
        one the results came from).
    """
    from reports.study.execute import run_study
    from reports.study.store import table_rows

    rows = published_rows(folder)
    by_task: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_task.setdefault(row["task"], []).append(row)
    result: dict[str, Any] = {"checked": 0, "identical": 0, "seed": seed, "cpu": cpu_model(),
                              "tasks": [], "reason": None, "across_versions": None}  # fmt: skip
    published = sorted({r["code_version"] for r in rows})
    keys = {t.key: t.key for t in tasks}
    if tasks and not any(k in by_task for k in keys) and len(published) == 1:
        # Another code version: the same task is the one with the published version's key.
        result["across_versions"] = published[0]
        keys = {t.key: dataclasses.replace(t, code_version=published[0]).key for t in tasks}
    candidates = [t for t in tasks if keys[t.key] in by_task]
    if not candidates:
        result["reason"] = (
            "no published task has this checkout's cells: the scenario or study file differs "
            "from the one the results came from")  # fmt: skip
        return result
    chosen = np.random.default_rng(seed).choice(len(candidates), min(count, len(candidates)),
                                                replace=False)  # fmt: skip
    sample = [candidates[i] for i in sorted(chosen)]
    across = result["across_versions"] is not None
    with tempfile.TemporaryDirectory(prefix="it2rrr-verify-") as tmp:
        run = run_study(spec, Path(tmp), tasks=sample, **run_options)
        for task in sample:
            entry = {"file_name": task.file_name, "identical": False, "difference": None}
            if task.key not in run.records:
                entry["difference"] = "the task failed: " + "; ".join(
                    str(e) for t, e in run.failures if t.key == task.key)  # fmt: skip
            else:
                new = _roundtrip(table_rows([task], run.records))
                entry["difference"] = compare_rows(by_task[keys[task.key]], new, across)
                entry["identical"] = entry["difference"] is None
            result["tasks"].append(entry)
    result["checked"] = len(sample)
    result["identical"] = sum(e["identical"] for e in result["tasks"])
    return result


def report_summary(
    spec: Any,
    folder: Path,
    out: Path,
    verification: dict[str, Any] | None = None,
    compare: Path | None = None,
) -> dict[str, Any]:
    """Write ``out/summary.json`` from a published study: its statistics recomputed here.

    Parameters
    ----------
    spec : reports.study.spec.StudySpec
        The study.
    folder : Path
        The published folder.
    out : Path
        The report's study folder (``summary.json`` and ``figures/``).
    verification : dict, optional
        :func:`verify_published`'s result, shown on the page.
    compare : Path, optional
        Another published study repeating cells of this one (robust tuning, say): compared
        with it seed by seed (:func:`reports.study.compare.compare_studies`).

    Returns
    -------
    dict
        The run's summary with its analysis recomputed from the published table,
        ``published``: the provenance, this checkout's code version, whether it matches, and
        the verification; and ``compared`` (None without ``compare``): the other study's
        ``study``, ``description``, ``provenance`` and ``cells``.
    """
    from reports.study.compare import compare_studies
    from reports.study.summary import analysis

    folder, out = Path(folder), Path(out)
    summary = read_json(folder / "summary.json")
    provenance = read_json(folder / "provenance.json")
    version = code_version()
    figures = out / "figures"
    if figures.exists():
        shutil.rmtree(figures)
    rows = published_rows(folder)
    summary.update(analysis(rows, figures))
    summary["compared"] = None
    if compare is not None:
        other = read_json(Path(compare) / "summary.json")
        summary["compared"] = {
            "study": other.get("study"), "description": other.get("description"),
            "provenance": read_json(Path(compare) / "provenance.json"),
            "cells": compare_studies(published_rows(Path(compare)), rows),
        }  # fmt: skip
    summary["published"] = {
        **provenance, "folder": _relative(folder), "code_version_now": version,
        "matches": provenance.get("code_version") == version, "verification": verification,
    }  # fmt: skip
    write_json_atomic(out / "summary.json", summary)
    return summary
