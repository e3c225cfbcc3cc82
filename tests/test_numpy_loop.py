"""The compiled rollout against an independent numpy path (other robot equations, 49-rule FLC)."""

import numpy as np
import pytest

from reports.config.scenarios import load_config
from reports.control.simulators import make_simulator
from reports.verify.numpy_loop import simulate_numpy

SCENARIOS, _ = load_config()


@pytest.mark.parametrize("kind", ["t1", "it2"])
def test_compiled_rollout_equals_numpy_loop(kind):
    gains = np.array([30.0, 25.0, 35.0, 1.0, 0.8, 1.2, 40.0, 35.0, 45.0])
    t, p, tau = simulate_numpy(kind, SCENARIOS["II"], gains, duration=0.25)
    compiled = make_simulator(kind, SCENARIOS["II"], duration=0.25).simulate(gains)
    np.testing.assert_array_equal(t, compiled.t)
    np.testing.assert_allclose(compiled.p, p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(compiled.tau, tau, rtol=0, atol=1e-9)
    assert np.max(np.abs(tau)) > 0.1  # the loop really acts
