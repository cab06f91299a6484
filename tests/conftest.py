import numpy as np
import pytest

from drake_biped.control.robot_model import RobotModel
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.pose import standing_pose


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return RobotModel(DEFAULT_MODEL)


@pytest.fixture(scope="session")
def stance_state(robot) -> np.ndarray:
    """A standing state at rest: hip 0.80 m high, COM 3 cm ahead of the ankles."""
    q = standing_pose(robot.plant, 0.80, 0.03)
    return np.concatenate([q, np.zeros(robot.nv)])
