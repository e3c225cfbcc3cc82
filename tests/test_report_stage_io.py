"""The report stages without a build: missing inputs refused, atomic writes, CLI parsers."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from reports.files import io as files
from reports.stages import figures, tables


def test_figures_fail_cleanly_without_inputs(tmp_path):
    with pytest.raises(FileNotFoundError, match="tune_t1.json"):
        figures.build_figures(tmp_path)
    assert not (tmp_path / "figures" / "manifest.json").exists()


def test_render_refuses_without_results(tmp_path):
    from reports.stages import render

    with pytest.raises(FileNotFoundError, match="results.json"):
        render.render_report(tmp_path)
    assert not (tmp_path / "index.html").exists()


def test_atomic_write_leaves_old_file_on_failure(tmp_path):
    target = tmp_path / "results.json"
    files.write_json_atomic(target, {"a": 1})
    with pytest.raises(TypeError):
        files.write_json_atomic(target, {"a": object()})
    assert json.loads(target.read_text()) == {"a": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]


def test_cli_parsers_register_their_subcommands():
    from reports.stages import render

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    for module in (figures, tables, render):
        module.add_parser(sub)
    for name in ("figures", "tables", "render"):
        args = parser.parse_args([name, "--build", "somewhere"])
        assert args.build == Path("somewhere") and callable(args.func)
