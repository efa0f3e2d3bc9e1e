"""Ride, handling and effort metrics of a simulated response.

Comfort uses the ISO 2631-1:1997 frequency weighting ``Wk`` (vertical
whole-body vibration), built as a python-control transfer function.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import control as ct
import numba
import numpy as np
import pandas as pd
from numba.extending import register_jitable
from scipy.linalg import cdf2rdf

from . import equations as eq
from ._validation import ParameterError, ParameterTypeError, SignalError, check_positive
from .params import QuarterCarParams

__all__ = [
    "WK_PARAMETERS",
    "METRICS",
    "METRIC_UNITS",
    "SETTLE_BAND",
    "N_SUMS",
    "WK_ORDER",
    "WK_MAX_DT",
    "record_lanes",
    "finish_metrics",
    "wk_discrete",
    "iso2631_wk",
    "iso2631_wk_ss",
    "weighted_rms",
    "settling_time",
    "evaluate",
]

#: ISO 2631-1:1997 Table 3 parameters of the Wk weighting (frequencies in Hz).
WK_PARAMETERS: dict[str, float] = {
    "f1": 0.4,
    "f2": 100.0,
    "f3": 12.5,
    "f4": 12.5,
    "Q4": 0.63,
    "f5": 2.37,
    "Q5": 0.91,
    "f6": 3.35,
    "Q6": 0.91,
}

#: Every metric, once: name -> (unit, label). :func:`evaluate` computes them from a
#: response and the batch engine streams them in the same order; plots label axes from it.
METRICS: dict[str, tuple[str, str]] = {
    "peak_x1": ("m", "peak $|x_1|$"),
    "rms_x1": ("m", "RMS $x_1$"),
    "peak_body_acc": ("m/s$^2$", "peak body acc."),
    "rms_body_acc": ("m/s$^2$", "RMS body acc."),
    "wk_rms_body_acc": ("m/s$^2$", "Wk-weighted RMS body acc."),
    "peak_susp_travel": ("m", "peak suspension travel"),
    "rms_susp_travel": ("m", "RMS suspension travel"),
    "rms_tyre_load_ratio": ("1", "RMS dynamic tyre load / static"),
    "peak_tyre_load_ratio": ("1", "peak dynamic tyre load / static"),
    "lift_off_time": ("s", "tyre lift-off time"),
    "peak_u": ("N", "peak $|u|$"),
    "rms_u": ("N", "RMS $u$"),
    "settling_time_x1": ("s", "settling time of $x_1$"),
    # the plant's contact (tyre and end stops, params.CONTACT_PARAMS)
    "time_in_flight": ("s", "time in flight"),
    "stop_impacts": ("1", "stop impacts"),
    "peak_stop_force": ("N", "peak stop force"),
}

#: Unit of each metric returned by :func:`evaluate` (plain text).
METRIC_UNITS: dict[str, str] = {k: u.replace("$^2$", "^2") for k, (u, _) in METRICS.items()}

#: Relative band of the settling time (of the excursion about the final value).
SETTLE_BAND = 0.05

#: Coarsest sampling interval of a response the Wk filter is evaluated on, s: the Nyquist
#: interval ``1 / (2 f2)`` of its upper band limit ``f2`` = 100 Hz. Coarser grids alias the
#: filter's fastest pole pair.
WK_MAX_DT = 1.0 / (2.0 * WK_PARAMETERS["f2"])


def _wk_factors() -> list[ct.TransferFunction]:
    p = WK_PARAMETERS
    s = ct.tf("s")
    w = {k: 2 * math.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
    q1 = 1 / math.sqrt(2)
    high = s**2 / (s**2 + w["f1"] / q1 * s + w["f1"] ** 2)  # band limit, high pass
    low = w["f2"] ** 2 / (s**2 + w["f2"] / q1 * s + w["f2"] ** 2)  # band limit, low pass
    trans = (1 + s / w["f3"]) / (1 + s / (p["Q4"] * w["f4"]) + (s / w["f4"]) ** 2)  # a-v
    step = (s**2 + w["f5"] / p["Q5"] * s + w["f5"] ** 2) / (
        s**2 + w["f6"] / p["Q6"] * s + w["f6"] ** 2
    )  # upward step
    return [high, low, trans, step]


def iso2631_wk() -> ct.TransferFunction:
    """ISO 2631-1 ``Wk`` weighting (vertical acceleration, seated/standing) as a TF.

    ``Wk = Hh Hl Ht Hs``: band limiting (2nd-order Butterworth high pass at 0.4 Hz and
    low pass at 100 Hz), acceleration-velocity transition (12.5 Hz, Q = 0.63) and
    upward step (2.37 Hz -> 3.35 Hz, Q = 0.91), with the parameters of the standard's
    Table 3. Input and output in m/s^2.

    Examples
    --------
    >>> import numpy as np
    >>> wk = iso2631_wk()
    >>> round(float(abs(wk(2j * np.pi * 1.0))), 3)  # ISO 2631-1 Table A.2: 0.482
    0.482
    """
    h = _wk_factors()
    return h[0] * h[1] * h[2] * h[3]


def iso2631_wk_ss() -> ct.StateSpace:
    """``Wk`` as a balanced-conditioned state space (series of its four 2nd-order factors).

    Better conditioned than :func:`iso2631_wk` for time-domain filtering.

    Examples
    --------
    >>> iso2631_wk_ss().nstates
    8
    """
    h = _wk_factors()
    sys = ct.tf2ss(h[0])
    for f in h[1:]:
        sys = ct.series(sys, ct.tf2ss(f))
    return sys


def _signal(resp: Any, name: str) -> np.ndarray:
    labels = list(resp.output_labels)
    if name not in labels:
        raise SignalError(
            f"the response has no output {name!r}; it has {labels}. Simulate a loop from "
            "closed_loop(...) so the plant's outputs are present."
        )
    y = np.asarray(resp.outputs)
    return y[labels.index(name)] if y.ndim == 2 else y


def weighted_rms(t: np.ndarray, acc: np.ndarray) -> float:
    """RMS of ``acc`` (m/s^2) after ISO 2631-1 ``Wk`` weighting, m/s^2.

    ``t`` must be uniformly spaced (``control.forced_response`` holds the input
    piecewise linear between samples); sample at 1 kHz or more to resolve Wk's 100 Hz
    band limit.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 20, 1e-3)
    >>> a = np.sin(2 * np.pi * 6.3 * t)  # 6.3 Hz: Wk = 1.054 in the standard's table
    >>> round(float(weighted_rms(t, a) / (1 / np.sqrt(2))), 2)
    1.05
    """
    t = np.asarray(t, dtype=float)
    acc = np.asarray(acc, dtype=float)
    if t.ndim != 1 or t.shape != acc.shape or t.size < 3:
        raise SignalError(
            f"weighted_rms needs 1-D t and acc of one shape; received {t.shape} and {acc.shape}."
        )
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=1e-12):
        raise SignalError(
            "weighted_rms needs uniformly spaced t; resample the response "
            "(simulate() returns a uniform grid)."
        )
    if not np.all(np.isfinite(acc)):
        raise SignalError("weighted_rms received NaN/inf accelerations; the simulation diverged.")
    y = ct.forced_response(iso2631_wk_ss(), t, acc).outputs
    return float(np.sqrt(np.mean(np.square(y))))


def settling_time(t: np.ndarray, x: np.ndarray, *, band: float = 0.05) -> float:
    """Time (s, from ``t[0]``) after which ``x`` stays within ``band`` of its final value.

    The band is ``band`` times the largest excursion ``max|x - x_final|``; the final
    value is the mean over the last 5 % of the record. Returns ``inf`` when the record
    ends outside the band (not settled), 0 when it never leaves it.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 10, 10001)
    >>> round(settling_time(t, np.exp(-t)), 2)  # exp(-t) < 0.05 from t = ln 20
    3.0
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    band = check_positive("settling_time band", band)
    n_tail = max(1, int(0.05 * x.size))
    final = float(np.mean(x[-n_tail:]))
    dev = np.abs(x - final)
    peak = float(dev.max())
    if peak == 0.0:
        return 0.0
    outside = np.nonzero(dev > band * peak)[0]
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last >= x.size - n_tail:
        return math.inf
    return float(t[last + 1] - t[0])


def evaluate(
    response: Any, params: QuarterCarParams | None = None, *, settle_band: float = SETTLE_BAND
) -> pd.Series:
    """Metrics of a response from :func:`~suspension_ctrl.simulate.simulate`.

    Parameters
    ----------
    response : control.TimeResponseData
        Needs outputs ``x1, body_acc, susp_travel, tyre_force`` and ``u``.
    params : QuarterCarParams, optional
        Plant truth for the static tyre load ``(ms + mu) g``; default: read ``ms, mu, g``
        from ``response.params``.
    settle_band : float
        Relative band of :func:`settling_time`.

    Returns
    -------
    pandas.Series
        Indexed by the names of :data:`METRIC_UNITS` (SI units given there).
        ``lift_off_time`` is the time the contact force is negative: there the tyre
        would leave the road, which the model of eq. (2) does not capture.
        ``time_in_flight`` is the time the contact force is zero or less (with the
        unilateral tyre, :attr:`~suspension_ctrl.params.QuarterCarParams.unilateral_tyre`,
        the time the wheel is off the road); ``stop_impacts`` counts the samples where
        contact with a bump or rebound stop begins and ``peak_stop_force`` is the stops'
        largest force (N, :func:`~suspension_ctrl.equations.stop_force`).
        ``settling_time_x1`` is ``inf`` when ``x1`` has not settled: it is still outside
        its band (:data:`SETTLE_BAND` of its largest excursion about the final value) in
        the last 5 % of the horizon; a longer ``T`` may settle it.

    Examples
    --------
    >>> from suspension_ctrl import roads, passive_loop, simulate
    >>> m = evaluate(simulate(passive_loop(), roads.two_bump(), T=2.0))
    >>> bool(m["peak_x1"] > 0.02)
    True
    """
    if not hasattr(response, "output_labels") or not hasattr(response, "time"):
        raise ParameterTypeError(
            f"response must be a control.TimeResponseData from simulate(); received "
            f"{type(response).__name__}."
        )
    if params is None:
        p = getattr(response, "params", None) or {}
        try:
            static = (float(p["ms"]) + float(p["mu"])) * float(p["g"])
        except KeyError:
            raise ParameterError(
                "evaluate() needs the plant's ms, mu and g; the response carries no such "
                "params. Pass params=QuarterCarParams(...)."
            ) from None
        # the end stops (a response without them ran today's plant: no stops)
        stops = (
            float(p.get("travel_max", math.inf)),
            float(p.get("k_stop", 0.0)),
            float(p.get("k3_stop", 0.0)),
        )
    elif isinstance(params, QuarterCarParams):
        static = (params.ms + params.mu) * params.g
        stops = (float(params.travel_max), float(params.k_stop), float(params.k3_stop))
    else:
        raise ParameterTypeError(
            f"params must be a QuarterCarParams; received {type(params).__name__}."
        )
    t = np.asarray(response.time, dtype=float)
    x1 = _signal(response, "x1")
    acc = _signal(response, "body_acc")
    travel = _signal(response, "susp_travel")
    load = _signal(response, "tyre_force") / static
    u = _signal(response, "u")
    for name, sig in (("x1", x1), ("body_acc", acc), ("u", u)):
        if not np.all(np.isfinite(sig)):
            raise SignalError(f"output {name} has NaN/inf samples: the simulation diverged.")
    if t.size < 2 or not np.allclose(np.diff(t), t[1] - t[0], rtol=1e-6):
        raise SignalError(
            "evaluate() needs a uniform time grid (simulate() gives one); "
            "resample the response first."
        )
    dt = float(t[1] - t[0])
    out = np.empty(len(METRICS))
    # the batch kernel's reducer, run over the samples: the metrics are defined once
    c_x1, c_acc, c_travel, c_tyre, c_u = (
        np.ascontiguousarray(v, dtype=float) for v in (x1, acc, travel, load * static, u)
    )
    Ad, Bd, Cd, Dd = wk_discrete(dt)
    # the stops' force from the travel, by the plant's own equation
    c_stop = np.array([eq.stop_force(float(d), *stops) for d in c_travel])
    _reduce(
        c_x1,
        c_acc,
        c_travel,
        c_tyre,
        c_u,
        static,
        dt,
        float(settle_band),
        Ad,
        Bd,
        Cd,
        Dd,
        c_stop,
        out,
    )
    return pd.Series(dict(zip(METRICS, out.tolist(), strict=True)))


# ---- the reducer: one definition, streamed by the batch kernel and run by evaluate() -------
_M = {k: i for i, k in enumerate(METRICS)}
_M_PEAK_X1, _M_RMS_X1, _M_PEAK_ACC, _M_RMS_ACC = (
    _M[k] for k in ("peak_x1", "rms_x1", "peak_body_acc", "rms_body_acc")
)
_M_WK, _M_PEAK_TR, _M_RMS_TR = _M["wk_rms_body_acc"], _M["peak_susp_travel"], _M["rms_susp_travel"]
_M_RMS_LD, _M_PEAK_LD, _M_LIFT = (
    _M[k] for k in ("rms_tyre_load_ratio", "peak_tyre_load_ratio", "lift_off_time")
)
_M_PEAK_U, _M_RMS_U, _M_SETTLE = _M["peak_u"], _M["rms_u"], _M["settling_time_x1"]
_M_FLIGHT, _M_IMPACTS, _M_PEAK_STOP = (
    _M[k] for k in ("time_in_flight", "stop_impacts", "peak_stop_force")
)
#: The contact metrics' running sums (flight samples, stop onsets, peak stop force, in
#: contact with a stop at the last sample), after the others.
_S_FLIGHT, _S_IMPACTS, _S_PEAK_STOP, _S_ON_STOP = 12, 13, 14, 15
#: Running sums the reducer keeps (see :func:`record_lanes`).
N_SUMS = 16


#: Order of the discrete Wk filter of :func:`wk_discrete` (four 2x2 modal blocks); a
#: compile-time constant so the batch kernel's lane loops unroll it.
WK_ORDER = 8


@register_jitable
def record_lanes(
    S: np.ndarray,
    wk: np.ndarray,
    x1s: np.ndarray,
    k: int,
    y1: np.ndarray,
    acc: np.ndarray,
    travel: np.ndarray,
    tyre: np.ndarray,
    u: np.ndarray,
    static: np.ndarray,
    Ad: np.ndarray,
    Bd: np.ndarray,
    Cd: np.ndarray,
    Dd: np.ndarray,
    stop: np.ndarray,
) -> None:  # pragma: no cover  (compiled)
    """Fold output sample ``k`` of a block of designs into their running sums.

    The one definition of the reducer of :func:`evaluate`: the batch kernel runs it on
    blocks of designs (lanes), :func:`evaluate` and the hardware path on one (``S`` of
    shape ``(N_SUMS, 1)``). The sums are loops over the lanes, which the compiler
    vectorises.

    Parameters
    ----------
    S : numpy.ndarray
        (:data:`N_SUMS`, lanes) running sums: peak/sum-of-squares of x1 and body_acc, Wk
        sum of squares, peak travel, peak/sum of squares of the tyre-load ratio, lift-off
        count, peak/sum of squares of u, sum of squares of travel.
    wk : numpy.ndarray
        (:data:`WK_ORDER`, lanes) state of the discrete Wk filter (:func:`wk_discrete`).
    x1s : numpy.ndarray
        (samples, lanes) record of x1 for the settling time.
    k : int
        Sample index.
    y1, acc, travel, tyre, u : numpy.ndarray
        Per lane: x1 (m), body acceleration (m/s^2), travel (m), dynamic tyre force (N),
        force (N).
    static : numpy.ndarray
        Per lane: static tyre load, N.
    Ad, Bd, Cd, Dd : numpy.ndarray
        The discrete Wk filter.
    stop : numpy.ndarray
        Per lane: the end stops' force, N (:func:`~suspension_ctrl.equations.stop_force`).
        The contact sums: samples with no tyre contact force (``tyre + static <= 0``), the
        onsets of stop contact (a sample with ``stop != 0`` after one without), the peak
        ``|stop|``.

    Examples
    --------
    >>> import numpy as np
    >>> S, x1s, wk = np.zeros((N_SUMS, 2)), np.empty((1, 2)), np.zeros((WK_ORDER, 2))
    >>> one = np.ones(2)
    >>> record_lanes(S, wk, x1s, 0, np.array([0.0, 0.01]), one, 0 * one, 100 * one,
    ...              np.array([1.0, 5.0]), 3000 * one, *wk_discrete(1e-3), 0 * one)
    >>> S[0].tolist(), S[9].tolist()
    ([0.0, 0.01], [1.0, 5.0])
    """
    w = y1.shape[0]
    # a few sums per loop: more stores in one loop make the compiler's aliasing checks
    # give up on vectorising it (measured)
    for q in range(w):
        x1s[k, q] = y1[q]
        S[0, q] = max(S[0, q], abs(y1[q]))
        S[1, q] += y1[q] * y1[q]
    for q in range(w):
        S[2, q] = max(S[2, q], abs(acc[q]))
        S[3, q] += acc[q] * acc[q]
        S[5, q] = max(S[5, q], abs(travel[q]))
        S[11, q] += travel[q] * travel[q]
    for q in range(w):
        load = tyre[q] / static[q]
        S[6, q] = max(S[6, q], abs(load))
        S[7, q] += load * load
        S[8, q] += 1.0 if load < -1.0 else 0.0  # lift-off
    for q in range(w):
        S[9, q] = max(S[9, q], abs(u[q]))
        S[10, q] += u[q] * u[q]
    for q in range(w):
        S[_S_FLIGHT, q] += 1.0 if tyre[q] + static[q] <= 0.0 else 0.0  # no contact force
        on = 1.0 if stop[q] != 0.0 else 0.0
        S[_S_IMPACTS, q] += on * (1.0 - S[_S_ON_STOP, q])  # an onset of stop contact
        S[_S_ON_STOP, q] = on
        S[_S_PEAK_STOP, q] = max(S[_S_PEAK_STOP, q], abs(stop[q]))
    # ISO 2631 Wk (first-order hold on the output grid) in real modal form: 2x2 blocks,
    # one per second-order factor
    for q in range(w):
        y = Dd[0, 0] * acc[q]
        for j in range(WK_ORDER):
            y += Cd[0, j] * wk[j, q]
        S[4, q] += y * y
    for j in range(0, WK_ORDER, 2):
        for q in range(w):
            w0, w1 = wk[j, q], wk[j + 1, q]
            wk[j, q] = Ad[j, j] * w0 + Ad[j, j + 1] * w1 + Bd[j, 0] * acc[q]
            wk[j + 1, q] = Ad[j + 1, j] * w0 + Ad[j + 1, j + 1] * w1 + Bd[j + 1, 0] * acc[q]


@register_jitable
def finish_metrics(
    S: np.ndarray, x1s: np.ndarray, nout: int, dt: float, band: float, out: np.ndarray
) -> None:  # pragma: no cover  (compiled)
    """Write the metrics of :data:`METRICS` from the running sums into ``out``.

    Parameters
    ----------
    S : numpy.ndarray
        Running sums of one design (a column of :func:`record_lanes`' ``S``).
    x1s : numpy.ndarray
        Record of x1 (a column of its ``x1s``).
    nout : int
        Number of samples.
    dt : float
        Sampling interval, s.
    band : float
        Relative band of the settling time (:data:`SETTLE_BAND`).
    out : numpy.ndarray
        The metrics, in the order of :data:`METRICS`.

    Examples
    --------
    >>> import numpy as np
    >>> S, x1s, wk = np.zeros((N_SUMS, 1)), np.zeros((4, 1)), np.zeros((WK_ORDER, 1))
    >>> zero, out = np.zeros(1), np.empty(len(METRICS))
    >>> for k in range(4):
    ...     record_lanes(S, wk, x1s, k, zero, zero, zero, zero, zero + 2.0, zero + 3000.0,
    ...                  *wk_discrete(1e-3), zero)
    >>> finish_metrics(S[:, 0], x1s[:, 0], 4, 1e-3, SETTLE_BAND, out)
    >>> float(out[list(METRICS).index("rms_u")])
    2.0
    """
    nf = float(nout)
    # settling time as metrics.settling_time: band 5 % of the excursion about the mean
    # of the last 5 % of samples; inf when the record ends outside the band
    ntail = max(1, int(0.05 * nout))
    fin = 0.0
    for q in range(nout - ntail, nout):
        fin += x1s[q]
    fin /= ntail
    dev_pk = 0.0
    for q in range(nout):
        dev_pk = max(dev_pk, abs(x1s[q] - fin))
    settle = 0.0
    if dev_pk > 0.0:
        last = -1
        for q in range(nout):
            if abs(x1s[q] - fin) > band * dev_pk:
                last = q
        if last >= nout - ntail:
            settle = np.inf
        elif last >= 0:
            settle = (last + 1) * dt
    out[_M_PEAK_X1] = S[0]
    out[_M_RMS_X1] = math.sqrt(S[1] / nf)
    out[_M_PEAK_ACC] = S[2]
    out[_M_RMS_ACC] = math.sqrt(S[3] / nf)
    out[_M_WK] = math.sqrt(S[4] / nf)
    out[_M_PEAK_TR] = S[5]
    out[_M_RMS_TR] = math.sqrt(S[11] / nf)
    out[_M_RMS_LD] = math.sqrt(S[7] / nf)
    out[_M_PEAK_LD] = S[6]
    out[_M_LIFT] = S[8] * dt
    out[_M_PEAK_U] = S[9]
    out[_M_RMS_U] = math.sqrt(S[10] / nf)
    out[_M_SETTLE] = settle
    out[_M_FLIGHT] = S[_S_FLIGHT] * dt
    out[_M_IMPACTS] = S[_S_IMPACTS]
    out[_M_PEAK_STOP] = S[_S_PEAK_STOP]


@numba.njit(cache=True, error_model="numpy")
def _reduce(
    x1: np.ndarray,
    acc: np.ndarray,
    travel: np.ndarray,
    tyre: np.ndarray,
    u: np.ndarray,
    static: float,
    dt: float,
    band: float,
    Ad: np.ndarray,
    Bd: np.ndarray,
    Cd: np.ndarray,
    Dd: np.ndarray,
    stop: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover  (compiled)
    S = np.zeros((N_SUMS, 1))
    wk = np.zeros((WK_ORDER, 1))
    x1s = np.empty((x1.size, 1))
    st = np.full(1, static)
    for k in range(x1.size):
        record_lanes(
            S,
            wk,
            x1s,
            k,
            x1[k : k + 1],
            acc[k : k + 1],
            travel[k : k + 1],
            tyre[k : k + 1],
            u[k : k + 1],
            st,
            Ad,
            Bd,
            Cd,
            Dd,
            stop[k : k + 1],
        )
    finish_metrics(S[:, 0], x1s[:, 0], x1.size, dt, band, out)


@functools.lru_cache(maxsize=8)
def wk_discrete(dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Wk sampled with first-order hold (as control.forced_response filters) at ``dt`` (s),
    in real modal form: four 2x2 blocks, a quarter of the dense 8x8 update.

    Examples
    --------
    >>> [m.shape for m in wk_discrete(1e-3)]
    [(8, 8), (8, 1), (1, 8), (1, 1)]
    """
    dt = check_positive("Wk sampling interval dt", dt, unit="s")
    if dt > WK_MAX_DT:
        raise ParameterError(
            f"dt = {dt:g} s is too coarse for the Wk filter (band to "
            f"{WK_PARAMETERS['f2']:g} Hz); the largest usable dt is "
            f"{WK_MAX_DT:g} s. Sample the response at dt <= {WK_MAX_DT:g} s."
        )
    wk = ct.sample_system(iso2631_wk_ss(), dt, method="foh")
    w, v = np.linalg.eig(wk.A)
    order = np.argsort(-np.abs(w.imag) - 1e-9 * np.arange(w.size))  # keep pairs adjacent
    w, v = w[order], v[:, order]
    wr, vr = cdf2rdf(w, v)
    Tinv = np.linalg.inv(vr)
    A, B, C = Tinv @ wk.A @ vr, Tinv @ wk.B, wk.C @ vr
    off = A.copy()
    for q in range(0, A.shape[0], 2):
        off[q : q + 2, q : q + 2] = 0.0
    if A.shape[0] != WK_ORDER or np.max(np.abs(off)) > 1e-9 * np.max(np.abs(A)):
        raise RuntimeError(
            "Wk's discrete poles are not four complex pairs; the kernel's "
            "2x2-block update does not apply."
        )  # pragma: no cover
    return (
        np.ascontiguousarray(A),
        np.ascontiguousarray(B),
        np.ascontiguousarray(C),
        np.ascontiguousarray(np.asarray(wk.D)),
    )
