"""The figures, results.json and HTML page the report stages build from one synthetic build."""

from __future__ import annotations

import base64
import json
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from _synthetic_build import CONTROLLERS, write_synthetic_build

from reports.control.laws import surface_slopes
from reports.page import narrative
from reports.paper.data import paper_gains
from reports.stages import figures, tables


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
    compared = [spec.label for spec in CONTROLLERS.values() if not spec.baseline]
    baselines = {spec.label for spec in CONTROLLERS.values() if spec.baseline}
    assert {"T1", "IT2"} <= set(compared) and "PD" in baselines
    assert {(r["controller"], r["case"], r["baseline"]) for r in rows} == {
        (label, case, base) for label in compared for case in ("I", "II") for base in baselines
    }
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


def test_paper_numbers_are_shown_exactly_as_printed(html):
    for printed in ("0.279565", "33.5731", "94.3227", "0.064217", "97.571"):
        assert f">{printed}<" in html, printed
