"""Half-car and full-car parameters, validated on construction, and cited presets.

A corner of either car is the quarter car's corner: an :class:`Axle` holds a
:class:`~suspension_ctrl.params.QuarterCarParams` without its sprung mass (the wheel, the
spring with its cubic term, the damper with the drifting ``cs(t)`` option, the tyre with
the unilateral option, the end stops). The body carries the sprung mass; each corner's
static load is its share of the body's weight (``M b/(a + b)`` on the front axle of the
half car), so :meth:`HalfCarParams.corner` is the quarter car the corner would be if the
body were cut there: its static deflections are the quarter car's
(:attr:`~suspension_ctrl.params.QuarterCarParams.delta0`, ``x_ur``), and with the
decoupling conditions (:meth:`HalfCarParams.decoupled`) the cars are those quarter cars.

Geometry in ISO 8855 axes (x forward, y left, z up), the CG on the centre line: the front
axle at ``x = a``, the rear at ``x = -b``, the wheels at ``y = +-track/2``. All quantities
are SI: kg, kg m^2, m, N/m, N/m^3, N s/m, m/s^2.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar, Self, TypeVar

from . import equations as eq
from ._validation import ParameterError, ParameterTypeError
from .components import Param, declare
from .params import CONTACT_PARAMS, DamperVariation, QuarterCarParams, _replace_fields

_CarT = TypeVar("_CarT", bound="HalfCarParams | FullCarParams")

__all__ = [
    "VEHICLE_PARAMS",
    "Axle",
    "HalfCarParams",
    "FullCarParams",
    "mathworks_half_car",
    "mathworks_full_car",
    "HALF_CAR_PRESETS",
    "FULL_CAR_PRESETS",
]

#: The body's parameters of the half and the full car, declared once (unit, bounds,
#: default: the MathWorks preset's, :func:`mathworks_half_car`).
VEHICLE_PARAMS: dict[str, Param] = declare(
    Param("M", "kg", 1200.0, lo=0.0, lo_open=True, doc="body (sprung) mass"),
    Param("I_pitch", "kg m^2", 2100.0, lo=0.0, lo_open=True, doc="body's pitch inertia"),
    Param("I_roll", "kg m^2", 1500.0, lo=0.0, lo_open=True, doc="body's roll inertia"),
    Param("a", "m", 0.9, lo=0.0, lo_open=True, doc="distance from the CG to the front axle"),
    Param("b", "m", 1.2, lo=0.0, lo_open=True, doc="distance from the CG to the rear axle"),
    Param("track_f", "m", 1.8, lo=0.0, lo_open=True, doc="front track width"),
    Param("track_r", "m", 1.8, lo=0.0, lo_open=True, doc="rear track width"),
    Param(
        "k_arb_f",
        "N/m",
        0.0,
        lo=0.0,
        doc="front anti-roll bar on the travel difference (roll stiffness k track^2)",
    ),
    Param("k_arb_r", "N/m", 0.0, lo=0.0, doc="rear anti-roll bar on the travel difference"),
    Param("g", "m/s^2", 9.81, lo=0.0, lo_open=True, doc="gravitational acceleration"),
    Param("seat_x", "m", 0.0, doc="seat position ahead of the CG"),
    Param("seat_y", "m", 0.0, doc="seat position left of the CG"),
)


def _check(owner: str, obj: Any, names: tuple[str, ...]) -> None:
    for n in names:
        object.__setattr__(obj, n, VEHICLE_PARAMS[n].check(getattr(obj, n), f"{owner}."))


@dataclass(frozen=True)
class Axle:
    """One axle's corner: the quarter car's corner without its sprung mass.

    The fields are :class:`~suspension_ctrl.params.QuarterCarParams`' and validated by it
    (the one set of rules); for the half car they are the axle's (both wheels lumped:
    twice a wheel's mass and rates), for the full car one wheel's.

    Parameters
    ----------
    mu : float
        Unsprung mass, kg (> 0).
    k1s, k2s : float
        Spring ``k1s d + k2s d^3``: N/m (> 0) and N/m^3 (>= 0).
    cs : float or DamperVariation or callable
        Damper, N s/m (> 0), or ``cs(t)`` (e.g. :class:`DamperVariation`).
    kt, ct : float
        Tyre stiffness, N/m (> 0), and damping, N s/m (>= 0).
    unilateral_tyre : bool
        The tyre only pushes (lift-off).
    travel_max, k_stop, k3_stop : float
        End stops (m, N/m, N/m^3), as :data:`~suspension_ctrl.params.CONTACT_PARAMS`.

    Raises
    ------
    ParameterError, ParameterTypeError
        A field out of range or of the wrong type (the message names the field).

    Examples
    --------
    >>> ax = Axle(mu=40.0, k1s=20000.0, cs=1500.0, kt=180000.0)
    >>> ax.quarter_car(300.0).ms
    300.0
    >>> try:
    ...     Axle(k1s=-1.0)
    ... except ParameterError as exc:
    ...     print(str(exc)[:34])
    Axle: QuarterCarParams.k1s must be
    """

    mu: float = 59.0
    k1s: float = 16812.0
    k2s: float = 0.0
    cs: float | Callable[[float], float] = 1000.0
    kt: float = 190000.0
    ct: float = 0.0
    unilateral_tyre: bool = False
    travel_max: float = math.inf
    k_stop: float = CONTACT_PARAMS["k_stop"].default
    k3_stop: float = CONTACT_PARAMS["k3_stop"].default

    def __post_init__(self) -> None:
        q = self.quarter_car(1.0)  # validates every field by the quarter car's rules
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, getattr(q, f.name))

    def quarter_car(self, ms: float, g: float = 9.81, name: str = "corner") -> QuarterCarParams:
        """The quarter car of this corner under a sprung mass ``ms`` (kg) and gravity ``g``.

        Examples
        --------
        >>> round(Axle().quarter_car(290.0).delta0, 6)
        -0.169218
        """
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(Axle)}
        try:
            return QuarterCarParams(ms=ms, g=g, name=name, **fields)
        except (ParameterError, ParameterTypeError) as exc:
            raise type(exc)(f"Axle: {exc}") from None

    @classmethod
    def from_quarter_car(cls, params: QuarterCarParams, wheels: int = 1) -> Axle:
        """The corner of a quarter car, ``wheels`` of them lumped (masses and rates times it).

        Parameters
        ----------
        params : QuarterCarParams
            The quarter car.
        wheels : int
            1 for a full car's corner, 2 for a half car's axle.

        Examples
        --------
        >>> from suspension_ctrl.params import lin_kanellakopoulos
        >>> Axle.from_quarter_car(lin_kanellakopoulos(), wheels=2).kt
        380000.0
        """
        if not isinstance(params, QuarterCarParams):
            raise ParameterTypeError(
                f"Axle.from_quarter_car needs a QuarterCarParams; received "
                f"{type(params).__name__}. Pass a preset, e.g. lin_kanellakopoulos()."
            )
        if not isinstance(wheels, int) or isinstance(wheels, bool) or wheels < 1:
            raise ParameterError(
                f"Axle.from_quarter_car: wheels must be an int >= 1; received {wheels!r}. "
                "Pass 2 for a half car's axle, 1 for a full car's corner."
            )
        n = float(wheels)
        cs = params.cs
        if isinstance(cs, DamperVariation):
            cs = dataclasses.replace(cs, c0=cs.c0 * n)
        elif callable(cs):
            if wheels != 1:
                raise ParameterTypeError(
                    f"a general cs(t) ({cs!r}) cannot be scaled to {wheels} wheels; "
                    "express it as DamperVariation(c0, amplitude, freq)."
                )
        else:
            cs = float(cs) * n
        return cls(
            mu=params.mu * n,
            k1s=params.k1s * n,
            k2s=params.k2s * n,
            cs=cs,
            kt=params.kt * n,
            ct=params.ct * n,
            unilateral_tyre=params.unilateral_tyre,
            travel_max=params.travel_max,
            k_stop=params.k_stop * n,
            k3_stop=params.k3_stop * n,
        )


def _corner_tuple(q: QuarterCarParams) -> eq.CornerTuple:
    lift, tmax, k_stop, k3_stop = q.contact
    return (q.mu, q.k1s, q.k2s, q.kt, q.ct, q.delta0, q.x_ur, lift, tmax, k_stop, k3_stop)


def _check_axle(owner: str, which: str, axle: Any) -> None:
    if not isinstance(axle, Axle):
        raise ParameterTypeError(
            f"{owner}.{which} must be an Axle; received {type(axle).__name__}. "
            "Build one with Axle(...) or Axle.from_quarter_car(params, wheels)."
        )


class _Car:
    # What the half and the full car share (a mixin of their frozen dataclasses, which
    # declare the fields): validation, wheelbase, corners, replace. _CORNERS maps a
    # corner's name to its axle and the label of its quarter car; _PER_AXLE is how many
    # corners share an axle's static load (1: the half car's lumped axle, 2: two wheels).
    _CORNERS: ClassVar[dict[str, tuple[str, str]]]
    _PER_AXLE: ClassVar[float]
    __dataclass_fields__: ClassVar[dict[str, Any]]  # the subclasses are dataclasses
    M: float
    a: float
    b: float
    g: float
    name: str
    front: Axle
    rear: Axle

    def __post_init__(self) -> None:
        owner = type(self).__name__
        names = [f.name for f in dataclasses.fields(self)]
        _check(owner, self, tuple(n for n in names if n in VEHICLE_PARAMS))
        _check_axle(owner, "front", self.front)
        _check_axle(owner, "rear", self.rear)

    @property
    def wheelbase(self) -> float:
        """``L = a + b``, m."""
        return self.a + self.b

    def corner(self, which: str) -> QuarterCarParams:
        """The quarter car of corner ``which`` (the class's corner names): its axle's
        wheel under its share of the body's weight (``M b/L`` on the front axle, ``M a/L``
        on the rear, kg, shared by the axle's corners).

        Examples
        --------
        >>> round(mathworks_half_car().corner("f").x_ur, 6)
        -0.020749
        >>> round(mathworks_full_car().corner("rr").ms, 3)
        300.0
        """
        if which not in self._CORNERS:
            names = ", ".join(repr(c) for c in self._CORNERS)
            raise ParameterError(f"corner must be one of {names}; received {which!r}.")
        axle, label = self._CORNERS[which]
        L = self.wheelbase
        arm = self.b if axle == "front" else self.a  # the static load's lever
        axle_params: Axle = getattr(self, axle)
        ms = self.M * arm / (self._PER_AXLE * L)
        return axle_params.quarter_car(ms, self.g, f"{self.name}-{label}")

    def corner_tuples(self) -> tuple[eq.CornerTuple, eq.CornerTuple]:
        """The front and rear axle's (first) corner as
        :data:`~suspension_ctrl.equations.CornerTuple` (left and right are alike).

        Examples
        --------
        >>> len(mathworks_half_car().corner_tuples()[0])
        11
        """
        front = next(c for c, (axle, _) in self._CORNERS.items() if axle == "front")
        rear = next(c for c, (axle, _) in self._CORNERS.items() if axle == "rear")
        return _corner_tuple(self.corner(front)), _corner_tuple(self.corner(rear))

    def replace(self, **changes: Any) -> Self:
        """A copy with some fields changed (validated again).

        Examples
        --------
        >>> mathworks_half_car().replace(M=1300.0).M
        1300.0
        >>> mathworks_full_car().replace(k_arb_f=20000.0).k_arb_f
        20000.0
        """
        return _replace_fields(self, changes)


@dataclass(frozen=True)
class HalfCarParams(_Car):
    """The half car (4 DOF: heave, pitch, front and rear wheel).

    Parameters
    ----------
    M : float
        Body mass, kg (> 0).
    I_pitch : float
        Body's pitch inertia about the CG, kg m^2 (> 0).
    a, b : float
        Distances from the CG to the front and the rear axle, m (> 0).
    front, rear : Axle
        The axles (both wheels of an axle lumped).
    g : float
        Gravitational acceleration, m/s^2.
    seat_x : float
        Seat position ahead of the CG, m (the ``seat_acc`` output).
    name : str
        Label.

    Examples
    --------
    >>> p = mathworks_half_car()
    >>> round(p.corner("f").ms, 3), round(p.corner("r").ms, 3)   # M b/L, M a/L
    (685.714, 514.286)
    >>> p.decoupled().I_pitch == p.M * p.a * p.b
    True
    """

    M: float = VEHICLE_PARAMS["M"].default
    I_pitch: float = VEHICLE_PARAMS["I_pitch"].default
    a: float = VEHICLE_PARAMS["a"].default
    b: float = VEHICLE_PARAMS["b"].default
    front: Axle = field(default_factory=Axle)
    rear: Axle = field(default_factory=Axle)
    g: float = VEHICLE_PARAMS["g"].default
    seat_x: float = VEHICLE_PARAMS["seat_x"].default
    name: str = field(default="custom", compare=False)
    _CORNERS: ClassVar[dict[str, tuple[str, str]]] = {
        "f": ("front", "front"),
        "r": ("rear", "rear"),
    }
    _PER_AXLE: ClassVar[float] = 1.0  # both wheels lumped

    @property
    def body(self) -> tuple[float, float, float, float, float]:
        """``(M, I_pitch, a, b, g)`` for :func:`~suspension_ctrl.equations.half_car_rhs`."""
        return (self.M, self.I_pitch, self.a, self.b, self.g)

    def decoupled(self) -> HalfCarParams:
        """A copy with ``I_pitch = M a b``: the body is two point masses ``M b/L`` and
        ``M a/L`` over the axles, and the half car is two independent quarter cars.

        Examples
        --------
        >>> round(mathworks_half_car().decoupled().I_pitch, 6)
        1296.0
        """
        return self.replace(I_pitch=self.M * self.a * self.b, name=f"{self.name}-decoupled")


@dataclass(frozen=True)
class FullCarParams(_Car):
    """The full car (7 DOF: heave, pitch, roll, four wheels), the CG on the centre line.

    Parameters
    ----------
    M : float
        Body mass, kg (> 0).
    I_pitch, I_roll : float
        Body's pitch and roll inertias about the CG, kg m^2 (> 0).
    a, b : float
        Distances from the CG to the front and the rear axle, m (> 0).
    track_f, track_r : float
        Track widths, m (> 0).
    front, rear : Axle
        One wheel's corner of each axle (left and right alike).
    k_arb_f, k_arb_r : float
        Anti-roll bars, N/m on the left-right travel difference (>= 0; 0: none): roll
        stiffness ``k_arb track^2`` N m/rad.
    g : float
        Gravitational acceleration, m/s^2.
    seat_x, seat_y : float
        Seat position ahead of and left of the CG, m (the ``seat_acc`` output).
    name : str
        Label.

    Examples
    --------
    >>> p = mathworks_full_car()
    >>> round(p.corner("fl").ms, 3)   # M b / (2 L)
    300.0
    >>> d = p.decoupled()
    >>> d.I_pitch == p.M * p.a * p.b, round(d.I_roll, 6)
    (True, 972.0)
    """

    M: float = VEHICLE_PARAMS["M"].default
    I_pitch: float = VEHICLE_PARAMS["I_pitch"].default
    I_roll: float = VEHICLE_PARAMS["I_roll"].default
    a: float = VEHICLE_PARAMS["a"].default
    b: float = VEHICLE_PARAMS["b"].default
    track_f: float = VEHICLE_PARAMS["track_f"].default
    track_r: float = VEHICLE_PARAMS["track_r"].default
    front: Axle = field(default_factory=Axle)
    rear: Axle = field(default_factory=Axle)
    k_arb_f: float = VEHICLE_PARAMS["k_arb_f"].default
    k_arb_r: float = VEHICLE_PARAMS["k_arb_r"].default
    g: float = VEHICLE_PARAMS["g"].default
    seat_x: float = VEHICLE_PARAMS["seat_x"].default
    seat_y: float = VEHICLE_PARAMS["seat_y"].default
    name: str = field(default="custom", compare=False)
    _CORNERS: ClassVar[dict[str, tuple[str, str]]] = {
        c: ("front" if c[0] == "f" else "rear", c) for c in ("fl", "fr", "rl", "rr")
    }
    _PER_AXLE: ClassVar[float] = 2.0  # an axle's load on its two wheels

    @property
    def body(self) -> tuple[float, float, float, float, float, float, float, float, float, float]:
        """``(M, I_pitch, I_roll, a, b, track_f, track_r, k_arb_f, k_arb_r, g)`` for
        :func:`~suspension_ctrl.equations.full_car_rhs`."""
        return (
            self.M,
            self.I_pitch,
            self.I_roll,
            self.a,
            self.b,
            self.track_f,
            self.track_r,
            self.k_arb_f,
            self.k_arb_r,
            self.g,
        )

    def decoupled(self) -> FullCarParams:
        """A copy whose body is four point masses over the wheels: ``I_pitch = M a b``,
        ``I_roll = M (b track_f^2 + a track_r^2) / (4 L)``, no anti-roll bars.

        The rigid body still ties its four corners (three degrees of freedom for four
        heights): the car is four independent quarter cars wherever those quarter cars'
        body heights keep the body flat, ``(z_fl - z_fr)/track_f = (z_rl - z_rr)/track_r``.
        That holds exactly for equal left and right roads (no roll: any delay between
        the axles), and for a car with identical axles, ``a = b`` and one track, on
        front and rear roads in phase (roll without pitch); tests/test_full_car.py runs
        both.

        Examples
        --------
        >>> mathworks_full_car().decoupled().k_arb_f
        0.0
        """
        L = self.wheelbase
        return self.replace(
            I_pitch=self.M * self.a * self.b,
            I_roll=self.M * (self.b * self.track_f**2 + self.a * self.track_r**2) / (4.0 * L),
            k_arb_f=0.0,
            k_arb_r=0.0,
            name=f"{self.name}-decoupled",
        )


def _wheel() -> Axle:
    # the wheel both presets add (the MathWorks body models have none): the Lin &
    # Kanellakopoulos quarter car's wheel, mu = 59 kg, kt = 190 kN/m, ct = 70 N s/m
    return Axle(mu=59.0, k1s=1.0, kt=190000.0, ct=70.0)


def mathworks_half_car() -> HalfCarParams:
    """The half car of MathWorks' Simulink example "Automotive Suspension" (``sldemo_suspn``).

    The body from its data file ``sldemo_suspdat.m`` (MathWorks, 1997-2004): ``Mb = 1200``
    kg, ``Iyy = 2100`` kg m^2, ``Lf = 0.9`` m, ``Lr = 1.2`` m; per wheel ``kf = 28000``,
    ``kr = 21000`` N/m, ``cf = 2500``, ``cr = 2000`` N s/m, and the example's axle forces
    are twice these (``F_front = 2 Kf (...) + 2 Cf (...)``): axle springs 56 and 42 kN/m,
    dampers 5000 and 4000 N s/m. The example has no wheels; we add two of the Lin &
    Kanellakopoulos quarter car's per axle (``mu = 2 x 59`` kg, ``kt = 2 x 190`` kN/m,
    ``ct = 2 x 70`` N s/m), linear springs (``k2s = 0``: the example's) and no stops.

    Examples
    --------
    >>> p = mathworks_half_car()
    >>> p.front.k1s, p.rear.cs, p.wheelbase
    (56000.0, 4000.0, 2.1)
    """
    w = _wheel()
    return HalfCarParams(
        M=1200.0,
        I_pitch=2100.0,
        a=0.9,
        b=1.2,
        front=dataclasses.replace(
            w, mu=2 * 59.0, k1s=2 * 28000.0, cs=2 * 2500.0, kt=2 * 190000.0, ct=140.0
        ),
        rear=dataclasses.replace(
            w, mu=2 * 59.0, k1s=2 * 21000.0, cs=2 * 2000.0, kt=2 * 190000.0, ct=140.0
        ),
        g=9.81,
        name="mathworks-half",
    )


def mathworks_full_car() -> FullCarParams:
    """The four-corner body of MathWorks' ``sldemo_suspdat.m`` (2012 revision).

    ``Mb = 1200`` kg, ``Iyy = 2100`` kg m^2 (pitch), ``Ixx = 1500`` kg m^2 (roll), hubs at
    ``L = 1.2`` m ahead of and behind the CG (``a = b = 1.2``) and ``W = 0.9`` m left and
    right of it (tracks 1.8 m); per corner ``Kf = 28000``, ``Kr = 21000`` N/m, ``Cf = 2500``,
    ``Cr = 2000`` N s/m. As in :func:`mathworks_half_car` we add the wheels (one Lin &
    Kanellakopoulos wheel per corner: 59 kg, 190 kN/m, 70 N s/m); the file has no anti-roll
    bar (``k_arb = 0``).

    Examples
    --------
    >>> p = mathworks_full_car()
    >>> p.I_roll, p.track_f, p.front.k1s
    (1500.0, 1.8, 28000.0)
    """
    w = _wheel()
    return FullCarParams(
        M=1200.0,
        I_pitch=2100.0,
        I_roll=1500.0,
        a=1.2,
        b=1.2,
        track_f=1.8,
        track_r=1.8,
        front=dataclasses.replace(w, k1s=28000.0, cs=2500.0),
        rear=dataclasses.replace(w, k1s=21000.0, cs=2000.0),
        g=9.81,
        name="mathworks-full",
    )


def _car_params(
    params: Any, who: str, kinds: tuple[type[_CarT], ...], fix: str | None = None
) -> _CarT:
    # The car a factory was given: None is the MathWorks preset of kinds[0]; anything but
    # one of kinds is refused, naming the factory (who), what it received and the fix.
    defaults: dict[type, Callable[[], Any]] = {
        HalfCarParams: mathworks_half_car,
        FullCarParams: mathworks_full_car,
    }
    p = defaults[kinds[0]]() if params is None else params
    if not isinstance(p, kinds):
        if fix is None:
            builds = [f"{defaults[k].__name__}()" for k in kinds]
            if len(kinds) == 1:
                builds.insert(0, f"{kinds[0].__name__}(...)")
            fix = f"Build one with {' or '.join(builds)}."
        raise ParameterTypeError(
            f"{who}(params) needs a {' or '.join(k.__name__ for k in kinds)}; received "
            f"{type(p).__name__}. {fix}"
        )
    return p


#: Half-car presets by name.
HALF_CAR_PRESETS: dict[str, Callable[[], HalfCarParams]] = {"mathworks-half": mathworks_half_car}
#: Full-car presets by name.
FULL_CAR_PRESETS: dict[str, Callable[[], FullCarParams]] = {"mathworks-full": mathworks_full_car}
