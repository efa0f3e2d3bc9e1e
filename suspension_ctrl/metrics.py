"""Ride, handling and effort metrics of a simulated response.

Comfort uses the ISO 2631-1:1997 frequency weighting ``Wk`` (vertical
whole-body vibration), built as a python-control transfer function.
"""

from __future__ import annotations

import math
from typing import Any

import control as ct
import numpy as np
import pandas as pd

from ._validation import ParameterError, ParameterTypeError, SignalError, check_positive
from .params import QuarterCarParams

__all__ = [
    "WK_PARAMETERS",
    "METRICS",
    "METRIC_UNITS",
    "SETTLE_BAND",
    "iso2631_wk",
    "iso2631_wk_ss",
    "weighted_rms",
    "settling_time",
    "evaluate",
]

#: ISO 2631-1:1997 Table 3 parameters of the Wk weighting (frequencies in Hz).
WK_PARAMETERS: dict[str, float] = {
    "f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
    "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91,
}

#: Every metric, once: name -> (unit, label). :func:`evaluate` computes them from a
#: response and the batch engine streams them in the same order; plots label axes from it.
METRICS: dict[str, tuple[str, str]] = {
    "peak_x1": ("m", "peak $|x_1|$"), "rms_x1": ("m", "RMS $x_1$"),
    "peak_body_acc": ("m/s$^2$", "peak body acc."), "rms_body_acc": ("m/s$^2$", "RMS body acc."),
    "wk_rms_body_acc": ("m/s$^2$", "Wk-weighted RMS body acc."),
    "peak_susp_travel": ("m", "peak suspension travel"),
    "rms_susp_travel": ("m", "RMS suspension travel"),
    "rms_tyre_load_ratio": ("1", "RMS dynamic tyre load / static"),
    "peak_tyre_load_ratio": ("1", "peak dynamic tyre load / static"),
    "lift_off_time": ("s", "tyre lift-off time"),
    "peak_u": ("N", "peak $|u|$"), "rms_u": ("N", "RMS $u$"),
    "settling_time_x1": ("s", "settling time of $x_1$"),
}

#: Unit of each metric returned by :func:`evaluate` (plain text).
METRIC_UNITS: dict[str, str] = {k: u.replace("$^2$", "^2") for k, (u, _) in METRICS.items()}

#: Relative band of the settling time (of the excursion about the final value).
SETTLE_BAND = 0.05


def _wk_factors() -> list[ct.TransferFunction]:
    p = WK_PARAMETERS
    s = ct.tf("s")
    w = {k: 2 * math.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
    q1 = 1 / math.sqrt(2)
    high = s**2 / (s**2 + w["f1"] / q1 * s + w["f1"] ** 2)              # band limit, high pass
    low = w["f2"] ** 2 / (s**2 + w["f2"] / q1 * s + w["f2"] ** 2)       # band limit, low pass
    trans = (1 + s / w["f3"]) / (1 + s / (p["Q4"] * w["f4"]) + (s / w["f4"]) ** 2)  # a-v
    step = (s**2 + w["f5"] / p["Q5"] * s + w["f5"] ** 2) / (
        s**2 + w["f6"] / p["Q6"] * s + w["f6"] ** 2)                    # upward step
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
        raise SignalError(f"weighted_rms needs 1-D t and acc of one shape; received "
                          f"{t.shape} and {acc.shape}.")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=1e-12):
        raise SignalError("weighted_rms needs uniformly spaced t; resample the response "
                          "(simulate() returns a uniform grid).")
    if not np.all(np.isfinite(acc)):
        raise SignalError("weighted_rms received NaN/inf accelerations; the simulation "
                          "diverged.")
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


def evaluate(response: Any, params: QuarterCarParams | None = None, *,
             settle_band: float = SETTLE_BAND) -> pd.Series:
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
    elif isinstance(params, QuarterCarParams):
        static = (params.ms + params.mu) * params.g
    else:
        raise ParameterTypeError(f"params must be a QuarterCarParams; received "
                                 f"{type(params).__name__}.")
    t = np.asarray(response.time, dtype=float)
    x1 = _signal(response, "x1")
    acc = _signal(response, "body_acc")
    travel = _signal(response, "susp_travel")
    load = _signal(response, "tyre_force") / static
    u = _signal(response, "u")
    for name, sig in (("x1", x1), ("body_acc", acc), ("u", u)):
        if not np.all(np.isfinite(sig)):
            raise SignalError(f"output {name} has NaN/inf samples: the simulation diverged.")
    return pd.Series({
        "peak_x1": float(np.max(np.abs(x1))),
        "rms_x1": float(np.sqrt(np.mean(x1**2))),
        "peak_body_acc": float(np.max(np.abs(acc))),
        "rms_body_acc": float(np.sqrt(np.mean(acc**2))),
        "wk_rms_body_acc": weighted_rms(t, acc),
        "peak_susp_travel": float(np.max(np.abs(travel))),
        "rms_susp_travel": float(np.sqrt(np.mean(travel**2))),
        "rms_tyre_load_ratio": float(np.sqrt(np.mean(load**2))),
        "peak_tyre_load_ratio": float(np.max(np.abs(load))),
        # contact force below zero: the real tyre would leave the road, which the
        # linear tyre model of eq. (2) does not capture (the result is then optimistic)
        "lift_off_time": float(np.sum(load < -1.0) * (t[1] - t[0])) if t.size > 1 else 0.0,
        "peak_u": float(np.max(np.abs(u))),
        "rms_u": float(np.sqrt(np.mean(u**2))),
        "settling_time_x1": settling_time(t, x1, band=settle_band),
    })
