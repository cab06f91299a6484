"""The push comparison end to end on a short walk: both controllers pushed on step 1 at
rho = 0.21 s and unpushed, through apps/compare_push_controllers.py (slow: 4 contact
simulations of 2.5 s)."""

import json
from pathlib import Path

import numpy as np
import pytest
from script_modules import load_script

from drake_biped.analysis.push_compare import centroidal_momenta
from drake_biped.analysis.records import load_log
from drake_biped.control.robot_model import RobotModel

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


def _app():
    return load_script("apps/compare_push_controllers.py")


def short(path: Path, folder: Path) -> Path:
    """The scenario pushed on step 1 (not 5), for 2.5 s: the push near 0.8 s, 2 steps after."""
    text = path.read_text()
    assert "step: 5}" in text and "duration: 10.5" in text
    out = folder / path.name
    out.write_text(text.replace("step: 5}", "step: 1}").replace("duration: 10.5", "duration: 2.5"))
    return out


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    app = _app()
    folder = tmp_path_factory.mktemp("push_compare")
    qp = short(ROOT / "diagrams" / "push_clf_qp.yaml", folder)
    k_qp = short(ROOT / "diagrams" / "push_clf_k_qp.yaml", folder)
    args = ["--clf-qp", str(qp), "--clf-k-qp", str(k_qp), "--output", str(folder / "out")]
    status = app.main(args)
    return folder / "out", status, args


def test_both_pushed_walks_are_pushed_once_on_the_chosen_step_and_walk_on(compared):
    out, status, _ = compared
    report = json.loads((out / "report.json").read_text())
    assert status == 1  # fewer than 10 steps after the push in 2.5 s: the app says so
    for controller, check in report["checks"].items():
        push = check["push"]
        assert push["as_triggered"], controller  # one push, 50 ticks, on step 1 from tau
        assert push["steps"] == [1] and push["ticks"] == 50
        assert 0.21 <= push["tau_at_start"] < 0.215
        assert not any(check["fell"].values()) and check["steps_after_push"] >= 2
        assert check["qp_failures"] == {"push": 0, "nominal": 0}
        assert not check["survived_10_steps"]
    for name in ("table2.md", "table2.csv", "fig5_outputs.png", "fig6_push.png"):
        assert (out / name).stat().st_size > 0
    for key, found in report["saturation"].items():  # fractions of the window's ticks
        assert 0 <= found["cop_on_bound"] <= 1 and 0 <= found["clf_relaxed"] <= 1, key
    assert report["saturation"]["CLF-K-QP/push/pushed_step"]["momentum_clf_relaxed"] >= 0
    table = (out / "table2.md").read_text()
    assert "(12.919)" in table and "(0.380)" in table and "n/a" not in table


def test_the_logged_momentum_is_the_centroidal_momentum_of_the_logged_state(compared):
    out, _, _ = compared
    log = load_log(out / "push_clf_k_qp" / "log.npz")
    pushed = np.flatnonzero(log.extra["push_force"][:, 0])
    ticks = slice(pushed[0] - 20, pushed[-1] + 100)  # through the push
    x = np.hstack([log.q, log.v])[ticks]
    k = centroidal_momenta(RobotModel(log.model_file), x)
    np.testing.assert_allclose(log.extra["centroidal_momentum"][ticks, 0], k, atol=1e-9)
    assert np.ptp(k) > 0.5  # the push moves it [N m s]


def test_reuse_reads_the_saved_runs_and_gives_the_same_table(compared):
    app = _app()
    out, _, args = compared
    before = (out / "table2.csv").read_text()
    (out / "table2.csv").unlink()
    assert app.main([*args, "--reuse"]) == 1
    assert (out / "table2.csv").read_text() == before
