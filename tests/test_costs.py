"""The cost registry: every entry's generic properties, each cost by hand, its TOML tables."""

import math
import tomllib

import numpy as np
import pytest

from model.simulation import SimulationResult
from reports.cli import main
from reports.config.conditions import load_conditions
from reports.config.costs import COSTS, Cost, CostParameter, evaluate, parse_costs
from reports.config.scenarios import DEFAULT_CONFIG, load_config, parse_config
from reports.control.simulators import make_simulator
from reports.records.typed import TuneRecord
from reports.study.runner import make_tasks
from reports.study.spec import load_spec

SCENARIOS, TUNING = load_config()
HAND_PICKED = [30.0, 30.0, 30.0, 1.0, 1.0, 1.0, 40.0, 40.0, 40.0]
CORNER = [50.0] * 9
H = SCENARIOS["I"].loop.control_period  # s


@pytest.fixture(scope="module")
def rollout():
    """A small real rollout: the PD on the first 0.05 s of Case I, ideal plant."""
    result = make_simulator("pd", SCENARIOS["I"], duration=0.05).simulate(HAND_PICKED)
    assert result.feasible and result.t.shape == (100,)
    return result


@pytest.fixture(scope="module")
def saturated():
    """The PD at the box's corner under the actuators' 1.30 N m torque limit: it saturates."""
    condition = load_conditions()["actuators"]
    assert math.isfinite(condition.drive.torque_limit)
    sim = make_simulator("pd", SCENARIOS["I"], duration=0.05, condition=condition)
    result = sim.simulate(CORNER)
    assert result.feasible and 0 < np.mean(result.saturated) < 1
    return result


def _infeasible() -> SimulationResult:
    z = np.zeros((3, 3))
    return SimulationResult(t=np.zeros(3), p=z[:, :2], p_desired=z[:, :2], theta_a=z,
                            theta_a_desired=z, tau=z, disturbance=z, saturated=np.zeros(3, bool),
                            feasible=False, reason="left the workspace at t = 0 s")  # fmt: skip


# ------------------------------------------------------------------ every registered cost
COST_NAMES = list(COSTS)
PARAMETERS = [(c, k) for c, entry in COSTS.items() for k in entry.parameters]


@pytest.mark.parametrize("name", COST_NAMES)
def test_every_cost_is_a_complete_entry(name):
    entry = COSTS[name]
    assert isinstance(entry, Cost) and entry.name == name
    assert isinstance(entry.unit, str) and entry.unit
    assert isinstance(entry.description, str) and entry.description.strip()
    assert entry.resolve() == entry.defaults()
    assert set(TUNING.cost_parameters(name)) == set(entry.parameters)


@pytest.mark.parametrize("name", COST_NAMES)
def test_every_cost_is_inf_when_infeasible_and_finite_when_feasible(name, rollout, saturated):
    assert evaluate(_infeasible(), name) == math.inf  # the metrics are empty: never read
    for result in (rollout, saturated):
        value = evaluate(result, name, TUNING.cost_parameters(name))
        assert isinstance(value, float) and math.isfinite(value) and value >= 0


@pytest.mark.parametrize(("name", "key"), PARAMETERS)
def test_every_parameter_default_lies_in_its_limits_and_outside_is_refused(name, key):
    parameter = COSTS[name].parameters[key]
    assert isinstance(parameter, CostParameter)
    assert isinstance(parameter.unit, str) and parameter.unit and parameter.description.strip()
    assert parameter.check(parameter.default, "here", key) == parameter.default
    below = parameter.minimum if parameter.open_minimum else parameter.minimum - 1.0
    refused = [math.nan, math.inf, True, "0.1", None, below, parameter.maximum + 1.0]
    for value in refused:
        with pytest.raises(ValueError, match=rf"here: {key} must be"):
            parameter.check(value, "here", key)
        with pytest.raises(ValueError, match=rf"file.toml \[cost.{name}\]: {key} must be"):
            parse_costs({name: {key: value}}, "file.toml")
    with pytest.raises(ValueError, match=key):
        evaluate(_infeasible(), name, {key: below})


@pytest.mark.parametrize("name", COST_NAMES)
def test_every_cost_refuses_an_unknown_parameter_by_name(name):
    with pytest.raises(ValueError, match=rf"file.toml \[cost.{name}\].*'no_such_key'"):
        parse_costs({name: {"no_such_key": 1.0}}, "file.toml")
    with pytest.raises(ValueError, match="no_such_key"):
        evaluate(_infeasible(), name, {"no_such_key": 1.0})


def test_an_unknown_cost_is_refused():
    with pytest.raises(ValueError, match="unknown cost 'nonsense'"):
        evaluate(_infeasible(), "nonsense")
    with pytest.raises(ValueError, match="unknown cost 'nonsense'"):
        TUNING.cost_parameters("nonsense")


def test_an_entry_whose_function_disagrees_with_its_parameters_is_refused():
    with pytest.raises(TypeError, match="declares"):
        Cost("x", "m", {}, lambda result, scale: scale, "a cost")
    with pytest.raises(ValueError, match="default"):
        CostParameter(unit="m", default=-1.0, minimum=0.0, description="negative default")


# ------------------------------------------------------------------ each cost by hand
def _by_hand(result: SimulationResult) -> dict[str, float]:
    """The metrics the costs read, from the result's time series with numpy."""
    e = result.p_desired - result.p
    e_theta = np.angle(np.exp(1j * (result.theta_a_desired - result.theta_a)))
    norm = np.sqrt(e[:, 0] ** 2 + e[:, 1] ** 2)
    ripple = np.sqrt(np.mean(np.diff(result.tau, axis=0) ** 2, axis=0))  # chattering_i, N m
    return {
        "rmse_cartesian": math.sqrt(np.mean(e[:, 0] ** 2 + e[:, 1] ** 2)),
        "rmse_joint": math.sqrt(np.mean(np.sum(e_theta**2, axis=1))),
        "ise": float(np.sum(norm**2) * H),
        "iae": float(np.sum(norm) * H),
        "itae": float(np.sum(result.t * norm) * H),
        "ripple": float(ripple.max()),
        "saturated": float(np.count_nonzero(result.saturated) / len(result.t)),
    }


@pytest.mark.parametrize("name", ["rmse_cartesian", "rmse_joint", "ise", "iae", "itae"])
def test_metric_costs_by_hand(name, rollout):
    assert evaluate(rollout, name) == pytest.approx(_by_hand(rollout)[name], rel=1e-12)
    assert evaluate(rollout, name) > 0


def test_ripple_limited_cost_by_hand(rollout, saturated):
    name = "rmse_cartesian_ripple_limited"
    for result in (rollout, saturated):
        hand = _by_hand(result)
        rmse, ripple = hand["rmse_cartesian"], hand["ripple"]
        for limit in (ripple / 4, ripple, 2 * ripple, 0.05):
            want = rmse * max(1.0, ripple / limit)  # continuous at the limit
            got = evaluate(result, name, {"ripple_limit": limit})
            assert got == pytest.approx(want, rel=1e-12), limit
    hand = _by_hand(rollout)
    assert hand["ripple"] < 0.05  # the smooth PD is within the configured limit
    configured = evaluate(rollout, name, TUNING.cost_parameters(name))
    assert configured == evaluate(rollout, "rmse_cartesian")
    assert _by_hand(saturated)["ripple"] > 1.0  # the corner chatters: penalised 20x and more
    assert evaluate(saturated, name) > 20 * evaluate(saturated, "rmse_cartesian")


def test_ripple_weighted_cost_by_hand(rollout, saturated):
    name = "rmse_cartesian_ripple_weighted"
    assert TUNING.cost_parameters(name) == {"ripple_weight": 1e-5}  # m/(N m)
    for result in (rollout, saturated):
        hand = _by_hand(result)
        for weight in (0.0, 1e-5, 1e-3):
            want = hand["rmse_cartesian"] + weight * hand["ripple"]
            got = evaluate(result, name, {"ripple_weight": weight})
            assert got == pytest.approx(want, rel=1e-12), weight
        assert evaluate(result, name, {"ripple_weight": 0.0}) == evaluate(result, "rmse_cartesian")
    # The weight trades: the chattering corner pays ripple_weight x 2.5 N m more than its RMSE.
    extra = evaluate(saturated, name) - evaluate(saturated, "rmse_cartesian")
    assert extra == pytest.approx(1e-5 * _by_hand(saturated)["ripple"], rel=1e-9)


def test_saturation_penalised_cost_by_hand(rollout, saturated):
    name = "rmse_cartesian_saturation_penalised"
    limit = load_conditions()["actuators"].drive.torque_limit  # N m
    assert np.max(np.abs(saturated.tau)) == pytest.approx(limit)  # the limit binds
    hand = _by_hand(saturated)
    assert 0.5 < hand["saturated"] < 1
    want = hand["rmse_cartesian"] * (1.0 + hand["saturated"])
    assert evaluate(saturated, name) == pytest.approx(want, rel=1e-12)
    # Without a torque limit nothing saturates and the cost is the Cartesian RMSE.
    assert _by_hand(rollout)["saturated"] == 0.0
    assert evaluate(rollout, name) == evaluate(rollout, "rmse_cartesian")


def test_ripple_limited_cost_penalises_chattering_only():
    """On the whole Case I: the IT2's smooth gains pay nothing, the box's corner pays."""
    sim = make_simulator("it2", SCENARIOS["I"])
    smooth, chattering = sim.simulate_batch(np.array([HAND_PICKED, CORNER]))
    name = "rmse_cartesian_ripple_limited"
    limit = TUNING.cost_parameters(name)
    assert evaluate(smooth, name, limit) == evaluate(smooth, "rmse_cartesian")  # << 0.05 N m
    ripple = max(chattering.metrics[f"chattering_{i}"][0] for i in (1, 2, 3))
    assert ripple > 1.0
    want = evaluate(chattering, "rmse_cartesian") * ripple / 0.05
    assert evaluate(chattering, name, limit) == pytest.approx(want)
    with pytest.raises(ValueError, match="ripple_limit"):
        evaluate(smooth, name, {"ripple_limit": 0.0})


# ------------------------------------------------------------------ the [cost.NAME] tables
def _config() -> dict:
    return tomllib.loads(DEFAULT_CONFIG.read_text())


def test_the_scenario_file_sets_the_documented_parameters():
    assert TUNING.cost_parameters("rmse_cartesian_ripple_limited") == {"ripple_limit": 0.05}
    assert TUNING.cost_parameters("rmse_cartesian_ripple_weighted") == {"ripple_weight": 1e-5}
    assert TUNING.cost_parameters("rmse_cartesian") == {}
    for name, cost in COSTS.items():  # the file states the defaults, or leaves them
        assert TUNING.cost_parameters(name) == cost.defaults()


def test_a_parameter_the_file_leaves_out_takes_its_default():
    config = _config()
    del config["cost"]
    _, tuning = parse_config(config, "file.toml")
    assert tuning.costs == {n: c.defaults() for n, c in COSTS.items() if c.parameters}
    config = _config()
    config["cost"]["rmse_cartesian_ripple_limited"] = {"ripple_limit": 0.2}
    del config["cost"]["rmse_cartesian_ripple_weighted"]
    _, tuning = parse_config(config, "file.toml")
    assert tuning.cost_parameters("rmse_cartesian_ripple_limited") == {"ripple_limit": 0.2}
    assert tuning.cost_parameters("rmse_cartesian_ripple_weighted") == {"ripple_weight": 1e-5}


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("", "[cost.nonsense]\nx = 1\n", r"\[cost.nonsense\]: unknown cost 'nonsense'"),
        ("", "[cost.rmse_cartesian]\nscale = 1\n", r"\[cost.rmse_cartesian\].*'scale'"),
        ("ripple_limit = 0.05", "ripple_weight = 1.0",
         r"\[cost.rmse_cartesian_ripple_limited\].*'ripple_weight'"),
        ("", "[cost]\nrmse_joint = 1.0\n", r"\[cost.rmse_joint\]: must be a table"),
    ],
)  # fmt: skip
def test_bad_cost_tables_are_refused_naming_file_table_and_key(tmp_path, old, new, match):
    path = tmp_path / "bad.toml"
    text = DEFAULT_CONFIG.read_text()
    text = text.replace(old, new) if old else text + "\n" + new
    path.write_text(text)
    with pytest.raises(ValueError, match=rf"bad.toml {match}"):
        load_config(path)


@pytest.mark.parametrize("value", ["0.0", "-0.05", "true", '"0.05"', "nan"])
def test_a_ripple_limit_outside_its_limits_is_refused(tmp_path, value):
    path = tmp_path / "bad.toml"
    path.write_text(DEFAULT_CONFIG.read_text().replace("ripple_limit = 0.05",
                                                       f"ripple_limit = {value}"))  # fmt: skip
    at = r"bad.toml \[cost.rmse_cartesian_ripple_limited\]: ripple_limit must be"
    with pytest.raises(ValueError, match=at):
        load_config(path)


def test_a_cost_parameter_left_in_the_tuning_table_is_refused_with_a_hint():
    config = _config()
    config["tuning"]["ripple_limit"] = 0.05
    with pytest.raises(ValueError, match=r"\[tuning\]: unknown key.*belongs in \[cost.NAME\]"):
        parse_config(config, "old.toml")
    config = _config()
    config["cost"] = 3
    with pytest.raises(ValueError, match=r"old.toml: \[cost\] must hold"):
        parse_config(config, "old.toml")


# ------------------------------------------------------------------ one entry adds a cost
def _peak_torque(result, scale):
    return scale * max(result.metrics[f"tau_peak_{i}"][0] for i in (1, 2, 3))


NEW = Cost(
    "peak_torque", "N m",
    {"scale": CostParameter(unit="1", default=1.0, minimum=0.0, open_minimum=True,
                            description="a factor on the peak")},
    _peak_torque, "The worst joint's peak torque, scaled.",
)  # fmt: skip


@pytest.fixture
def new_cost(monkeypatch):
    monkeypatch.setitem(COSTS, NEW.name, NEW)
    return NEW.name


def test_a_new_cost_is_one_entry_for_the_settings_and_the_listing(new_cost, rollout, capsys):
    config = _config()
    _, tuning = parse_config(config, "file.toml")
    assert tuning.cost_parameters(new_cost) == {"scale": 1.0}
    config["cost"][new_cost] = {"scale": 2.0}
    _, tuning = parse_config(config, "file.toml")
    peak = np.abs(rollout.tau).max()
    assert evaluate(rollout, new_cost, tuning.cost_parameters(new_cost)) == pytest.approx(2 * peak)
    config["cost"][new_cost] = {"scale": 0.0}
    with pytest.raises(ValueError, match=r"\[cost.peak_torque\]: scale must be > 0 1"):
        parse_config(config, "file.toml")
    assert main(["list", "costs"]) == 0
    assert capsys.readouterr().out.split() == list(COSTS) and new_cost in COSTS


def test_a_new_cost_is_accepted_by_tune(new_cost, tmp_path):
    out = tmp_path / "tune_pd.json"
    argv = ["tune", "--controller", "pd", "--optimizer", "random", "--budget", "3",
            "--cost", new_cost, "--out", str(out), "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    record = TuneRecord.read(out, "pd")
    assert (record.cost_name, record.cost_unit, record.nfev) == (new_cost, "N m", 3)
    assert record.cost_parameters == {"scale": 1.0}
    assert math.isfinite(record.cost) and record.cost > 0


def test_a_new_cost_is_accepted_by_a_study(new_cost, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(
        'controllers = ["pd"]\noptimizers = ["random"]\nconditions = ["ideal"]\n'
        f'costs = ["rmse_cartesian", "{new_cost}", "rmse_cartesian_ripple_limited"]\n'
        "seeds = [1]\nbudget = 4\n"
    )
    spec = load_spec(path)
    assert spec.costs == ("rmse_cartesian", new_cost, "rmse_cartesian_ripple_limited")
    assert spec.cost_parameters == {
        "rmse_cartesian": {},
        new_cost: {"scale": 1.0},
        "rmse_cartesian_ripple_limited": {"ripple_limit": 0.05},
    }
    cells = [task.cell() for task in make_tasks(spec, "x")]
    assert [c["cost_parameters"] for c in cells] == list(spec.cost_parameters.values())
    path.write_text(path.read_text().replace(new_cost, "nonsense"))
    with pytest.raises(ValueError, match="unknown cost 'nonsense'"):
        load_spec(path)
