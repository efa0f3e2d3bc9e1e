"""tune(surface=...): the search judges the chosen surface's own linear loop.

The spectral objective and the frozen margins of the search (``tuning._Judge``, on
``LoopFamily`` arrays) against independent computations on python-control's linear loop of
the same design: the Wk-weighted H2 norm by a Lyapunov equation of the loop in series with
the ISO 2631 Wk filter and the ISO 8608 road (white road velocity), and the poles at every
corner of the box.
"""

import itertools
import math

import control as ct
import numpy as np
import pytest
import scipy.linalg

import suspension_ctrl as sc
from suspension_ctrl import frequency, linear, metrics, tuning
from suspension_ctrl.design import SMCDesign
from suspension_ctrl.surfaces import LinearGain, LinearSurface, TravelRateSurface, TravelSurface

P = sc.lin_kanellakopoulos()
ROWS = np.array([[2.2, 29.8, 1.9], [6.0, 15.0, 50.0]])  # (S, K_eff, L), 1/s


def _design(surface, K_eff, L):
    return SMCDesign(surface, K=K_eff, kst=0.0, phi=0.05, gain=LinearGain(L))


def _lyapunov_wk_rms(sysl, road_class="C", speed=20.0):
    """Wk-weighted RMS body acceleration over all frequencies, by hand: the loop's road
    input z as the integral of the white road velocity (a state; its pole cancels, body_acc
    has no DC response to z), in series with the Wk filter, X from A X + X A' + B B' = 0."""
    j = sysl.output_labels.index("body_acc")
    n = sysl.nstates
    Aa = np.block([[sysl.A, sysl.B[:, :1]], [np.zeros((1, n + 1))]])
    Ba = np.vstack([sysl.B[:, 1:], [[1.0]]])
    Ca = np.hstack([sysl.C[[j]], sysl.D[[j], :1]])
    acc = ct.minreal(ct.ss(Aa, Ba, Ca, sysl.D[[j], 1:]), tol=1e-9, verbose=False)
    assert acc.nstates == n and np.max(acc.poles().real) < 0
    ser = ct.series(acc, metrics.iso2631_wk_ss())
    X = scipy.linalg.solve_continuous_lyapunov(ser.A, -ser.B @ ser.B.T)
    intensity = frequency.road_velocity_psd(road_class, speed) / 2  # two-sided
    return math.sqrt(intensity * (ser.C @ X @ ser.C.T)[0, 0])


@pytest.mark.parametrize("family", ["travel", "travel-rate"])
def test_the_search_objective_is_the_surface_s_own_linear_loop(family):
    surf = tuning._surface_family(family)
    judge = tuning._Judge(P, P, linear.Uncertainty(), "C", 20.0, surf)
    paper = tuning._Judge(P, P, linear.Uncertainty(), "C", 20.0, tuning._surface_family("linear"))
    col = tuning._COL
    for row in ROWS:
        S, K_eff, L = row
        sysl = linear.linear_loop(_design(surf(S), K_eff, L), P)
        # on ISO 8608's band: python-control's loop through the spectral integral. 1e-5:
        # linear_loop's plant is control.linearize's numerical Jacobian, LoopFamily's
        # spring its exact tangent stiffness (the travel feels it most: 2e-6 measured)
        got = judge(row[None], n_points=None)[0]
        ref = frequency.iso8608_rms(sysl, "C", 20.0)
        assert got[col["wk_rms_body_acc"]] == pytest.approx(ref["wk_rms_body_acc"], rel=1e-5)
        assert got[col["rms_susp_travel"]] == pytest.approx(ref["rms_susp_travel"], rel=1e-5)
        # over all frequencies: the Lyapunov H2 norm (no spectral integral at all); the
        # grid's error on the wide band is below 1e-6 (tests/test_frequency.py), the
        # Jacobian's as above
        judge.band = (1e-5 * 20.0, 1e3 * 20.0)
        wide = judge(row[None], n_points=None)[0][col["wk_rms_body_acc"]]
        judge.band = (tuning.ISO8608_BAND[0] * 20.0, tuning.ISO8608_BAND[1] * 20.0)
        assert wide == pytest.approx(_lyapunov_wk_rms(sysl), rel=1e-5)
        # the frozen margin: the largest real part over every corner of the box
        worst = max(
            np.max(
                linear.linear_loop(
                    _design(surf(S), K_eff, L),
                    P,
                    belief=P.replace(ms=v["belief_ms"]),
                    cs=v["cs"],
                    ct=v["ct"],
                    k=v["k"],
                )
                .poles()
                .real
            )
            for v in linear.Uncertainty().vertices(P)
        )
        assert got[col["margin"]] == pytest.approx(worst, rel=1e-6, abs=1e-9)
        # and it is not the paper surface's objective (what the search judged before)
        old = paper(row[None], n_points=None)[0][col["wk_rms_body_acc"]]
        assert abs(old / got[col["wk_rms_body_acc"]] - 1) > 0.01


def test_which_orders_of_the_gains_the_linear_loop_cannot_tell_apart():
    # the premise of the folds: K_eff and L are a set for every surface; S joins them for
    # a surface (s + S) d on one coordinate (the travel rate's d = x1 - x3), not for the
    # travel surface S (x1 - x3) + x2 (python-control loops at a wrong belief, no tyre
    # damping)
    def poles(surface, K, L):
        d = _design(surface, K, L)
        return np.sort_complex(
            linear.linear_loop(d, P, belief=P.replace(ms=1.2 * P.ms), ct=0.0).poles()
        )

    g = (2.2, 29.8, 1.9)
    for cls in (TravelSurface, TravelRateSurface, LinearSurface):
        ref = poles(cls(g[0]), g[1], g[2])
        np.testing.assert_allclose(poles(cls(g[0]), g[2], g[1]), ref, rtol=1e-9, atol=1e-9)
        swaps = [np.max(np.abs(poles(cls(S), K, L) - ref)) for S, K, L in itertools.permutations(g)]
        if cls is TravelSurface:
            assert max(swaps) > 1.0  # S is not one of a set here
        else:
            assert max(swaps) <= 1e-9 * np.max(np.abs(ref))


@pytest.fixture(scope="module")
def tuned_travel():
    return tuning.tune("C", 20.0, n_search=64, surface="travel")


def test_tuned_travel_design_is_certified_verified_and_its_own_optimum(tuned_travel):
    res = tuned_travel
    d = res.design
    assert d.surface.family == "travel" and res.loop.holds
    assert bool(res.verification["ok"].all())
    # independently: every corner of the box at Re <= -alpha on python-control's loops
    for v in linear.Uncertainty().vertices(P):
        loop = linear.linear_loop(
            d, P, belief=P.replace(ms=v["belief_ms"]), cs=v["cs"], ct=v["ct"], k=v["k"]
        )
        assert np.max(loop.poles().real) <= -res.loop.alpha
    # the reported comfort is the travel loop's, and the search's best feasible rows were
    # judged on that loop: the winner's own gains, re-judged, give the reported Wk RMS
    spec = frequency.iso8608_rms(linear.linear_loop(d, P), "C", 20.0)
    assert res.spectral["wk_rms_body_acc"] == pytest.approx(spec["wk_rms_body_acc"], rel=1e-9)
    S, K_eff, L = d.surface.S, d.K + d.kst / d.phi, d.gain.l1
    judged = res.search[
        np.isclose(res.search["S"], S)
        & np.isclose(np.minimum(res.search["K_eff"], res.search["L"]), min(K_eff, L))
        & np.isclose(np.maximum(res.search["K_eff"], res.search["L"]), max(K_eff, L))
    ]
    assert len(judged) and judged["wk_rms_body_acc"].iloc[0] == pytest.approx(
        spec["wk_rms_body_acc"], rel=1e-3
    )  # 1e-3: the search's fixed 601-point grid against the adaptive one
