"""The compiled core's guards (drake_biped/control/compiled.py): the wrench rows of a contact mode
with no sole (a flight phase) are none, rows that do not split evenly over the soles' caps are
refused; the compiled DAQP call is checked against daqp.solve on a reference QP, and where they
disagree (another struct layout than daqp 0.11's) the QPs go through daqp.solve, with a
warning, and solve the same."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from drake_biped.bench.qp_backends import load_qps
from drake_biped.control import compiled
from drake_biped.control.qp import ParametricQp

SNAPSHOTS = load_qps(Path(__file__).parent / "data" / "qp_snapshots.npz")
NEEDS_DAQP = pytest.mark.skipif(not compiled.HAVE_DAQP, reason="another daqp than 0.11")


def _wrench_case(nw, nsoles, nu=4, nf=6):
    rng = np.random.default_rng(3)
    F = rng.standard_normal((nf, nu + 1 + 2))[:, : nu + 1]  # a view, as clf_qp passes
    out = np.full((nw, nu + 3), 7.0)[:, :nu], np.full(nw, 7.0), np.full(nw, 7.0)
    Aw = rng.standard_normal((nw, nf))
    return (Aw, rng.standard_normal(nw), rng.standard_normal(nw), F, np.ones(nsoles), *out)


def test_a_contact_mode_with_no_sole_has_no_wrench_rows():
    args = _wrench_case(0, 0, nf=0)
    compiled.wrench_rows(*args)  # no division by the zero soles
    assert args[5].shape == (0, 4) and args[6].shape == (0,)


def test_wrench_rows_with_no_or_uneven_soles_are_refused():
    for nw, nsoles in ((4, 0), (5, 2)):
        args = _wrench_case(nw, nsoles)
        with pytest.raises(ValueError, match="same number per sole"):
            compiled.wrench_rows(*args)
        assert (args[6] == 7.0).all()  # nothing written


def test_wrench_rows_of_two_soles_are_aw_times_f_with_each_sole_s_cap():
    Aw, lbw, ubw, F, caps, A, lb, ub = _wrench_case(10, 2)
    caps[:] = 3.0, 5.0
    compiled.wrench_rows(Aw, lbw, ubw, F, caps, A, lb, ub)
    P = Aw @ F
    np.testing.assert_allclose(A, P[:, :-1], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(lb, lbw - P[:, -1], rtol=1e-14, atol=1e-14)
    cap_rows = np.where(np.arange(10) % 5 == 0, np.repeat(caps, 5), ubw)
    np.testing.assert_allclose(ub, cap_rows - P[:, -1], rtol=1e-14, atol=1e-14)


@NEEDS_DAQP
def test_the_compiled_daqp_call_agrees_with_daqp_solve_on_the_reference_qp():
    assert compiled.daqp_layout_ok()
    assert compiled.DaqpCall(3, 4).compiled


@pytest.fixture
def layout_check():
    compiled.daqp_layout_ok.cache_clear()
    yield
    compiled.daqp_layout_ok.cache_clear()


@NEEDS_DAQP
def test_a_disagreeing_compiled_call_warns_and_solves_through_daqp_solve(layout_check, monkeypatch):
    real = compiled._daqp_solve

    def moved(*args):  # as if DAQP's structs had moved: the iteration count read wrong
        flag, iterations, solve_time = real(*args)
        return flag, iterations + 1, solve_time

    with monkeypatch.context() as patch:
        patch.setattr(compiled, "_daqp_solve", moved)
        with pytest.warns(UserWarning, match="struct layout is not daqp 0.11's; solving through"):
            assert not compiled.daqp_layout_ok()
    assert not compiled.DaqpCall(3, 4).compiled  # the answer is kept: one warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fallback: dict = {}
        reference: dict = {}
        for qp in SNAPSHOTS:
            eq = (qp.A_eq, qp.b_eq) if len(qp.b_eq) else (None, None)
            results = []
            for programs, compiled_call in ((fallback, False), (reference, True)):
                p = programs.get(qp.key())
                if p is None:
                    p = programs[qp.key()] = ParametricQp(*qp.key(), solver="daqp", fallback=None)
                    p._daqp.compiled = compiled_call
                p.update(qp.H, qp.f, qp.A, qp.lb, qp.ub, *eq)
                results.append(p.solve())
            slow, fast = results
            assert slow.ok and fast.ok and slow.iterations == fast.iterations
            np.testing.assert_allclose(slow.x, fast.x, rtol=1e-12, atol=1e-12)
    assert len(fallback) > 1
