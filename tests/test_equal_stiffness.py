"""Equal stiffness: the unit-slope variants of T1 and IT2 (t1_unit, it2_unit)."""

import numpy as np
import pytest

from reports.config.scenarios import load_config
from reports.control.laws import surface_slopes, unit_slope_scale
from reports.control.registry import CONTROLLERS, controller, joint_output_gains, report_controllers
from reports.control.simulators import make_simulator

GAINS = np.array([2.0, 2.5, 3.0, 0.2, 0.25, 0.3, 10.0, 12.0, 14.0])


@pytest.mark.parametrize("kind", ["t1_unit", "it2_unit"])
def test_the_variants_have_a_unit_slope_at_the_origin(kind):
    s_e, s_de = surface_slopes(controller(kind).surface())
    assert s_e == pytest.approx(-1.0, abs=1e-9)
    base = controller(kind.removesuffix("_unit")).surface()
    assert s_de == pytest.approx(surface_slopes(base)[1] * unit_slope_scale(base), rel=1e-12)


def test_t1_is_steeper_than_it2_so_the_scales_differ():
    t1, it2 = (unit_slope_scale(controller(k).surface()) for k in ("t1", "it2"))
    assert t1 < 1.0 and t1 < it2  # T1 falls faster: its unit-slope output is scaled down more
    assert 1 / t1 == pytest.approx(1.53, abs=0.01)


@pytest.mark.parametrize("kind", ["t1", "it2"])
def test_a_variant_is_its_controller_with_k_o_scaled(kind):
    scenarios, _ = load_config()
    scale = CONTROLLERS[f"{kind}_unit"].output_scale()
    scaled = GAINS.copy()
    scaled[6:9] *= scale
    a = make_simulator(f"{kind}_unit", scenarios["I"], duration=0.3).simulate(GAINS)
    b = make_simulator(kind, scenarios["I"], duration=0.3).simulate(scaled)
    np.testing.assert_allclose(a.tau, b.tau, rtol=1e-13, atol=1e-13)
    k_p, k_d, k_o = joint_output_gains(f"{kind}_unit", GAINS)
    np.testing.assert_allclose(k_o, GAINS[6:9] * scale, rtol=0)
    np.testing.assert_array_equal(joint_output_gains(kind, GAINS)[2], GAINS[6:9])


def test_at_equal_gains_the_variants_have_equal_small_signal_stiffness():
    stiffness = {}
    for kind in ("t1_unit", "it2_unit", "pd"):
        s_e, _ = surface_slopes(controller(kind).surface())
        stiffness[kind] = GAINS[6] * GAINS[0] * abs(s_e)
    assert stiffness["t1_unit"] == pytest.approx(stiffness["it2_unit"], rel=1e-9)
    assert stiffness["t1_unit"] == pytest.approx(stiffness["pd"], rel=1e-9)


def test_the_variants_are_selectable_but_not_in_the_report():
    assert {"t1_unit", "it2_unit"} <= set(CONTROLLERS)
    assert not set(report_controllers()) & {"t1_unit", "it2_unit"}
    assert {"t1", "it2"} <= set(report_controllers())
