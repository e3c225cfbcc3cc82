"""Every Python example in the README runs, and its layout table is the code's layers."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_has_examples():
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(BLOCKS[index], f"README.md block {index}", "exec"), {})


def test_the_layout_table_matches_the_layers():
    from reports import LAYERS

    rows = re.findall(r"^\| (\d+) \| `([a-z_]+)(?:/|\.py)` \|", README.read_text(), re.M)
    table = {name: int(rank) for rank, name in rows}
    assert table == {name: rank for rank, layer in enumerate(LAYERS) for name in layer}
