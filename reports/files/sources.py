"""The project's source files a module runs: its imports, followed through the checkout.

Read from the source with :mod:`ast`, nothing is imported, so this runs on any Python with
only the standard library (``report.mk`` calls it before the virtual environment exists).
Every import counts, also one inside a function: a module's sources are everything it may
run. Importing ``a.b.c`` runs ``a/__init__.py`` and ``a/b/__init__.py`` first, so they count
too. A package whose ``__init__.py`` imports :mod:`pkgutil` discovers its modules (as
:mod:`reports.optimizers` registers every optimizer module): it runs all of them. The same
graph gives ``report.mk`` each stage's prerequisites, the study the sources its code version
hashes, and the tests the layer order of ``reports``.

Run as a script, it prints the sources of the modules named on the command line, one path
per line, relative to the checkout::

    python3 reports/files/sources.py reports.stages.tune
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterable
from functools import cache
from pathlib import Path

__all__ = [
    "PACKAGES", "ROOT", "imported_modules", "imported_names", "module_file", "module_sources",
    "project_modules",
]  # fmt: skip

#: The checkout (the folder holding ``reports/``).
ROOT: Path = Path(__file__).resolve().parents[2]
#: The project's top-level packages; imports of anything else are not followed.
PACKAGES: tuple[str, ...] = ("model", "fuzzy", "sso", "reports")


def module_file(name: str, root: Path = ROOT) -> Path | None:
    """Return the file of module ``name`` (a package's ``__init__.py``), or None.

    Parameters
    ----------
    name : str
        A dotted module name such as ``"reports.files.io"``.
    root : Path
        The checkout.
    """
    base = root.joinpath(*name.split("."))
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_names(source: str, package: str = "", filename: str = "<source>") -> list[str]:
    """Return every dotted name the import statements of ``source`` name, relative ones resolved.

    ``from pkg import name`` gives ``pkg`` and ``pkg.name`` (``name`` may be a submodule).

    Parameters
    ----------
    source : str
        Python source text (a module, or a notebook's code cell).
    package : str
        The package the source sits in, against which relative imports resolve.
    filename : str
        Named in a SyntaxError.
    """
    names: list[str] = []
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.append(base)
            names += [f"{base}.{alias.name}" for alias in node.names if alias.name != "*"]
    return names


def project_modules(names: Iterable[str], root: Path = ROOT) -> tuple[str, ...]:
    """Return the project modules among dotted ``names``, each after the packages on its way.

    Parameters
    ----------
    names : iterable of str
        Dotted names, as :func:`imported_names` gives them.
    root : Path
        The checkout.
    """
    found: list[str] = []
    for name in names:
        parts = name.split(".")
        if parts[0] not in PACKAGES:
            continue
        for i in range(1, len(parts) + 1):  # the packages on the way are run first
            prefix = ".".join(parts[:i])
            if module_file(prefix, root) is not None and prefix not in found:
                found.append(prefix)
    return tuple(found)


@cache
def _imports(path: Path, root: Path) -> tuple[str, ...]:
    """The project modules ``path`` names in its import statements, resolved."""
    here = _module_name(path, root)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    names = imported_names(path.read_text(encoding="utf-8"), package, str(path))
    if path.name == "__init__.py" and "pkgutil" in names:  # discovers its modules: runs all
        names += [f"{here}.{p.stem}" for p in sorted(path.parent.glob("*.py")) if p != path]
    return project_modules(names, root)


def imported_modules(name: str, root: Path = ROOT) -> tuple[str, ...]:
    """Return the project modules that module ``name`` imports directly (not transitively).

    Parameters
    ----------
    name : str
        A dotted module name.
    root : Path
        The checkout.

    Raises
    ------
    ValueError
        For a module that is not a file of the checkout.
    """
    path = module_file(name, root)
    if path is None:
        raise ValueError(f"no module {name!r} under {root}")
    return _imports(path.resolve(), root.resolve())


def module_sources(names: Iterable[str], root: Path = ROOT) -> tuple[Path, ...]:
    """Return every project file that importing the modules ``names`` may run, sorted.

    Parameters
    ----------
    names : iterable of str
        Dotted module names (``"reports.stages.tune"``).
    root : Path
        The checkout.

    Returns
    -------
    tuple of Path
        Absolute paths: the modules themselves, the packages they sit in, and everything they
        import, transitively.
    """
    root = root.resolve()
    todo = list(names)
    for name in list(todo):  # a module runs the packages it sits in
        parts = name.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        todo += imported_modules(name, root)
    return tuple(sorted(module_file(n, root) for n in seen))


def main(argv: list[str] | None = None) -> int:
    """Print the sources of the modules named in ``argv``, relative to the checkout."""
    names = sys.argv[1:] if argv is None else argv
    try:
        paths = module_sources(names)
    except ValueError as error:
        print(f"sources: {error}", file=sys.stderr)
        return 2
    print("\n".join(str(p.relative_to(ROOT)) for p in paths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
