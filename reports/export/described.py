"""The standalone C of a described robot other than the paper's (``it2rrr export --robot NAME``).

Writes into ``BUILD/robots/NAME/export/`` (:func:`reports.control.robots.robot_build`):

* ``{c}_joint{1..n}.c/.h`` for every fuzzy controller ``c`` of the report, one per actuated
  joint. With a tuning record ``BUILD/robots/NAME/tune_{c}.json`` (``it2rrr tune --robot
  NAME --out ...``) its gains (and tuned sets) are baked in and ``.fis``/FML files are written
  beside; without one, the gains ``K_p, K_d, K_o`` are the C function's arguments and the
  manifest says so. Call joint ``i`` with ``e_i = measured - desired`` (rad, or m for a
  prismatic joint) and its rate; it returns the joint's torque (N m) or force (N).
* ``robot_forward_dynamics``, ``robot_inverse_dynamics``, ``robot_inverse_kinematics``,
  ``robot_jacobians``, ``robot_state_derivative`` (``.c/.h``) of the robot's model
  (:func:`model.builder.build_robot`), with the robot's sizes (its end-effector pose ``x`` of
  ``n_ee`` coordinates, ``n_act`` actuated joints; signatures in the headers).
  ``robot_actuated_coordinates`` (the measured coordinates of a pose, rad or m).
* With at least one tuned controller: ``closed_loop.c`` and ``trajectory_case{I,II}.txt``
  (the cases the robot admits), the loop of :mod:`reports.export.described_loop` from the
  exported files only, and, when a C compiler is found, ``closed_loop_check.json``: the C
  loop of every tuned controller on every case against the Python rollout (largest pose and
  effort differences; tolerance 1e-9 and 1e-6).
* ``manifest.json``: the robot, its sizes and units, each joint controller's gains and
  operation count, each robot function's inputs and outputs, the closed loop.

The real-time harness of :mod:`reports.export.realtime` is the paper's 3-RRR's and is not
written for another robot; nor is the closed loop without a tuned controller (its gains
must be baked in), and the manifest's ``closed_loop`` then says why (``"generated": false``).
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fuzzy.export import export_function, operation_count, standalone_c
from model.codegen import find_compiler
from reports.control.registry import CONTROLLERS, joint_output_gains
from reports.control.robots import RobotSetup, robot_build
from reports.control.simulators import make_simulator
from reports.export.described_loop import (
    LOOP_ROBOT_FUNCTIONS,
    cases_on,
    check_described_loop,
    loop_source,
    loop_table,
)
from reports.files.io import atomic_write_bytes, write_json_atomic
from reports.files.paths import repo_relative, tune_path
from reports.records.typed import TuneRecord

__all__ = ["CLOSED_LOOP_REASON", "export_described", "robot_functions"]

# The writer of a tuned controller's interchange files, or None.
Writer = Callable[[str, Any, Path], list[Path]] | None

#: Why the C closed loop is not generated for a described robot without a tuned controller.
CLOSED_LOOP_REASON = (
    "no tuned controller of robot {name!r} in {folder} (it2rrr tune --robot {name} --out "
    "{folder}/tune_C.json): the C closed loop needs gains baked into the joint controllers"
)
#: The file of the C loop's check against the Python loop.
CHECK_FILE = "closed_loop_check.json"


def robot_functions(setup: RobotSetup) -> dict[str, tuple[str, str]]:
    """The exported functions of a described robot: C name -> (the model's Function, its doc).

    Parameters
    ----------
    setup : reports.control.robots.RobotSetup
        A described robot other than the paper's (its ``model`` is built).

    Returns
    -------
    dict
        C name -> (the name of the model's Function attribute, what it does). An attribute
        may raise ``NotImplementedError`` for a robot its model does not cover (the inverse
        dynamics of a robot with more than one redundant actuator).
    """
    unit = setup.effort_unit
    pose = "pose x (m, and rad for a platform's phi)"
    return {
        "robot_forward_dynamics": (
            "forward_dynamics",
            f"end-effector acceleration a from {pose}, its velocity v and the actuated "
            f"joints' efforts tau ({unit}); returns 0 on success.",
        ),
        "robot_inverse_dynamics": (
            "inverse_dynamics",
            f"actuated joints' efforts tau ({unit}) for {pose}, velocity v and acceleration a, "
            "plus preload along the null space of J_a^T (redundant robots); returns 0.",
        ),
        "robot_inverse_kinematics": (
            "inverse_kinematics",
            f"the joints' coordinates of {pose} on the robot's working mode; NaN out of "
            "reach; returns 0 on success.",
        ),
        "robot_jacobians": (
            "jacobians",
            f"the joint Jacobians at {pose}, column-major, with qdot = J xdot; returns 0.",
        ),
        "robot_state_derivative": (
            "state_derivative",
            f"xdot = [v; a] of the state [x; v] under the efforts tau ({unit}): the ODE of "
            "the closed loop; returns 0 on success.",
        ),
        "robot_actuated_coordinates": (
            "actuated_coordinates",
            f"the actuated joints' coordinates s (rad, or m for a prismatic joint) of {pose}: "
            "what the loop measures; returns 0 on success.",
        ),
    }


def _controllers(
    setup: RobotSetup, build: Path, out: Path, manifest: dict[str, Any], interchange: Writer
) -> None:
    """Every fuzzy controller's joints, tuned when a record exists, else with gain arguments."""
    for kind, spec in CONTROLLERS.items():
        if not spec.is_fuzzy or not spec.in_report:
            continue  # the linear PD needs no export: tau = K_o sat(K_p e + K_d de)
        record_path = tune_path(build, kind)
        gains = None
        if record_path.is_file():
            gains = TuneRecord.read(record_path, kind).gains
            spec.check_gains(gains, setup.n_joints)  # a record of this robot, not another's
        fuzzy = spec.fuzzy(gains)
        tuned = gains is not None
        entry: dict[str, Any] = {"tuned": tuned, "record": record_path.name if tuned else None}
        joints: dict[str, Any] = {}
        baked = joint_output_gains(kind, gains) if gains is not None else None
        with tempfile.TemporaryDirectory() as tmp:
            for joint in range(setup.n_joints):
                name = f"{kind}_joint{joint + 1}"
                triple = None if baked is None else tuple(float(g[joint]) for g in baked)
                c_path, h_path = fuzzy.export_c(tmp, name, gains=triple)
                atomic_write_bytes(out / c_path.name, c_path.read_bytes())
                atomic_write_bytes(out / h_path.name, h_path.read_bytes())
                operations = operation_count(export_function(fuzzy, name, triple))
                gains_entry = (dict(zip(("k_p", "k_d", "k_o"), triple, strict=True))
                               if triple is not None else "arguments")  # fmt: skip
                joints[name] = {"gains": gains_entry, "operations": operations}
        entry["joints"] = joints
        if gains is not None and interchange is not None:
            entry["interchange"] = [p.name for p in interchange(kind, gains, out)]
        manifest["controllers"][kind] = entry


def export_described(build: Path, setup: RobotSetup, interchange: Writer = None) -> Path:
    """Write a described robot's exported files (module docstring) and return their folder.

    Parameters
    ----------
    build : Path
        The build folder; the robot's records and files are in ``build/robots/NAME/``.
    setup : reports.control.robots.RobotSetup
        A described robot other than the paper's.
    interchange : callable, optional
        ``interchange(kind, gains, folder) -> paths``, the writer of a tuned controller's
        ``.fis``/FML files (:func:`reports.stages.export_fis.write_interchange`); None: none.

    Returns
    -------
    Path
        ``build/robots/NAME/export``.

    Raises
    ------
    ValueError
        For the paper's robot (its export is :func:`reports.stages.export.export`), or a
        tuning record of another robot's size.
    """
    if setup.is_paper:
        raise ValueError("the paper's robot is exported by reports.stages.export.export")
    folder = robot_build(build, setup.name).resolve()
    out = folder / "export"
    d = setup.description
    manifest: dict[str, Any] = {
        "robot": {
            "name": d.name, "description": d.description, "source": repo_relative(d.source),
            "end_effector": d.end_effector, "coordinates": list(d.coordinates),
            "actuated_joints": setup.n_joints, "actuated_type": setup.joint_type,
            "effort_unit": setup.effort_unit,
        },
        "controllers": {},
        "robot_functions": {},
    }  # fmt: skip
    _controllers(setup, folder, out, manifest, interchange)
    for name, (attribute, doc) in robot_functions(setup).items():
        try:
            function = getattr(setup.model, attribute)
        except NotImplementedError as error:  # not modelled for this robot: said, not written
            manifest["robot_functions"][name] = {"not_modelled": str(error)}
            print(f"{name}: not exported: {error}")
            continue
        source, header = standalone_c(function, name, doc)
        atomic_write_bytes(out / f"{name}.c", source.encode())
        atomic_write_bytes(out / f"{name}.h", header.encode())
        manifest["robot_functions"][name] = {
            "inputs": function.name_in(), "outputs": function.name_out(),
        }  # fmt: skip
    manifest["closed_loop"] = _closed_loop(setup, folder, out, manifest)
    write_json_atomic(out / "manifest.json", manifest)
    return out


def _closed_loop(
    setup: RobotSetup, folder: Path, out: Path, manifest: dict[str, Any]
) -> dict[str, Any]:
    """Write the C loop of the tuned controllers and its tables, check it; its manifest entry."""
    from reports.records.typed import made_with

    tuned = {kind: entry for kind, entry in manifest["controllers"].items() if entry["tuned"]}
    if not tuned:
        reason = CLOSED_LOOP_REASON.format(name=setup.name, folder=repo_relative(folder))
        return {"generated": False, "reason": reason}
    gains = {kind: TuneRecord.read(folder / entry["record"], kind).gains
             for kind, entry in tuned.items()}  # fmt: skip
    scenarios = cases_on(setup, made_with(None).scenarios()[0])
    simulators = {kind: {case: make_simulator(kind, scenario, robot=setup.model)
                         for case, scenario in scenarios.items()} for kind in tuned}  # fmt: skip
    tables = {}
    first = simulators[next(iter(tuned))]
    for case, scenario in scenarios.items():
        tables[case] = out / f"trajectory_case{case}.txt"
        text = loop_table(first[case], f"Case {case} on {setup.name}, {scenario.description}")
        atomic_write_bytes(tables[case], text.encode())
    is_it2 = {kind: len(CONTROLLERS[kind].fuzzy(gains[kind]).output_names) == 3 for kind in tuned}
    n_other = setup.model.jacobians.numel_out(1)
    source = loop_source(is_it2, setup.model.actuated_kinds, len(setup.description.coordinates),
                         n_other, setup.name)  # fmt: skip
    atomic_write_bytes(out / "closed_loop.c", source.encode())
    names = {case: path.name for case, path in tables.items()}
    entry: dict[str, Any] = {"generated": True, "source": "closed_loop.c",
                             "controllers": list(tuned), "tables": names}  # fmt: skip
    compiler = find_compiler()
    if compiler is None:
        check = {"compiled": False, "reason": "no C compiler found ($CC, else cc, on PATH)"}
    else:
        joints = [f"{k}_joint{j}" for k in tuned for j in range(1, setup.n_joints + 1)]
        stems = ["closed_loop", *joints, *LOOP_ROBOT_FUNCTIONS]
        check = check_described_loop(compiler[0], [out / f"{s}.c" for s in stems], simulators,
                                     gains, tables)  # fmt: skip
        check["compiler"] = compiler[1]
    write_json_atomic(out / CHECK_FILE, check)
    entry["check"] = CHECK_FILE
    return entry
