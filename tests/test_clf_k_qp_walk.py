"""A 3-step CLF-K-QP walk of set B in the contact simulation (slow: CI runs it): it walks, and
the log holds the measured and the desired centroidal momentum (Fig. 6's k and R)."""

from pathlib import Path

import numpy as np
import pytest
from conftest import three_human_steps

from drake_biped.control.robot_model import RobotModel

WALK = Path(__file__).parent.parent / "diagrams" / "nominal_clf_k_qp.yaml"


@pytest.mark.slow
def test_three_clf_k_steps_log_their_momentum():
    scenario, gait, simulation, _ = three_human_steps(WALK)
    log = simulation.log
    k, R = log.extra["centroidal_momentum"][:, 0], log.extra["desired_momentum"][:, 0]
    V_k = log.extra["momentum_clf"][:, 0]
    np.testing.assert_allclose(V_k, (k - R) ** 2, rtol=1e-9, atol=1e-12)
    # the logged k is Drake's momentum about the COM of the logged state
    robot = RobotModel(scenario.model)
    plant, ctx = robot.plant, robot.context
    for i in np.linspace(0, len(log.t) - 1, 7).astype(int):
        plant.SetPositionsAndVelocities(ctx, np.concatenate([log.q[i], log.v[i]]))
        h = plant.CalcSpatialMomentumInWorldAboutPoint(
            ctx, plant.CalcCenterOfMassPositionInWorld(ctx)
        )
        assert k[i] == pytest.approx(h.rotational()[1], abs=1e-9)
    # regulated, k stays near R after the first step (0.1 N m s: the unregulated walk's RMS)
    after = log.t > gait.step_time
    assert np.sqrt(np.mean((k[after] - R[after]) ** 2)) < 0.1
