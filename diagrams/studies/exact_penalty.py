"""The exact penalty on one standing snapshot (README, "Relaxation"; the state of
tests/test_clf_qp.py::test_the_clf_holds_exactly_where_the_old_penalty_relaxed_it).

    python diagrams/studies/exact_penalty.py

The standing pose of diagrams/stand.yaml at rest, with a COM-z error of 0.2 mm growing at
epsilon times that (y_dot = epsilon y, along P_eps's top eigenvector): V_dot / V, the relaxation
and the largest torque for the former p_1 = 1e5 with p = 10 on the normalized delta, the exact
penalty of the defaults, and p alone.
"""

import numpy as np

from drake_biped.control.clf import ResClf
from drake_biped.control.clf_qp import ClfProblem, ClfQp, ClfQpConfig
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.control.robot_model import RobotModel
from drake_biped.plant import DEFAULT_MODEL
from drake_biped.pose import standing_pose

EPS, ERROR = 50.0, 2e-4

robot = RobotModel(DEFAULT_MODEL)
q = standing_pose(robot.plant, 0.80, 0.03)
snap = robot.evaluate(np.concatenate([q, np.zeros(robot.nv)]))
builder = OutputBuilder(robot, snap).com_x((snap.com[0], 0.0, 0.0))
builder.com_z((snap.com[1] - ERROR, -EPS * ERROR, 0.0))
outputs = builder.torso_pitch((snap.torso_pitch, 0.0, 0.0)).build()
clf = ResClf(3, EPS)
c = clf.normalization
cases = {
    "former: p_1 = 1e5, p = 10 on the normalized delta": dict(
        exact_penalty=1e5 / (clf.max_multiplier / c), relaxation_weight=10 * c**2
    ),
    "default: exact penalty 2 x the multiplier, the source's p = 10": {},
    "p = 10 alone (no exact penalty)": dict(exact_penalty=0.0),
}
print(
    f"required: V_dot / V <= -{clf.rate:.1f} /s; the row's multiplier bound "
    f"{clf.max_multiplier / c:.4g} (normalized)"
)
for label, kwargs in cases.items():
    config = ClfQpConfig(torque_limit=30.0, **kwargs)  # the source's 30 N m (no row binds)
    sol = ClfQp(config, robot.B, {BOTH: 3}).solve(snap, ClfProblem(BOTH, outputs))
    V, LfV, LgV = clf.evaluate(outputs.eta)
    V_dot = LfV + LgV @ (outputs.J @ sol.v_dot + outputs.bias)
    print(
        f"{label}: V_dot / V = {V_dot / V:.1f} /s, delta = {sol.delta:.3g} V/s, "
        f"max |u| = {np.max(np.abs(sol.u)):.1f} N m"
    )
