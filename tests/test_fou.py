"""The IT2 controller with a tunable footprint of uncertainty (fuzzy.fou, it2_fou)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzy import IT2Controller
from fuzzy.fou import FOU_BOUNDS, FOU_NAMES, check_fou, controller_with_fou, fou_pd_function
from reports.config.scenarios import load_config
from reports.control.laws import GAIN_NAMES
from reports.control.registry import controller, search_bounds
from reports.control.simulators import make_simulator

FOU = fou_pd_function()
PAPER_FOU = (0.2, 0.8, 0.2, 0.8)
RNG = np.random.default_rng(11)
POINTS = RNG.uniform(-2.0, 2.0, (300, 2))  # beyond the universe too: saturation
SCALES = RNG.uniform(0.0, 3.0, (300, 3))


def _outputs(function, *extra):
    pairs = zip(POINTS, SCALES, strict=True)
    return np.array([float(function(e, de, *k, *extra)) for (e, de), k in pairs])


def test_at_the_papers_fou_it_is_the_it2_controller():
    ours = _outputs(FOU, list(PAPER_FOU))
    np.testing.assert_allclose(ours, _outputs(IT2Controller().pd_function), rtol=0, atol=1e-14)


fous = st.tuples(*(st.floats(low, high) for low, high in FOU_BOUNDS))


@settings(max_examples=15, deadline=None)
@given(fou=fous)
def test_any_fou_equals_the_numeric_controller_of_those_sets(fou):
    numeric = controller_with_fou(fou)
    assert numeric.settings.error.lower_partition.sets[3].height == pytest.approx(fou[1])
    e, de = POINTS[:40].T
    k_p, k_d, k_o = SCALES[:40].T
    ours = [float(FOU(*args, list(fou))) for args in zip(e, de, k_p, k_d, k_o, strict=True)]
    theirs = [float(numeric.pd_function(*args)) for args in zip(e, de, k_p, k_d, k_o, strict=True)]
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-13)


def test_the_fou_changes_the_output():
    wide, narrow = [1 / 3, 1.0, 1 / 3, 1.0], [0.18, 0.1, 0.18, 0.1]
    assert np.max(np.abs(_outputs(FOU, wide) - _outputs(FOU, narrow))) > 1e-2


@pytest.mark.parametrize(
    ("fou", "match"),
    [([0.1, 0.8, 0.2, 0.8], "w_e"), ([0.2, 1.2, 0.2, 0.8], "h_e"), ([0.2, 0.8, 0.4, 0.8], "w_de"),
     ([0.2, 0.8, 0.2, 0.0], "h_de"), ([0.2, 0.8], "4 FOU values")],
)  # fmt: skip
def test_an_fou_outside_its_box_is_refused(fou, match):
    with pytest.raises(ValueError, match=match):
        check_fou(fou)


def test_it2_fou_is_registered_with_its_box_and_checks():
    spec = controller("it2_fou")
    _, tuning = load_config()
    assert spec.gain_names == GAIN_NAMES + FOU_NAMES
    box = search_bounds("it2_fou", tuning)
    assert box[:9] == [tuning.bounds] * 9 and tuple(box[9:]) == FOU_BOUNDS
    good = np.array([5.0] * 9 + list(PAPER_FOU))
    np.testing.assert_array_equal(spec.check_gains(good), good)
    with pytest.raises(ValueError, match="h_e"):
        spec.check_gains([5.0] * 9 + [0.2, 1.5, 0.2, 0.8])
    with pytest.raises(ValueError, match="K_p1"):
        spec.check_gains([-1.0] + [5.0] * 8 + list(PAPER_FOU))
    with pytest.raises(ValueError, match="13 values"):
        spec.check_gains([5.0] * 9)
    assert spec.fuzzy(good).settings == IT2Controller().settings


def test_it2_fou_rollout_at_the_papers_fou_matches_it2():
    scenarios, _ = load_config()
    gains = np.array([2.0, 2.0, 2.0, 0.2, 0.2, 0.2, 10.0, 10.0, 10.0])
    a = make_simulator("it2", scenarios["I"], duration=0.5).simulate(gains)
    b = make_simulator("it2_fou", scenarios["I"], duration=0.5).simulate([*gains, *PAPER_FOU])
    np.testing.assert_allclose(b.tau, a.tau, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.p, a.p, rtol=0, atol=1e-14)
