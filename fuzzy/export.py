"""Standalone C export of a controller: a self-contained ``name.c`` / ``name.h`` pair.

The body is CasADi's own generated C (straight-line code over local variables, no
allocation, only ``<math.h>``); a thin wrapper with a plain signature is appended and
declared in ``name.h``. The pair compiles with ``cc -c -std=c99 -Wall -pedantic`` without
warnings and needs no CasADi headers or library (link with ``-lm``).

C signatures (``double`` throughout; inputs are the raw error and error rate, the
normalised universe is reached through the gains):

* T1, gains as arguments::

      double name(double e, double de, double k_p, double k_d, double k_o);

* T1, gains baked in::

      double name(double e, double de);

* IT2, gains as arguments / baked in::

      double name(double e, double de, double k_p, double k_d, double k_o,
                  double *y_l, double *y_r);
      double name(double e, double de, double *y_l, double *y_r);

The return value is ``u = k_o * FLC(sat(k_p e), sat(k_d de))``. For IT2, ``*y_l`` and
``*y_r`` receive the normalised type-reduced interval (before ``k_o``), when the
pointers are not NULL. A NaN input gives NaN. The functions are reentrant (no static
state). The ``.c`` also defines CasADi's generic entry points ``name_casadi*``; only the
functions declared in ``name.h`` are the supported interface.
"""

from __future__ import annotations

import re
import tempfile
from pathlib import Path
from typing import Any

import casadi as ca

__all__ = ["export_c", "c_signature"]

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def c_signature(is_it2: bool, baked: bool, name: str) -> str:
    """Return the C prototype (without the trailing semicolon) of an exported controller.

    Parameters
    ----------
    is_it2 : bool
        Interval Type-2 (adds the ``y_l``/``y_r`` out-pointers).
    baked : bool
        Gains baked in (no ``k_p, k_d, k_o`` arguments).
    name : str
        C identifier.

    Returns
    -------
    str
    """
    args = ["double e", "double de"]
    if not baked:
        args += ["double k_p", "double k_d", "double k_o"]
    if is_it2:
        args += ["double *y_l", "double *y_r"]
    return f"double {name}({', '.join(args)})"


def _export_function(controller: Any, name: str, gains: tuple[float, float, float] | None):
    e, de = ca.SX.sym("e"), ca.SX.sym("de")
    if gains is None:
        k = [ca.SX.sym(s) for s in ("k_p", "k_d", "k_o")]
        inputs = [e, de, *k]
    else:
        k = [float(g) for g in gains]
        inputs = [e, de]
    out = controller.function(k[0] * e, k[1] * de)
    out = list(out) if isinstance(out, tuple | list) else [out]
    out[0] = k[2] * out[0]
    names_in = ["e", "de"] + ([] if gains is not None else ["k_p", "k_d", "k_o"])
    return ca.Function(
        name + "_casadi", inputs, out, names_in, list(controller.output_names)
    )


def export_c(
    controller: Any, directory: Any, name: str, gains: tuple[float, float, float] | None = None
) -> tuple[Path, Path]:
    """Write ``directory/name.c`` and ``directory/name.h`` for a controller.

    Parameters
    ----------
    controller : T1Controller or IT2Controller
        The controller; its :attr:`function` is exported.
    directory : str or os.PathLike
        Destination folder (created if missing).
    name : str
        C identifier for the entry point and the file names.
    gains : (k_p, k_d, k_o) or None
        Baked-in PD gains, or None to take them as arguments.

    Returns
    -------
    (pathlib.Path, pathlib.Path)
        The ``.c`` and ``.h`` paths.

    Raises
    ------
    ValueError
        If ``name`` is not a C identifier or ``gains`` is not three finite numbers.
    """
    if not isinstance(name, str) or not _IDENT.match(name):
        raise ValueError(f"C export name must be a C identifier, got {name!r}")
    if gains is not None:
        gains = tuple(float(g) for g in gains)
        if len(gains) != 3 or not all(abs(g) < float("inf") for g in gains):
            raise ValueError(f"gains must be three finite numbers (k_p, k_d, k_o), got {gains}")
    is_it2 = len(controller.output_names) == 3
    fn = _export_function(controller, name, gains)
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{name}.c", {"with_header": False, "with_export": False})
        cg.add(fn)
        cg.generate(tmp + "/")
        body = (Path(tmp) / f"{name}.c").read_text()

    proto = c_signature(is_it2, gains is not None, name)
    guard = f"{name.upper()}_H"
    kind = "interval Type-2" if is_it2 else "Type-1"
    gain_doc = (
        f"Gains baked in: k_p = {gains[0]!r}, k_d = {gains[1]!r}, k_o = {gains[2]!r}."
        if gains is not None
        else "Gains k_p, k_d, k_o are arguments."
    )
    doc = (
        f"/* {name}: {kind} PD-like Mamdani fuzzy controller (it2rrr, issue 3).\n"
        f" * u = k_o * FLC(sat(k_p * e), sat(k_d * de)), sat = clip to [-1, 1].\n"
        f" * {gain_doc}\n"
        f" * K = {controller.settings.n_points} output points"
        + (f", type reducer {controller.settings.type_reducer}" if is_it2 else "")
        + ".\n"
        + (" * *y_l, *y_r (if not NULL): normalised interval [y_l, y_r] before k_o.\n"
           if is_it2 else "")
        + " * NaN in gives NaN out. Reentrant, no allocation; C99, link with -lm.\n */\n"
    )
    header = (
        f"{doc}#ifndef {guard}\n#define {guard}\n\n#ifdef __cplusplus\nextern \"C\" {{\n#endif\n\n"
        f"{proto};\n\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {guard} */\n"
    )

    n_args = 2 if gains is not None else 5
    arg_names = ["e", "de", "k_p", "k_d", "k_o"][:n_args]
    lines = [
        f"{proto} {{",
        f"  const casadi_real* arg[{max(fn.sz_arg(), 1)}];",
        f"  casadi_real* res[{max(fn.sz_res(), 1)}];",
        f"  casadi_int iw[{max(fn.sz_iw(), 1)}];",
        f"  casadi_real w[{max(fn.sz_w(), 1)}];",
        "  double u = 0;",
    ]
    lines += [f"  arg[{i}] = &{a};" for i, a in enumerate(arg_names)]
    lines.append("  res[0] = &u;")
    if is_it2:
        lines += ["  res[1] = y_l;", "  res[2] = y_r;"]
    lines += [f"  {name}_casadi(arg, res, iw, w, 0);", "  return u;", "}"]
    source = (
        f"{doc}#include \"{name}.h\"\n\n{body}\n/* Public entry point, declared in {name}.h. */\n"
        + "\n".join(lines)
        + "\n"
    )
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    c_path, h_path = directory / f"{name}.c", directory / f"{name}.h"
    c_path.write_text(source)
    h_path.write_text(header)
    return c_path, h_path
