"""Quarter-car parameters, validated on construction, and named presets.

All quantities are SI: kg, N/m, N/m^3, N s/m, m/s^2.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar, overload

import numpy as np
from scipy.optimize import brentq

from . import equations as eq
from ._validation import (
    ParameterError,
    ParameterTypeError,
    check_in_range,
    check_nonnegative,
    check_positive,
    check_real,
)
from .components import Param, declare

_D = TypeVar("_D")

__all__ = [
    "CONTACT_PARAMS",
    "STOP_TRAVEL",
    "realistic",
    "DamperVariation",
    "QuarterCarParams",
    "PRESETS",
    "preset",
    "lin_kanellakopoulos",
    "matlab_robust_toolbox",
]


#: The realistic preset's stop travel, m: the bump and rebound stops engage at
#: ``|x1 - x3| = 0.08`` (see :func:`realistic` for the reasoning).
STOP_TRAVEL = 0.08

#: The plant's contact options, declared once (unit, bounds, default): the unilateral tyre
#: and the bump and rebound stops of :func:`~suspension_ctrl.equations.plant_rhs`. The
#: defaults are today's model (eq. 2): a tyre that also pulls and no stops
#: (``travel_max = inf``); :func:`realistic` switches both on. ``k_stop`` and
#: ``k3_stop`` default to the realistic preset's elastomer stop, read only with a finite
#: ``travel_max``.
CONTACT_PARAMS: dict[str, Param] = declare(
    Param(
        "unilateral_tyre",
        "-",
        0.0,
        lo=0.0,
        hi=1.0,
        doc="tyre contact law: 1 the tyre only pushes (lift-off), 0 eq. (2)'s linear tyre",
    ),
    Param(
        "travel_max",
        "m",
        math.inf,
        lo=0.0,
        lo_open=True,
        allow_inf=True,
        doc="travel |x1 - x3| where the bump and rebound stops engage (inf: no stops)",
    ),
    Param(
        "k_stop",
        "N/m",
        5.0e4,
        lo=0.0,
        doc="stops' linear stiffness at contact",
    ),
    Param(
        "k3_stop",
        "N/m^3",
        3.75e8,
        lo=0.0,
        doc="stops' cubic (progressive) stiffness",
    ),
)


@dataclass(frozen=True)
class DamperVariation:
    """Time-varying damper coefficient ``cs(t) = c0 (1 + amplitude sin(2 pi freq t + phase))``.

    A callable object rather than a lambda so that the batch engine can read its
    coefficients and so that it prints, compares and pickles.

    Parameters
    ----------
    c0 : float
        Mean damping coefficient, N s/m (> 0).
    amplitude : float
        Relative amplitude of the variation, dimensionless, in [0, 1) so that
        ``cs(t)`` stays positive.
    freq : float
        Frequency of the variation, Hz (>= 0).
    phase : float
        Phase at t = 0, rad.

    Examples
    --------
    >>> cs = DamperVariation(1000.0, 0.15, 0.5)
    >>> float(cs(0.0))
    1000.0
    >>> round(float(cs(0.5)), 6)  # quarter period of 0.5 Hz: the peak
    1150.0
    """

    c0: float
    amplitude: float = 0.0
    freq: float = 0.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        check_positive("DamperVariation.c0", self.c0, unit="N s/m")
        check_in_range(
            "DamperVariation.amplitude",
            self.amplitude,
            0.0,
            1.0,
            hi_open=True,
            fix="An amplitude of 1 or more makes cs(t) negative; pass a value in [0, 1).",
        )
        check_nonnegative("DamperVariation.freq", self.freq, unit="Hz")
        check_real("DamperVariation.phase", self.phase, unit="rad")

    @overload
    def __call__(self, t: float) -> float: ...
    @overload
    def __call__(self, t: np.ndarray) -> np.ndarray: ...

    def __call__(self, t: float | np.ndarray) -> float | np.ndarray:
        """``cs(t)``, N s/m, at the time(s) ``t`` in s: a float for a float, else an array."""
        w = np.sin(2.0 * np.pi * self.freq * np.asarray(t, dtype=np.float64) + self.phase)
        cs = self.c0 * (1.0 + self.amplitude * w)
        return float(cs) if cs.ndim == 0 else cs

    @property
    def coefficients(self) -> tuple[float, float, float, float]:
        """``(c0, amplitude, freq, phase)`` as floats, for compiled kernels."""
        return (float(self.c0), float(self.amplitude), float(self.freq), float(self.phase))


def _replace_fields(obj: _D, changes: dict[str, Any]) -> _D:
    # dataclasses.replace with the unknown names refused by name (its own TypeError names
    # one, not the fields there are): QuarterCarParams' and the cars' (vehicle_params)
    # (typed Any: mypy's DataclassInstance lives in _typeshed, a stub-only module)
    dc: Any = obj
    names = [f.name for f in dataclasses.fields(dc)]
    unknown = set(changes) - set(names)
    if unknown:
        raise ParameterError(
            f"unknown {type(obj).__name__} field(s) {sorted(unknown)}; expected some of {names}."
        )
    return dataclasses.replace(dc, **changes)  # type: ignore[no-any-return]


@dataclass(frozen=True)
class QuarterCarParams:
    """Physical parameters of the quarter car of the paper, eqs. (1)-(2).

    Parameters
    ----------
    ms : float
        Sprung mass, kg (> 0).
    mu : float
        Unsprung mass, kg (> 0).
    k1s : float
        Linear suspension stiffness, N/m (> 0).
    k2s : float
        Cubic suspension stiffness, N/m^3 (>= 0); spring force
        ``k1s d + k2s d^3`` for deflection ``d = xs - xu``.
    cs : float or callable
        Suspension damping, N s/m. A float (> 0) or a callable ``cs(t)`` of
        time in s returning N s/m, such as :class:`DamperVariation`.
    kt : float
        Tyre stiffness, N/m (> 0).
    ct : float
        Tyre damping, N s/m (>= 0).
    g : float
        Gravitational acceleration, m/s^2 (> 0). Named ``g_r`` in the paper.
    unilateral_tyre : bool
        The tyre only pushes: its contact force ``max(0, kt (z - xu) + ct (z' - xu')
        + (ms + mu) g)`` is zero while the wheel is off the road (lift-off, flight,
        landing). Default False: eq. (2)'s tyre, which also pulls.
    travel_max : float
        Travel ``|x1 - x3|``, m, past which the bump and rebound stops act (> 0; default
        ``inf``: no stops).
    k_stop, k3_stop : float
        The stops' progressive spring ``k_stop e + k3_stop e^3`` on the excess travel
        ``e``, N/m and N/m^3 (>= 0); see :data:`CONTACT_PARAMS`.

    Raises
    ------
    ParameterError
        A value is out of range or not finite (the message names the field).
    ParameterTypeError
        A value has the wrong type.

    Examples
    --------
    >>> p = QuarterCarParams(ms=300.0, mu=60.0, k1s=16000.0, cs=1000.0, kt=190000.0)
    >>> round(p.delta0, 5)
    -0.18394
    >>> round(p.x_ur, 6)
    -0.018587
    """

    ms: float = 290.0
    mu: float = 59.0
    k1s: float = 16812.0
    k2s: float = 0.0
    cs: float | Callable[[float], float] = 1000.0
    kt: float = 190000.0
    ct: float = 0.0
    g: float = 9.81
    unilateral_tyre: bool = False
    travel_max: float = math.inf
    k_stop: float = CONTACT_PARAMS["k_stop"].default
    k3_stop: float = CONTACT_PARAMS["k3_stop"].default
    name: str = field(default="custom", compare=False)

    def __post_init__(self) -> None:
        for fld, unit in (
            ("ms", "kg"),
            ("mu", "kg"),
            ("k1s", "N/m"),
            ("kt", "N/m"),
            ("g", "m/s^2"),
        ):
            object.__setattr__(
                self, fld, check_positive(f"QuarterCarParams.{fld}", getattr(self, fld), unit=unit)
            )
        for fld, unit in (("k2s", "N/m^3"), ("ct", "N s/m")):
            object.__setattr__(
                self,
                fld,
                check_nonnegative(f"QuarterCarParams.{fld}", getattr(self, fld), unit=unit),
            )
        lift: Any = self.unilateral_tyre  # typed bool, but a caller may pass anything
        if not isinstance(lift, (bool, np.bool_)) and lift not in (0, 1):
            raise ParameterTypeError(
                f"QuarterCarParams.unilateral_tyre must be a bool; received "
                f"{lift!r}. Pass True (the tyre only pushes) or False "
                "(eq. (2)'s tyre)."
            )
        object.__setattr__(self, "unilateral_tyre", bool(lift))
        for fld in ("travel_max", "k_stop", "k3_stop"):
            object.__setattr__(
                self,
                fld,
                CONTACT_PARAMS[fld].check(getattr(self, fld), "QuarterCarParams."),
            )
        if callable(self.cs):
            c = self.cs(0.0)
            try:
                c = float(c)
            except (TypeError, ValueError):
                raise ParameterTypeError(
                    f"QuarterCarParams.cs(t) must return a float in N s/m; cs(0) returned "
                    f"{c!r}. Make the callable return a scalar."
                ) from None
            if not (math.isfinite(c) and c > 0):
                raise ParameterError(
                    f"QuarterCarParams.cs(t) must be finite and > 0 (in N s/m); cs(0) = {c!r}. "
                    "Fix the callable, e.g. use DamperVariation with amplitude < 1."
                )
        else:
            object.__setattr__(
                self, "cs", check_positive("QuarterCarParams.cs", self.cs, unit="N s/m")
            )
        # the static equilibrium of eqs. (3)-(4) must exist in floating point
        weight = (self.ms + self.mu) * self.g
        if not math.isfinite(weight):
            raise ParameterError(
                f"QuarterCarParams: the static weight (ms + mu) g = ({self.ms:g} + {self.mu:g})"
                f" x {self.g:g} overflows; received ms={self.ms:g} kg, mu={self.mu:g} kg, "
                f"g={self.g:g} m/s^2. Pass masses and gravity of a vehicle."
            )

    # ---- derived quantities -------------------------------------------------------------
    @property
    def x_ur(self) -> float:
        """Static tyre deflection, m, eq. (3): ``-(mu + ms) g / kt``."""
        return float(eq.tyre_static_deflection(self.ms, self.mu, self.kt, self.g))

    @property
    def delta0(self) -> float:
        """Static spring deflection, m: the negative root of ``k1s d + k2s d^3 = -ms g``."""
        w = self.ms * self.g
        if self.k2s == 0.0:
            return -w / self.k1s
        # k1s d + k2s d^3 is increasing and each term alone is at most w at the root, so the
        # root lies in [-min(w/k1s, (w/k2s)^(1/3)), 0]: a bracket whose cube cannot overflow
        # (widened by 1e-6 so that rounding cannot put the root on its edge)
        lo = -min(w / self.k1s, (w / self.k2s) ** (1.0 / 3.0)) * (1.0 + 1e-6)

        def f(d: float) -> float:
            return float(eq.spring_force(d, self.k1s, self.k2s)) + w

        if f(lo) >= 0.0:  # the bracket underflowed to the root itself (a weight near 0)
            return lo
        # the tolerance is relative to the bracket: a stiff spring's root may be << 1e-15 m
        return float(brentq(f, lo, 0.0, xtol=min(1e-15, -lo * 1e-15), rtol=1e-15, maxiter=400))

    @property
    def x_sr(self) -> float:
        """Reference position of the sprung mass, m, eq. (4): ``x_ur + delta0``."""
        return self.x_ur + self.delta0

    @property
    def contact(self) -> eq.ContactTuple:
        """The contact options ``(unilateral, travel_max, k_stop, k3_stop)`` as floats, in
        the order of :data:`~suspension_ctrl.equations.NO_CONTACT` (the engines' tuple).

        Examples
        --------
        >>> realistic().contact
        (1.0, 0.08, 50000.0, 375000000.0)
        >>> lin_kanellakopoulos().contact[:2] == eq.NO_CONTACT[:2]   # no lift, no stops
        True
        """
        return (
            1.0 if self.unilateral_tyre else 0.0,
            float(self.travel_max),
            float(self.k_stop),
            float(self.k3_stop),
        )

    @property
    def gm(self) -> float:
        """Input gain ``1/ms``, 1/kg, eq. (7); a controller uses it as its nominal ``gm``."""
        return 1.0 / self.ms

    @property
    def damper(self) -> DamperVariation:
        """The damper as a :class:`DamperVariation` (constant ``cs`` has zero amplitude).

        Raises
        ------
        ParameterTypeError
            ``cs`` is a general callable whose coefficients cannot be read.
        """
        if isinstance(self.cs, DamperVariation):
            return self.cs
        if callable(self.cs):
            raise ParameterTypeError(
                f"cs is a general callable ({self.cs!r}); compiled kernels need a float or a "
                "DamperVariation. Express the variation as DamperVariation(c0, amplitude, freq)."
            )
        return DamperVariation(float(self.cs))

    def cs_at(self, t: float) -> float:
        """Damping coefficient at time ``t`` (s), N s/m."""
        return float(self.cs(t)) if callable(self.cs) else float(self.cs)

    def replace(self, **changes: Any) -> QuarterCarParams:
        """Return a copy with some fields changed (validated again).

        Examples
        --------
        >>> lin_kanellakopoulos().replace(ms=348.0).ms
        348.0
        """
        return _replace_fields(self, changes)

    def as_dict(self) -> dict[str, Any]:
        """Plant truth parameters as a python-control ``params`` dict."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "name"}


def lin_kanellakopoulos() -> QuarterCarParams:
    """The default quarter car: Lin & Kanellakopoulos, IEEE Control Syst. Mag. 17(3), 1997.

    ms = 290 kg, mu = 59 kg, k1s = 16812 N/m, mean cs = 1000 N s/m, kt = 190000 N/m come
    from that paper. The present paper gives no numbers for the rest, so we choose:

    * ``k2s = 168120 N/m^3`` (= 10 k1s per m^2): a hardening spring whose cubic term adds
      10 % to the linear force at 0.1 m deflection, typical of progressive coil springs
      with bump-stop onset.
    * ``ct = 70 N s/m``: about 1 % of critical damping of the wheel-hop mode
      (``2 mu sqrt((kt + k1s)/mu)`` = 7.0 kN s/m), the usual order of tyre hysteresis.
    * ``cs(t) = 1000 (1 + 0.15 sin(2 pi 0.5 t))`` N s/m: a +-15 % slow drift, the order of
      a damper's change with oil temperature and of an adaptive damper's command ripple.

    Examples
    --------
    >>> p = lin_kanellakopoulos()
    >>> p.ms, p.mu, p.kt
    (290.0, 59.0, 190000.0)
    """
    return QuarterCarParams(
        ms=290.0,
        mu=59.0,
        k1s=16812.0,
        k2s=60000.0,
        cs=DamperVariation(1000.0, 0.15, 0.5),
        kt=190000.0,
        ct=70.0,
        g=9.81,
        name="lin-kanellakopoulos",
    )


def matlab_robust_toolbox() -> QuarterCarParams:
    """Quarter car of MATLAB Robust Control Toolbox's "Robust Control of an Active Suspension".

    ms = 300 kg, mu = 60 kg, ks = 16000 N/m (linear), bs = 1000 N s/m, kt = 190000 N/m,
    no tyre damping.

    Examples
    --------
    >>> matlab_robust_toolbox().k2s
    0.0
    """
    return QuarterCarParams(
        ms=300.0,
        mu=60.0,
        k1s=16000.0,
        k2s=0.0,
        cs=1000.0,
        kt=190000.0,
        ct=0.0,
        g=9.81,
        name="matlab-robust",
    )


def realistic(params: QuarterCarParams | None = None) -> QuarterCarParams:
    """``params`` (default :func:`lin_kanellakopoulos`) as the car is: a tyre that leaves
    the road and bump and rebound stops at +-80 mm.

    The plant options of :data:`CONTACT_PARAMS`, switched on with stated values:

    * ``unilateral_tyre = True``: the tyre can only push (issue 22's contact force
      ``max(0, kt (z - xu) + ct (z' - xu') + (ms + mu) g)``).
    * ``travel_max = 0.08 m`` (:data:`STOP_TRAVEL`): the stops engage at 80 mm of travel
      either way from the static position. An assumption, not a measured car: passenger
      cars have of the order of 60-100 mm of bump travel from ride height to the jounce
      bumper, and the issue proposes +-80 mm; one value for bump and rebound keeps the
      preset symmetric.
    * ``k_stop = 5e4 N/m``, ``k3_stop = 3.75e8 N/m^3``: an elastomer (microcellular
      polyurethane) jounce bumper, nearly linear at first contact and then progressive
      (its rate "ramps up" past about half compression: Race Comp Engineering, "Bump
      stops 101", 2023; R. Graef, "Micro cellular jounce bumper", H&R Springs). The
      numbers are chosen, not taken from a data sheet: the contact rate is 3 k1s, the
      tangent rate ``k_stop + 3 k3_stop e^2`` is 10 times it at ``e = 20 mm``, where the
      stop carries 4 kN, 1.2 times the static corner load (3.4 kN).

    Parameters
    ----------
    params : QuarterCarParams, optional
        The car (default :func:`lin_kanellakopoulos`).

    Examples
    --------
    >>> p = realistic()
    >>> p.unilateral_tyre, p.travel_max, p.name
    (True, 0.08, 'lin-kanellakopoulos-realistic')
    >>> round(float(eq.stop_force(-0.10, p.travel_max, p.k_stop, p.k3_stop)), 6)
    -4000.0
    """
    base = lin_kanellakopoulos() if params is None else params
    if not isinstance(base, QuarterCarParams):
        raise ParameterTypeError(
            f"realistic(params) needs a QuarterCarParams; received {type(base).__name__}. "
            "Pass a preset, e.g. realistic(preset('matlab-robust'))."
        )
    return dataclasses.replace(
        base,
        unilateral_tyre=True,
        travel_max=STOP_TRAVEL,
        k_stop=CONTACT_PARAMS["k_stop"].default,
        k3_stop=CONTACT_PARAMS["k3_stop"].default,
        name=f"{base.name}-realistic",
    )


PRESETS: dict[str, Callable[[], QuarterCarParams]] = {
    "lin-kanellakopoulos": lin_kanellakopoulos,
    "matlab-robust": matlab_robust_toolbox,
    "lin-kanellakopoulos-realistic": realistic,
}


def preset(name: str = "lin-kanellakopoulos") -> QuarterCarParams:
    """Return a named preset.

    Parameters
    ----------
    name : str
        One of ``PRESETS``: ``"lin-kanellakopoulos"`` (default) or ``"matlab-robust"``.

    Examples
    --------
    >>> preset("matlab-robust").ms
    300.0
    """
    try:
        return PRESETS[name]()
    except (KeyError, TypeError):
        raise ParameterError(
            f"unknown preset {name!r}; expected one of {sorted(PRESETS)}."
        ) from None
