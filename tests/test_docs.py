"""Every public function and class is documented, and every parameter is named in its docstring."""

import ast
import importlib
import inspect
import textwrap

import pytest

MODULES = [
    "model",
    "model.codegen",
    "model.simulation",
    "model.trajectory",
    "model.metrics",
    "fuzzy",
    "sso",
    "reports.scenarios",
    "reports.numpy_loop",
]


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
    if inspect.isclass(obj):
        doc = doc + "\n" + _attribute_docstrings(obj)
    for parameter in signature.parameters.values():
        if parameter.name in ("self", "cls") or parameter.kind in (
            parameter.VAR_POSITIONAL,
            parameter.VAR_KEYWORD,
        ):
            continue
        assert parameter.name in doc, f"{qualname}: parameter {parameter.name!r} undocumented"
