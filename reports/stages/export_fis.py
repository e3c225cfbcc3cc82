"""``it2rrr export-fis``: a tuned fuzzy controller as MATLAB ``.fis`` or IEEE 1855 FML files.

There is one controller per active joint, so ``--out FILE`` names three files: the joint
number is appended to FILE's stem, ``DIR/NAME_joint1.EXT``, ``DIR/NAME_joint2.EXT`` and
``DIR/NAME_joint3.EXT`` (EXT is FILE's suffix, or ``.fis`` / ``.fml`` when FILE has none).
A suffix naming the other format (``--format fis --out x.fml``, any case) is refused; any
other suffix (``x.txt``, ``x.v2``) is kept as given, the text being that of ``--format``.
Joint i holds the normalised controller and its tuned gains ``K_pi, K_di, K_oi`` (read from
``BUILD/tune_NAME.json``); it applies ``tau_i = K_oi * FLC(sat(K_pi e_i), sat(K_di de_i))``
with ``e_i = theta_measured - theta_desired`` (rad, the sign Table 1 is written for) and
``de_i`` its rate (rad/s), ``tau_i`` in N m. Mapping, scaling and what each format cannot
say: :mod:`fuzzy.fis` and :mod:`fuzzy.fml`.

The linear PD has no fuzzy sets and is refused. :func:`write_interchange` writes both
formats of all three joints into one folder (used by ``make export``).

``--robot NAME`` writes a described robot's controllers, one file per actuated joint
(``_joint1`` .. ``_jointN``), from ``BUILD/robots/NAME/tune_NAME.json``
(:func:`reports.control.robots.robot_build`); a prismatic joint's ``e_i`` is in m and its
output a force, N.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from fuzzy.fis import to_fis
from fuzzy.fml import to_fml
from model.description import list_robots
from reports.control.laws import PAPER_JOINTS
from reports.control.registry import controller, controller_names, joint_count, joint_output_gains
from reports.control.robots import PAPER_ROBOT, ROBOT_HELP, robot_build, robot_setup
from reports.files.io import atomic_write_bytes, check_writable
from reports.files.paths import tune_path
from reports.records.typed import TuneRecord
from reports.stages import add_build_argument

#: Format -> (writer, default suffix).
FORMATS = {"fis": (to_fis, ".fis"), "fml": (to_fml, ".fml")}


def _spec(kind: str) -> Any:
    spec = controller(kind)
    if spec.fuzzy is None:
        fuzzy_names = [n for n in controller_names() if controller(n).fuzzy is not None]
        raise ValueError(
            f"controller {kind!r} has no fuzzy sets ({spec.description}): nothing to write "
            f"as .fis or FML; choose one of {fuzzy_names}"
        )
    return spec


def joint_paths(out: Path, fmt: str, n_joints: int = PAPER_JOINTS) -> list[Path]:
    """The files that ``--out out`` names: ``stem_joint{1,2,3}`` + suffix, one per joint.

    Parameters
    ----------
    out : pathlib.Path
        The ``--out`` path.
    fmt : {"fis", "fml"}
        The format (its suffix when ``out`` has none).
    n_joints : int
        Actuated joints (3: the paper's robot).

    Raises
    ------
    ValueError
        When ``out``'s suffix is the other format's (``.fml`` for ``fis``): FIS text in a
        ``.fml`` file. Other suffixes are kept.
    """
    for other, (_, other_suffix) in FORMATS.items():
        if other != fmt and out.suffix.lower() == other_suffix:
            raise ValueError(
                f"--out {out}: the suffix {out.suffix} is that of --format {other}, "
                f"not of --format {fmt} (choose one)"
            )
    suffix = out.suffix or FORMATS[fmt][1]
    stem = out.stem if out.suffix else out.name
    return [out.with_name(f"{stem}_joint{j}{suffix}") for j in range(1, n_joints + 1)]


def _write(kind: str, gains: Any, fmt: str, paths: list[Path]) -> list[Path]:
    spec = _spec(kind)
    vector = spec.check_gains(gains)
    fuzzy = spec.fuzzy(vector)  # a controller whose sets are tuned gets them from the vector
    writer = FORMATS[fmt][0]
    k_p, k_d, k_o = joint_output_gains(kind, vector)
    texts = [writer(fuzzy, (k_p[j], k_d[j], k_o[j]), name=f"{kind}_joint{j + 1}")
             for j in range(len(k_p))]  # fmt: skip
    return [atomic_write_bytes(p, text.encode()) for p, text in zip(paths, texts, strict=True)]


def write_interchange(kind: str, gains: Any, out_dir: Path) -> list[Path]:
    """Write ``{kind}_joint{1,2,3}.fis`` and ``.fml`` into ``out_dir`` (one per joint).

    Parameters
    ----------
    kind : str
        A registered fuzzy controller (``t1``, ``it2``).
    gains : sequence of float
        Its tuned vector, order of its ``gain_names`` (the 9 gains
        :data:`reports.control.registry.GAIN_NAMES` first; a robot of ``n`` actuated joints
        has ``3 n``, :meth:`reports.control.registry.Controller.names`).
    out_dir : pathlib.Path
        Destination folder (created when missing).

    Returns
    -------
    list of pathlib.Path
        The six files, ``.fis`` of joints 1-3 then ``.fml`` of joints 1-3 (``2 n`` for ``n``
        joints).

    Raises
    ------
    ValueError
        For a controller without fuzzy sets, or invalid gains.
    """
    _spec(kind)
    n_joints = joint_count(kind, gains)
    written = []
    for fmt, (_, suffix) in FORMATS.items():
        paths = joint_paths(Path(out_dir) / f"{kind}{suffix}", fmt, n_joints)
        for path in paths:
            check_writable(path)
        written += _write(kind, gains, fmt, paths)
    return written


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``export-fis``."""
    parser = subparsers.add_parser(
        "export-fis",
        help="write a tuned fuzzy controller as MATLAB .fis or IEEE 1855 FML (one file per joint)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--controller", choices=controller_names(), required=True)
    parser.add_argument("--format", choices=tuple(FORMATS), default="fis", help="default: fis")
    parser.add_argument(
        "--out", type=Path, required=True, help="FILE: writes FILE's stem + _joint{1,2,3}"
    )
    add_build_argument(parser)
    parser.add_argument("--robot", choices=list_robots(), default=PAPER_ROBOT, help=ROBOT_HELP)
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Write the joint files (one per actuated joint); return the exit status."""
    _spec(args.controller)
    setup = robot_setup(args.robot)
    paths = joint_paths(args.out, args.format, setup.n_joints)
    for path in paths:
        check_writable(path)
    record = tune_path(robot_build(args.build, args.robot), args.controller)
    gains = TuneRecord.read(record, args.controller).gains
    controller(args.controller).check_gains(gains, setup.n_joints)  # a record of this robot
    for path in _write(args.controller, gains, args.format, paths):
        print(path)
    return 0
