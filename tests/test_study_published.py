"""Committed study results: published, verified row by row, turned into the report's summary."""

import json
import math

import pytest
from _tiny_study import run_tiny_study


@pytest.fixture
def study(tmp_path, monkeypatch):
    pytest.importorskip("pyarrow")
    import reports.study.published as published
    from reports.cli import main

    monkeypatch.setattr(published, "PUBLISHED_ROOT", tmp_path / "results")
    spec, out = run_tiny_study(tmp_path, "pub")
    return main, spec, out, tmp_path / "results" / "pub"


def _base(spec, out):
    return ["study", "--spec", str(spec), "--out", str(out), "--workers", "1", "--no-progress"]


def test_publish_copies_the_table_and_summary_with_their_provenance(study):
    from reports.study.runner import code_version

    main, spec, out, folder = study
    assert main([*_base(spec, out), "--publish"]) == 0
    assert sorted(p.name for p in folder.iterdir()) == [
        "provenance.json", "results.parquet", "summary.json"]  # fmt: skip
    assert (folder / "results.parquet").read_bytes() == (out / "results.parquet").read_bytes()
    provenance = json.loads((folder / "provenance.json").read_text())
    assert provenance["code_version"] == code_version()
    assert len(provenance["spec_sha256"]) == 64 and provenance["cpu"]


def test_an_incomplete_study_is_not_published(study, capsys):
    main, spec, out, folder = study
    summary = json.loads((out / "summary.json").read_text())
    summary["complete"] = False
    (out / "summary.json").write_text(json.dumps(summary))
    assert main([*_base(spec, out), "--publish"]) == 2
    assert "not complete" in capsys.readouterr().err and not folder.exists()


def test_verify_reruns_published_tasks_bit_for_bit_when_the_build_has_none(study, tmp_path, capsys):
    main, spec, out, folder = study
    assert main([*_base(spec, out), "--publish"]) == 0
    capsys.readouterr()
    empty = tmp_path / "fresh"  # a fresh clone: no build folder, only the committed results
    assert main([*_base(spec, empty), "--verify", "2", "--verify-seed", "3"]) == 0
    assert "2 of 2 tasks bit-identical to the committed results" in capsys.readouterr().out


def test_a_published_row_this_code_does_not_give_again_fails(study, tmp_path, capsys):
    from reports.study.published import published_rows
    from reports.study.store import write_table

    main, spec, out, folder = study
    assert main([*_base(spec, out), "--publish"]) == 0
    rows = published_rows(folder)
    for row in rows:  # one ulp on every task's tuned RMSE
        if row["row"] == "tuning":
            row["rmse_cartesian"] = math.nextafter(row["rmse_cartesian"], math.inf)
    write_table(folder, rows)
    capsys.readouterr()
    assert main([*_base(spec, tmp_path / "fresh"), "--verify", "1"]) == 1
    err = capsys.readouterr().err
    assert "rmse_cartesian is" in err and "published" in err


def _as_another_code_version(folder, version, keys=True):
    """Rewrite a published table as if another code version had made the same numbers."""
    import dataclasses

    from reports.study.published import published_rows
    from reports.study.runner import code_version, make_tasks
    from reports.study.spec import load_spec
    from reports.study.store import write_table

    rows = published_rows(folder)
    now = {t.key: t for t in make_tasks(load_spec(folder.parents[1] / "pub.toml"))}
    for row in rows:
        task = now[row["task"]]
        assert task.code_version == code_version() == row["code_version"]
        row["code_version"] = version
        row["task"] = dataclasses.replace(task, code_version=version).key if keys else "0" * 20
    write_table(folder, rows)
    return rows


def test_results_of_another_code_version_are_verified_number_for_number(study, tmp_path, capsys):
    main, spec, out, folder = study
    assert main([*_base(spec, out), "--publish"]) == 0
    _as_another_code_version(folder, "0123456789abcdef")
    capsys.readouterr()
    assert main([*_base(spec, tmp_path / "fresh"), "--verify", "2"]) == 0
    printed = capsys.readouterr().out
    assert "2 of 2 tasks bit-identical" in printed and "code version 0123456789abcdef" in printed


def test_another_code_version_that_gives_other_numbers_fails(study, tmp_path, capsys):
    from reports.study.published import published_rows
    from reports.study.store import write_table

    main, spec, out, folder = study
    assert main([*_base(spec, out), "--publish"]) == 0
    rows = _as_another_code_version(folder, "0123456789abcdef")
    for row in rows:
        row["max_error"] = math.nextafter(row["max_error"], math.inf)
    write_table(folder, rows)
    capsys.readouterr()
    assert main([*_base(spec, tmp_path / "fresh"), "--verify", "1"]) == 1
    assert "max_error is" in capsys.readouterr().err
    assert published_rows(folder)[0]["code_version"] == "0123456789abcdef"


def test_results_of_other_cells_are_not_verified_and_say_why(study, tmp_path, capsys):
    main, spec, out, folder = study
    assert main([*_base(spec, out), "--publish"]) == 0
    _as_another_code_version(folder, "0123456789abcdef", keys=False)
    capsys.readouterr()
    assert main([*_base(spec, tmp_path / "fresh"), "--verify", "1"]) == 2
    assert "scenario or study file differs" in capsys.readouterr().err


def test_the_report_summary_is_recomputed_from_the_published_table(study, tmp_path):
    main, spec, out, folder = study
    assert main([*_base(spec, out), "--publish"]) == 0
    report = tmp_path / "report"
    assert main([*_base(spec, report), "--from-published", "--verify", "1",
                 "--verify-seed", "0"]) == 0  # fmt: skip
    summary = json.loads((report / "summary.json").read_text())
    published = summary["published"]
    assert published["matches"] and published["code_version_now"] == published["code_version"]
    assert published["verification"]["checked"] == 1
    assert published["verification"]["identical"] == 1
    assert summary["figures"] and all(
        (report / "figures" / f).is_file() for f in summary["figures"]
    )
    original = json.loads((folder / "summary.json").read_text())
    assert summary["statistics"]["cells"] == original["statistics"]["cells"]


def test_compare_rows_is_bit_exact_and_ignores_timing():
    from reports.study.published import compare_rows

    row = {"row": "tuning", "case": "I", "x": 0.0, "y": [1.0, math.nan], "wall_time_s": 1.0}
    assert compare_rows([row], [dict(row, wall_time_s=2.0)]) is None
    assert compare_rows([row], [dict(row, y=[1.0, math.nan])]) is None  # NaN is NaN
    assert "x is -0.0" in compare_rows([row], [dict(row, x=-0.0)])
    assert "y is" in compare_rows([row], [dict(row, y=[math.nextafter(1.0, 2.0), math.nan])])
    assert compare_rows([row], []) == "0 rows against 1 published"
