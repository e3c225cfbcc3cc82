"""The architecture holds: every import of ``reports`` points down its layers.

The layers are :data:`reports.LAYERS`; the imports are read from the source
(:mod:`reports.files.sources`), so a lazy import inside a function counts too.
"""

from pathlib import Path

import pytest

from reports import LAYERS
from reports.files.sources import PACKAGES, ROOT, imported_modules, module_sources

RANK = {name: rank for rank, layer in enumerate(LAYERS) for name in layer}


def _modules(package: str) -> list[str]:
    names = []
    for path in sorted((ROOT / package).rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def _layer(module: str) -> str | None:
    """The subpackage of ``reports`` a module belongs to (None: ``reports`` itself)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def test_every_subpackage_has_a_layer_and_says_what_it_holds():
    found = {p.name for p in (ROOT / "reports").iterdir() if (p / "__init__.py").exists()}
    found |= {p.stem for p in (ROOT / "reports").glob("*.py") if p.stem != "__init__"}
    assert found == set(RANK), "reports.LAYERS must name every subpackage and module"
    for name in found - {"cli"}:
        doc = (ROOT / "reports" / name / "__init__.py").read_text()
        assert doc.startswith('"""'), f"reports/{name}/__init__.py has no docstring"


@pytest.mark.parametrize("module", _modules("reports"))
def test_imports_point_down_the_layers(module):
    own = _layer(module)
    for target in imported_modules(module):
        if not target.startswith("reports.") or target == "reports":
            continue
        other = _layer(target)
        if own is None:  # reports/__init__.py imports nothing of its own package
            pytest.fail(f"{module} imports {target}")
        if other == own:
            continue
        assert RANK[other] < RANK[own], (
            f"{module} (layer {own}) imports {target} (layer {other}): "
            "a module may import only its own subpackage and lower layers"
        )


@pytest.mark.parametrize("package", ["model", "fuzzy", "sso"])
def test_the_core_packages_import_none_of_each_other(package):
    others = set(PACKAGES) - {package}
    for module in _modules(package):
        for path in module_sources([module]):
            top = Path(path).relative_to(ROOT).parts[0]
            assert top not in others, f"{module} runs {path}"


def test_a_wrong_import_is_caught(tmp_path):
    # The check can fail: a copy of the tree where files imports a higher layer.
    (tmp_path / "reports" / "files").mkdir(parents=True)
    (tmp_path / "reports" / "page").mkdir()
    for folder in ("reports", "reports/files", "reports/page"):
        (tmp_path / folder / "__init__.py").write_text('"""."""\n')
    (tmp_path / "reports" / "files" / "io.py").write_text("from reports.page import html\n")
    (tmp_path / "reports" / "page" / "html.py").write_text("")
    targets = imported_modules("reports.files.io", tmp_path)
    assert "reports.page.html" in targets
    assert RANK[_layer("reports.page.html")] > RANK[_layer("reports.files.io")]
