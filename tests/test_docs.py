"""Every public function and class is documented, and every parameter is named in its docstring.

A parameter counts as documented when its name starts an entry of the numpy-style
``Parameters`` (or ``Other Parameters``) section: a line ``name : type`` or, for several
parameters sharing one description, ``name, other : type`` (the same anchoring as
python-control's docstring test). A dataclass's constructor parameters are its fields, so
its ``Attributes`` section counts too (numpy's convention for result objects), as do field
docstrings written Sphinx style, a string literal after the field.
"""

import ast
import dataclasses
import importlib
import inspect
import pkgutil
import re
import textwrap

import pytest


def _modules():
    """Every module of the four packages that declares its public names (``__all__``)."""
    names = []
    for package in ("model", "fuzzy", "sso", "reports"):
        names.append(package)
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, f"{package}."):
            if info.name.split(".")[-1].startswith("_"):
                continue
            names.append(info.name)
    return [n for n in names if hasattr(importlib.import_module(n), "__all__")]


MODULES = _modules()


def _public_callables():
    seen = set()
    for name in MODULES:
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if not callable(obj) or id(obj) in seen:
                continue
            seen.add(id(obj))
            yield f"{name}.{attr}", obj
            if inspect.isclass(obj):
                for meth_name, meth in vars(obj).items():
                    if meth_name.startswith("_") or not inspect.isfunction(meth):
                        continue
                    yield f"{name}.{attr}.{meth_name}", meth


def _attribute_docstrings(cls) -> str:
    """Field docstrings written as string literals after each field (Sphinx style)."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError):
        return ""
    body = tree.body[0].body
    out = []
    for field, after in zip(body, body[1:], strict=False):
        if (
            isinstance(field, ast.AnnAssign)
            and isinstance(field.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            out.append(f"{field.target.id}: {after.value.value}")
    return "\n".join(out)


# A numpy section header: a title line underlined with dashes.
_SECTION = re.compile(r"^([A-Za-z][A-Za-z ]*)\n-{3,}[ \t]*$", re.MULTILINE)
_PARAMETER_SECTIONS = ("Parameters", "Other Parameters")


def _parameters_section(doc: str, titles: tuple[str, ...] = _PARAMETER_SECTIONS) -> str:
    """The text of the sections named ``titles`` (default the parameter sections)."""
    headers = list(_SECTION.finditer(doc))
    parts = []
    for k, header in enumerate(headers):
        if header.group(1).strip() in titles:
            end = headers[k + 1].start() if k + 1 < len(headers) else len(doc)
            parts.append(doc[header.end() : end])
    return "\n".join(parts)


def _documents(section: str, name: str) -> bool:
    """Whether ``name`` starts an entry (``name :`` or ``a, name, b :``) of ``section``."""
    entry = rf"^[ \t]*(?:\w+[ \t]*,[ \t]*)*{re.escape(name)}(?:[ \t]*,[ \t]*\w+)*[ \t]*:"
    return re.search(entry, section, re.MULTILINE) is not None


ITEMS = sorted(_public_callables(), key=lambda item: item[0])


@pytest.mark.parametrize("qualname, obj", ITEMS, ids=[q for q, _ in ITEMS])
def test_documented_with_every_parameter(qualname, obj):
    doc = inspect.getdoc(obj) or ""
    assert doc.strip(), f"{qualname} has no docstring"
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:
        signature = inspect.signature(target)
    except (TypeError, ValueError):
        return
    titles = (*_PARAMETER_SECTIONS, "Attributes") if dataclasses.is_dataclass(obj) else None
    section = _parameters_section(doc, titles) if titles else _parameters_section(doc)
    if inspect.isclass(obj):
        section = section + "\n" + _attribute_docstrings(obj)
    for parameter in signature.parameters.values():
        if parameter.name in ("self", "cls") or parameter.kind in (
            parameter.VAR_POSITIONAL,
            parameter.VAR_KEYWORD,
        ):
            continue
        assert _documents(section, parameter.name), (
            f"{qualname}: parameter {parameter.name!r} has no entry in the Parameters section"
        )
