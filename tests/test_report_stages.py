"""Tests of the report stages (figures, tables, render) on synthetic build folders.

The synthetic inputs follow the file contract of the tune and simulate stages exactly
(names, arrays, shapes, units, metric names) but their numbers are made up: they only
ever live in pytest's tmp folders, never in the real report.
"""

from __future__ import annotations

import argparse
import base64
import json
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from reports.control.laws import GAIN_NAMES, surface_slopes
from reports.control.registry import CONTROLLERS as REGISTRY
from reports.control.registry import report_controllers
from reports.files import io as files
from reports.files import tables as result_tables
from reports.files.paths import history_path, paper_sim_path, sim_path, tune_path
from reports.page import html as report_html
from reports.page import narrative
from reports.paper import tables as paper_tables
from reports.paper.data import load_paper_data, paper_gains
from reports.records.typed import SimRecord, TuneRecord, made_with
from reports.stages import figures, tables

#: The controllers the report pipeline builds (the registry's in_report entries).
CONTROLLERS = {name: REGISTRY[name] for name in report_controllers()}

N_SAMPLES = 2200  # 1.1 s at 0.5 ms: reaches the zoomed-torque window, cheap to draw
DT = 5e-4
BOUNDS = (0.01, 50.0)
SQUARE = np.array([[0.10, 0.27], [0.17, 0.27], [0.17, 0.33], [0.10, 0.33], [0.10, 0.27]])


# --------------------------------------------------------------------------- synthetic data
def _desired(n: int) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0.0, 4.0, n)
    seg = np.minimum(s.astype(int), 3)
    u = (s - seg)[:, None]
    p = SQUARE[seg] + u * (SQUARE[seg + 1] - SQUARE[seg])
    theta = np.stack([1.3 + 2 * p[:, 0], 3.4 - 3 * p[:, 1], -0.8 + p.sum(axis=1)], axis=1)
    return p, theta


def _metrics(a: dict[str, np.ndarray]) -> dict[str, dict[str, float | str]]:
    e_p = a["p_desired"] - a["p"]
    e_q = a["theta_a_desired"] - a["theta_a"]
    tau = a["tau"]
    m: dict[str, tuple[float, str]] = {
        "rmse_x": (np.sqrt(np.mean(e_p[:, 0] ** 2)), "m"),
        "rmse_y": (np.sqrt(np.mean(e_p[:, 1] ** 2)), "m"),
        "rmse_cartesian": (np.sqrt(np.mean(np.sum(e_p**2, axis=1))), "m"),
        "rmse_joint": (np.sqrt(np.mean(np.sum(e_q**2, axis=1))), "rad"),
    }
    for j in range(3):
        m[f"rmse_theta_{j + 1}"] = (np.sqrt(np.mean(e_q[:, j] ** 2)), "rad")
        m[f"tau_rms_{j + 1}"] = (np.sqrt(np.mean(tau[:, j] ** 2)), "N m")
        m[f"tau_peak_{j + 1}"] = (np.max(np.abs(tau[:, j])), "N m")
        m[f"effort_{j + 1}"] = (np.sum(tau[:, j] ** 2) * DT, "N^2 m^2 s")
        m[f"chattering_{j + 1}"] = (np.sqrt(np.mean(np.diff(tau[:, j]) ** 2)), "N m")
    m["chattering_max"] = (max(m[f"chattering_{j}"][0] for j in (1, 2, 3)), "N m")
    return {k: {"value": float(v), "unit": u} for k, (v, u) in m.items()}


def write_synthetic_build(build: Path, seed: int = 0) -> Path:
    """Write tune_* and sim_* records of every registered controller, with made-up numbers."""
    rng = np.random.default_rng(seed)
    build.mkdir(parents=True, exist_ok=True)
    made = made_with(None)
    p_d, q_d = _desired(N_SAMPLES)
    t = np.arange(N_SAMPLES) * DT
    # IT2 tracks best, then the PD, then T1; torques in the same order
    amplitude = {"t1": 2e-3, "it2": 5e-4, "pd": 1e-3, "it2_fou": 7e-4}
    torque = {"t1": 2.0, "it2": 1.0, "pd": 1.5, "it2_fou": 1.2}
    assert set(amplitude) == set(CONTROLLERS), "the synthetic build must cover the registry"
    for c, spec in CONTROLLERS.items():
        gains = rng.uniform(1.0, 40.0, 9)
        if c in ("t1", "it2"):
            gains[8 if c == "it2" else 0] = BOUNDS[1 if c == "it2" else 0]  # one on a bound
        gains = np.append(gains, [0.25, 0.6, 0.3, 0.9][: len(spec.gain_names) - 9])
        best = np.sort(rng.uniform(1e-4, 1e-2, 5))[::-1]
        tune = TuneRecord(
            controller=c,
            optimizer="sso",
            gains=tuple(gains.tolist()),
            gain_names=spec.gain_names,
            cost=float(best[-1]),
            cost_name="rmse_cartesian",
            cost_unit="m",
            case="I",
            seed=2013,
            budget=40,
            bounds=BOUNDS,
            optimizer_settings={"n_spiders": 6, "pf": 0.7, "n_iterations": 4},
            best_cost_history=tuple(best.tolist()),
            nfev=40,
            nit=4,
            n_failed=1,
            wall_time_s=1.5,
            compile_time_s=0.5,
            rollouts_per_s=40.0,
            message="iteration budget reached",
            ripple_limit=1.0,
            made=made,
        )
        tune.write(tune_path(build, c))
        np.savez(
            history_path(tune_path(build, c)),
            positions=rng.uniform(0.01, 50, (40, len(spec.gain_names))),
            costs=np.append(rng.uniform(1e-4, 1e-1, 39), np.inf),
            iteration=np.repeat(np.arange(5), 8)[:40],
        )
        for case in ("I", "II"):
            dist = np.zeros((N_SAMPLES, 3))
            if case == "II":
                dist[:] = 0.5 * np.sin(10 * t)[:, None]
            a = amplitude[c] * (2.0 if case == "II" else 1.0)
            wobble = np.sin(2 * np.pi * 3 * t)[:, None]
            arrays = {
                "t": t,
                "p_desired": p_d,
                "p": p_d + a * wobble * np.array([1.0, 0.5]),
                "theta_a_desired": q_d,
                "theta_a": q_d + 5 * a * wobble * np.ones(3),
                "tau": torque[c] * np.cos(4 * t)[:, None] * np.array([1, 2, 3])
                + rng.normal(0.0, 0.01, (N_SAMPLES, 3)),
                "disturbance": dist,
            }
            np.savez(sim_path(build, c, case), **arrays)
            record = SimRecord(
                controller=c,
                case=case,
                gains=tuple(gains.tolist()),
                gain_names=GAIN_NAMES,
                gains_source=str(tune_path(build, c)),
                feasible=True,
                reason=None,
                wall_time_s=0.05,
                metrics=_metrics(arrays),
                made=made,
            )
            record.write(sim_path(build, c, case, ".json"))
            if spec.paper_table is None:
                continue
            # the paper's gains: here T1 tracks better and IT2 is infeasible in Case II
            arrays = dict(arrays, p=p_d + 0.3 * (arrays["p"] - p_d) * (10 if c == "it2" else 1))
            np.savez(paper_sim_path(build, c, case, ".npz"), **arrays)
            bad = c == "it2" and case == "II"
            SimRecord(
                controller=c,
                case=case,
                gains=tuple(paper_gains(c)),
                gain_names=GAIN_NAMES,
                gains_source="paper",
                feasible=not bad,
                reason="left the workspace at t = 0.2 s" if bad else None,
                wall_time_s=0.05,
                metrics=_metrics(arrays),
                made=made,
            ).write(paper_sim_path(build, c, case))
    return build


@pytest.fixture(scope="module")
def build():
    """A synthetic build folder on which figures and tables have run.

    A private temporary folder rather than ``tmp_path``: concurrent pytest runs on one
    machine prune each other's old basetemp folders.
    """
    root = Path(tempfile.mkdtemp(prefix="it2rrr-report-synthetic-"))
    try:
        write_synthetic_build(root)
        figures.build_figures(root)
        tables.build_results(root)
        yield root
    finally:
        shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="module")
def results(build) -> dict:
    return json.loads((build / "results.json").read_text())


# --------------------------------------------------------------------------- paper data
def test_paper_data_has_every_table_as_printed():
    paper = load_paper_data()
    for n in range(2, 9):
        assert f"table{n}" in paper
    assert [r["value"] for r in paper["table3"]["rows"]][:3] == [5.423, 20.876, 11.213]
    assert paper["table4"]["rows"][7]["value"] == 0.279565
    assert paper["table5"]["rows"][0]["improvement_pct"] == 97.571
    assert paper["table8"]["rows"][2]["it2"] == pytest.approx(6.4217e-2)
    assert all(paper[f"table{n}"]["unit_printed"] is None for n in (5, 6, 7, 8))


# --------------------------------------------------------------------------- figures
def test_figures_and_manifest(build):
    manifest = json.loads((build / "figures" / "manifest.json").read_text())
    ids = {f["id"] for f in manifest["figures"]}
    paper_figs = {f["paper_figure"] for f in manifest["figures"]} - {None}
    assert paper_figs == {"10", *(str(n) for n in range(12, 22))}
    assert {"sso_convergence", "control_surfaces", "deviation"} <= ids
    for entry in manifest["figures"]:
        png = build / "figures" / entry["file"]
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert entry["caption"]
        if entry["paper_figure"]:
            assert entry["paper_caption"]
    assert manifest["colors"]["t1"] != manifest["colors"]["it2"]
    assert set(manifest["colors"]) == set(CONTROLLERS)
    assert len(set(manifest["colors"].values())) == len(CONTROLLERS)
    assert not list((build / "figures").glob(".*tmp*")), "temporary files left behind"


def test_figures_fail_cleanly_without_inputs(tmp_path):
    with pytest.raises(FileNotFoundError, match="tune_t1.json"):
        figures.build_figures(tmp_path)
    assert not (tmp_path / "figures" / "manifest.json").exists()


# --------------------------------------------------------------------------- results.json
def test_results_has_every_table_with_units(results):
    t = results["tables"]
    for key in (
        "table2",
        "table3",
        "table4",
        "table5",
        "table6",
        "table7",
        "table8",
        "torque",
        "robustness",
        "small_signal",
        "tuning",
        "feasibility",
        "gains_comparison",
        "baselines",
    ):
        assert key in t, key
        assert t[key]["rows"], key
        for column in t[key]["columns"]:
            assert {"key", "label", "unit"} <= set(column)
            for row in t[key]["rows"]:
                assert column["key"] in row, (key, column["key"])
    units = {c["key"]: c["unit"] for c in t["table5"]["columns"]}
    assert units["ours_t1"] == "mm" and units["ours_t1_si"] == "m"
    assert {c["key"]: c["unit"] for c in t["table6"]["columns"]}["ours_t1"] == "deg"
    for n in (5, 6, 7, 8):
        keys = {c["key"] for c in t[f"table{n}"]["columns"]}
        for c in CONTROLLERS:
            assert {f"ours_{c}", f"ours_{c}_si"} <= keys, (n, c)
    assert {c["key"]: c["unit"] for c in t["table7"]["columns"]}["ours_pd"] == "mm"
    assert {c["key"]: c["unit"] for c in t["table8"]["columns"]}["ours_pd_si"] == "rad"
    for key in ("torque", "robustness"):
        assert set(CONTROLLERS) <= {c["key"] for c in t[key]["columns"]}, key
    assert "interpretation" in results["units_interpretation"]


def test_rmse_values_and_improvements(build, results):
    sim = json.loads((build / "sim_t1_caseI.json").read_text())
    row = results["tables"]["table5"]["rows"][0]
    assert row["key"] == "x" and row["paper_t1"] == 0.1466
    assert row["ours_t1"] == pytest.approx(sim["metrics"]["rmse_x"]["value"] * 1e3)
    assert row["ours_improvement_pct"] == pytest.approx(
        (row["ours_t1"] - row["ours_it2"]) / row["ours_t1"] * 100
    )
    assert row["paper_improvement_recomputed_pct"] == pytest.approx(
        (0.1466 - 0.0036) / 0.1466 * 100
    )
    pd = json.loads((build / "sim_pd_caseI.json").read_text())
    assert row["ours_pd"] == pytest.approx(pd["metrics"]["rmse_x"]["value"] * 1e3)
    assert row["ours_pd_si"] == pytest.approx(pd["metrics"]["rmse_x"]["value"])
    j1 = results["tables"]["table6"]["rows"][0]
    assert j1["ours_t1"] == pytest.approx(np.degrees(sim["metrics"]["rmse_theta_1"]["value"]))
    pd2 = json.loads((build / "sim_pd_caseII.json").read_text())
    j3 = results["tables"]["table8"]["rows"][2]
    assert j3["ours_pd"] == pytest.approx(np.degrees(pd2["metrics"]["rmse_theta_3"]["value"]))


def test_gains_tables_and_bounds(build, results):
    tune = json.loads((build / "tune_it2.json").read_text())
    rows = results["tables"]["table4"]["rows"]
    assert [r["ours"] for r in rows] == pytest.approx(tune["gains"])
    assert rows[8]["on_bound"] == "upper"
    assert results["tables"]["table3"]["rows"][0]["on_bound"] == "lower"
    assert results["evidence"]["gains_on_bounds"]["it2"] == {"K_o3": "upper"}
    assert results["evidence"]["gains_on_bounds"]["t1"] == {"K_p1": "lower"}
    assert results["evidence"]["gains_on_bounds"]["pd"] == {}
    assert results["tables"]["table2"]["reduced_budget"] is True
    spiders = next(r for r in results["tables"]["table2"]["rows"] if r["key"] == "n_spiders")
    assert {spiders[f"ours_{c}"] for c in CONTROLLERS} == {6}


def test_claims_are_decided_with_numbers(results):
    ids = {c["id"] for c in results["claims"]}
    assert ids == {
        "rmse_cartesian_caseI",
        "rmse_joint_caseI",
        "rmse_cartesian_caseII",
        "rmse_joint_caseII",
        "torque",
        "robustness",
    }
    assert results["evidence"]["small_signal_gains"]
    for claim in results["claims"]:
        assert isinstance(claim["holds"], bool)
        assert claim["numbers"] and claim["criterion"] and claim["unit"]
        assert narrative.evidence_lines(results, claim)
    # the synthetic IT2 has the smaller errors, torques and deviations everywhere
    assert all(c["holds"] for c in results["claims"])
    # ... but not with the synthetic "paper" gains
    paper = {c["id"]: c["with_paper_gains"] for c in results["claims"]}
    assert paper["rmse_cartesian_caseI"]["holds"] is False
    # the synthetic paper-gain IT2 run of Case II is infeasible: those claims are undecidable
    assert paper["rmse_joint_caseII"]["decidable"] is False
    assert paper["rmse_joint_caseII"]["infeasible_runs"] == ["IT2 case II"]
    assert paper["rmse_joint_caseI"]["decidable"] is True
    assert set(paper["rmse_joint_caseII"]["numbers"]) == {
        "theta_1",
        "theta_2",
        "theta_3",
        "combined",
    }


def test_paper_gains_are_compared_and_infeasibility_reported(results):
    rows = results["tables"]["gains_comparison"]["rows"]
    assert {r["gains"] for r in rows} == {"ours (tuned)", "paper (Tables 3-4)"}
    # ours: every controller and case; the paper's: only the controllers it tuned
    assert len(rows) == 2 * len(CONTROLLERS) + 2 * 2
    assert {r["controller"] for r in rows if r["gains"] != "ours (tuned)"} == {"T1", "IT2"}
    feas = results["tables"]["feasibility"]["rows"]
    assert len(feas) == 2 * len(CONTROLLERS) + 2 * 2
    assert [r["reason"] for r in feas if not r["feasible"]] == ["left the workspace at t = 0.2 s"]
    assert any("workspace" in r for r in results["evidence"]["infeasible_runs"])
    assert paper_gains("it2")[7] == 0.279565
    with pytest.raises(ValueError, match="pd"):
        paper_gains("pd")


def test_baselines_compare_each_fuzzy_controller_with_the_tuned_pd(results):
    assert results["controllers"]["pd"]["baseline"] is True
    assert not results["controllers"]["t1"]["baseline"]
    assert not results["controllers"]["it2"]["baseline"]
    rows = results["tables"]["baselines"]["rows"]
    fuzzy = [spec.label for spec in CONTROLLERS.values() if not spec.baseline]
    assert {"T1", "IT2"} <= set(fuzzy)
    assert {(r["controller"], r["case"]) for r in rows} == {
        (label, case) for label in fuzzy for case in ("I", "II")
    }
    assert {r["baseline"] for r in rows} == {"PD"}
    t5 = {r["key"]: r for r in results["tables"]["table5"]["rows"]}["combined"]
    for r in rows:
        assert isinstance(r["beats_baseline"], bool)
        assert r["ratio"] == pytest.approx(r["rmse"] / r["rmse_baseline"])
        assert r["beats_baseline"] is (r["rmse"] < r["rmse_baseline"])
        assert r["chattering"] > 0 and r["chattering_baseline"] > 0
    case_i = {r["controller"]: r for r in rows if r["case"] == "I"}
    assert case_i["T1"]["rmse"] == pytest.approx(t5["ours_t1"])
    assert case_i["T1"]["rmse_baseline"] == pytest.approx(t5["ours_pd"])
    # the synthetic PD sits between the two: IT2 beats it, T1 does not
    assert all(r["beats_baseline"] for r in rows if r["controller"] == "IT2")
    assert not any(r["beats_baseline"] for r in rows if r["controller"] == "T1")
    assert len(results["evidence"]["baselines"]) == len(rows)


def test_robustness_is_variance_of_deviation(build, results):
    a = np.load(build / "sim_t1_caseI.npz")
    b = np.load(build / "sim_t1_caseII.npz")
    expected = np.var((b["p"][:, 0] - a["p"][:, 0]) * 1e3)
    row = next(r for r in results["tables"]["robustness"]["rows"] if r["quantity"] == "x")
    assert row["t1"] == pytest.approx(expected) and row["unit"] == "mm^2"
    a = np.load(build / "sim_pd_caseI.npz")
    b = np.load(build / "sim_pd_caseII.npz")
    assert row["pd"] == pytest.approx(np.var((b["p"][:, 0] - a["p"][:, 0]) * 1e3))


def test_small_signal_gains(results):
    rows = results["tables"]["small_signal"]["rows"]
    # ours for every controller, the paper's for T1 and IT2; 3 joints each
    assert len(rows) == 3 * len(CONTROLLERS) + 2 * 3
    fou = [r for r in rows if r["controller"] == CONTROLLERS["it2_fou"].label]
    assert len(fou) == 3 and fou[0]["flc_slope_e"] < 0
    slope_e, _ = surface_slopes(CONTROLLERS["t1"].surface())
    paper_t1_j1 = next(
        r for r in rows if r["controller"] == "T1" and r["gains"] == "paper" and r["joint"] == 1
    )
    assert paper_t1_j1["kp_small_signal"] == pytest.approx(10.021 * 5.423 * slope_e)
    pd = [r for r in rows if r["controller"] == "PD"]
    assert {r["gains"] for r in pd} == {"ours"}
    assert pd[0]["flc_slope_e"] == pytest.approx(-1.0)
    assert pd[0]["flc_slope_de"] == pytest.approx(-1.0)


def test_paper_inconsistencies_are_computed(results):
    items = {i["id"]: i for i in results["paper_inconsistencies"]}
    for key in (
        "rmse_magnitudes",
        "improvement_percentages",
        "S_ab_cos",
        "table1_sign",
        "start_point",
        "sso_weights",
        "female_repulsion_sign",
    ):
        assert key in items
    flagged = {(d["table"], d["row"]) for d in items["improvement_percentages"]["data"]}
    assert (6, "Along Joint I") in flagged  # printed 88.53 %, recomputed 60.8 %
    assert (5, "Y") not in flagged
    assert items["start_point"]["data"]["unreachable_chains"]


def test_assumptions_and_provenance(results):
    a = results["assumptions"]
    assert a["robot"]["active_link_length"] > 0
    assert a["loop"]["control_period"] == 5e-4
    assert a["trajectory"]["start"]
    assert a["tuning"]["seed"] == 2013
    p = results["provenance"]
    assert re.fullmatch(r"[0-9a-f]{40}|unknown", p["git_commit"])
    assert {"python", "casadi", "numpy", "matplotlib"} <= set(p["versions"])
    assert p["machine"]["cpu_count"] >= 1
    assert p["seeds"] == {c: 2013 for c in CONTROLLERS}
    assert p["stage_wall_time_s"]["tables"] > 0 and p["stage_wall_time_s"]["figures"] > 0


def test_results_json_is_strict(build):
    text = (build / "results.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    json.loads(text)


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


# --------------------------------------------------------------------------- render
@pytest.fixture(scope="module")
def html(build) -> str:
    from reports.stages import render

    render.render_report(build)
    return (build / "index.html").read_text()


def test_html_is_self_contained(html):
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)
    assert "<script src" not in html
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', html)
    assert images
    assert base64.b64decode(images[0])[:4] == b"\x89PNG"


def test_html_has_every_table_and_figure(build, html):
    manifest = json.loads((build / "figures" / "manifest.json").read_text())
    assert len(re.findall(r'src="data:image/png;base64,', html)) >= len(manifest["figures"])
    for entry in manifest["figures"]:
        assert re.search(rf"""id=["']fig-{re.escape(entry["id"])}["']""", html), entry["id"]
    results = json.loads((build / "results.json").read_text())
    for key in results["tables"]:
        assert re.search(rf"""id=["']table-{re.escape(key)}["']""", html), key
    for heading in ("Assumptions and deviations", "Inconsistencies in the paper", "Provenance"):
        assert heading in html
    for claim in results["claims"]:
        assert re.search(rf"""id=["']claim-{re.escape(claim["id"])}["']""", html), claim["id"]
    assert "Traceback" not in html and "Error" not in re.sub(r"<[^>]+>", "", html)[:200]


def test_html_has_the_baselines_table(html):
    # html_table writes id='table-baselines'; the HTML export normalises attribute quotes
    assert re.search(r"""id=["']table-baselines["']""", html)
    assert "Against a tuned linear baseline" in html


def test_gains_at_bounds_on_and_near():
    gains = [0.01, 0.2, 49.99, 49.7, 25.0, 1.0, 2.0, 3.0, 4.0]
    flags = paper_tables.gains_at_bounds(gains, [0.01, 50.0])
    assert flags == {"K_p1": "lower", "K_p2": "near lower", "K_p3": "upper", "K_d1": "near upper"}


def test_improvement_is_the_papers_formula():
    assert paper_tables.improvement(0.1466, 0.0036) == pytest.approx(97.5443, abs=1e-3)
    assert np.isnan(paper_tables.improvement(0.0, 1.0))
    assert np.isnan(paper_tables.improvement(float("nan"), 1.0))


def test_fmt_and_html_table_escape():
    fmt = report_html.fmt
    assert fmt(None) == "—" and fmt(float("nan")) == "—"
    assert fmt(True) == "yes" and fmt(3) == "3"
    assert fmt(0.000123) == "1.230e-04" and fmt(12.3456) == "12.35"
    tab = result_tables.table(
        "t", "A <b> title", [result_tables.col("a", "x<y", "mm")], [{"a": "<script>"}]
    )
    out = report_html.html_table(tab)
    assert "<script>" not in out and "&lt;script&gt;" in out and "id='table-t'" in out


def test_render_refuses_without_results(tmp_path):
    from reports.stages import render

    with pytest.raises(FileNotFoundError, match="results.json"):
        render.render_report(tmp_path)
    assert not (tmp_path / "index.html").exists()


def test_paper_numbers_are_shown_exactly_as_printed(html):
    for printed in ("0.279565", "33.5731", "94.3227", "0.064217", "97.571"):
        assert f">{printed}<" in html, printed
