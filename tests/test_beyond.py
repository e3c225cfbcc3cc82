"""The beyond-the-paper study's tables and findings, on hand-made runs."""

from reports.analyses.beyond import GainSet, costs_table, findings, robustness_table

SETS = [GainSet(k, s, (1.0,) * 9) for k in ("t1", "it2") for s in ("paper_cost", "ripple_cost")]


def _run(rmse, ripple, feasible=True):
    if not feasible:
        return {"feasible": False}
    return {"feasible": True, "rmse_cartesian": rmse, "rmse_joint": 0.0, "ripple": ripple,
            "tau_rms": 1.0, "effort": 2.0}  # fmt: skip


def _runs():
    runs = {}
    for case in ("I", "II"):
        runs[("nominal", case, "t1", "paper_cost")] = _run(2e-5, 80.0)
        runs[("nominal", case, "it2", "paper_cost")] = _run(3e-5, 0.4)
        runs[("nominal", case, "t1", "ripple_cost")] = _run(4e-5, 0.04)
        runs[("nominal", case, "it2", "ripple_cost")] = _run(3e-5, 0.05)
    runs[("heavy", "II", "t1", "paper_cost")] = _run(4e-5, 1.0)
    runs[("heavy", "II", "it2", "paper_cost")] = _run(0, 0, feasible=False)
    runs[("heavy", "II", "t1", "ripple_cost")] = _run(6e-5, 1.0)
    runs[("heavy", "II", "it2", "ripple_cost")] = _run(6e-5, 1.0)
    return runs


def test_findings_name_the_better_controller_per_cost_and_case():
    lines = findings(SETS, _runs(), 0.05)
    assert len(lines) == 4  # no baseline among SETS
    assert lines["paper_cost_caseI"].startswith(
        "Tuned with the paper's cost, Case I: T1 has the lower"
    )
    assert lines["ripple_cost_caseI"].startswith(
        "Tuned with the ripple-limited cost, Case I: IT2 has the lower"
    )


def test_tables_flag_the_ripple_limit_and_degradation():
    runs = _runs()
    costs = costs_table(SETS, runs, 0.05, 0.5)
    assert [r["within_limit"] for r in costs["rows"]] == [False, True, False, True]
    assert costs["rows"][0]["rmse_I"] == 2e-5 * 1e3  # mm
    robust = robustness_table(SETS, runs, {"nominal": None, "heavy": None})
    assert robust["rows"][0]["worst_increase"] == 100.0  # 0.02 mm -> 0.04 mm
    assert robust["rows"][2]["heavy"] is None and robust["rows"][2]["worst_increase"] is None
