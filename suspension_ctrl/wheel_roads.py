"""Roads for several wheels: the rear delayed by ``L/v``, coherent left and right tracks.

A quarter car has one road. A half car has two wheels on one track, the rear meeting the
front's road ``L / v`` seconds later (wheelbase ``L`` in m, speed ``v`` in m/s); a full car
has four, on a left and a right track ``b`` metres apart (the track width). This module
builds those inputs from the roads of :mod:`suspension_ctrl.roads`, keeping their
conventions: a road is a callable of time ``t`` (s) returning ``[z, zdot]`` (m, m/s).

- :func:`delayed`: the view of any road ``delay`` seconds later (ISO 8608, CSV samples,
  bumps...). ``z(t) = road.z(t - delay)`` exactly for ``t >= delay``; before the rear
  wheel reaches the road's start it stays level at the road's height at ``t = 0``, with
  ``zdot = 0``.
- :func:`iso8608_two_track`: left and right ISO 8608 tracks whose auto-spectra are the
  standard's ``Gd(n)`` and whose coherence is :func:`track_coherence` (the model of
  Chrono's random-surface terrain, with its per-class parameters).
- :func:`one_sided_bump`, :func:`one_sided_pothole`, :func:`symmetric_bump`: roll-inducing
  cases and their contrast.
- :class:`WheelRoads` (:func:`half_car_roads`, :func:`full_car_roads`): the named road
  inputs of every wheel, sampled together (an array of wheel heights per time sample, as
  the batch engine reads them).
- :func:`wheel_psd`: the cross-spectral density matrix of the wheel inputs on a two-track
  ISO 8608 road; :func:`wheel_rms`: the RMS outputs of a linear several-wheel loop on it
  (the several-wheel form of :func:`~suspension_ctrl.frequency.iso8608_rms`).

The coherence model
-------------------
Chrono's ``RandomSurfaceTerrain`` (projectchrono/chrono,
``src/chrono_vehicle/terrain/RandomSurfaceTerrain.h``, after Löhe and Zehelein 2005,
"Modellierung und Parametrierung stochastischer Fahrbahnunebenheiten mit Hub-, Wank-,
Nick- und Verspannanteil", and Mitschke and Wallentowitz, *Dynamik der Kraftfahrzeuge*)
models the measured coherence of two tracks ``b`` metres apart as

    ``gamma(Omega) = (1 + (Omega b^a / Omega_p)^w)^(-p)``,

``Omega = 2 pi n`` the angular spatial frequency (rad/m), ``w`` the waviness (2 for
ISO 8608), ``a = 1``, and per ISO class ``(Omega_p, p)``: A (8.5, 3.5), B (5.3, 2.2),
C (3.0, 1.3), D (1.6, 0.8), E (0.8, 0.5) (:data:`TRACK_COHERENCE`). Chrono has no
measured values for classes F to H and makes their tracks uncorrelated; so does this
module unless ``omega_p`` and ``p`` are given. We read ``gamma`` as the coherence of the
two tracks' cross-spectrum, ``G_LR(n) = gamma(n) Gd(n)`` (real: parallel tracks have no
preferred phase), so the magnitude-squared coherence is ``gamma^2``.

The generation is our own (Chrono blends the two tracks' random phases linearly with
``gamma``, ``phi_R <- gamma phi_L + (1 - gamma) phi_R``, whose expected co-spectrum ratio
``E cos(phi_R - phi_L)`` is not ``gamma``: 0.05 at ``gamma = 0.2``, 0.40 at 0.5): both
tracks are ISO 8608's harmonic sum with the same amplitudes ``sqrt(2 Gd(n_i) dn)``; the
left track's phases ``phi_i`` are those of :func:`~suspension_ctrl.roads.iso8608` with the
same seed (the left track *is* that road), and the right track's are
``phi_i + (-1)^i arccos(gamma(n_i))``. Each wave then carries the cross-spectrum
``gamma(n_i) Gd(n_i) dn`` exactly, both auto-spectra are exact, and the alternating sign
cancels the quadrature (imaginary) part between neighbouring waves. Everything is set in
space (cycles/m), so the profile is the same at any speed (only the fade-in is in time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validation import ParameterError, ParameterTypeError, check_nonnegative, check_positive
from .roads import (
    ISO8608_BAND,
    ISO8608_GD0,
    Bumps,
    ISO8608Road,
    Road,
    bump,
)

__all__ = [
    "TRACK_COHERENCE",
    "HALF_CAR_WHEELS",
    "FULL_CAR_WHEELS",
    "Flat",
    "Delayed",
    "ISO8608Track",
    "WheelRoads",
    "flat",
    "delayed",
    "track_coherence",
    "iso8608_two_track",
    "one_sided_bump",
    "one_sided_pothole",
    "symmetric_bump",
    "half_car_roads",
    "full_car_roads",
    "wheel_psd",
    "wheel_rms",
]

#: ``(Omega_p, p)`` of Chrono's coherence model by ISO 8608 class (``Omega_p`` dimensionless
#: with ``a = 1``; ``p`` the exponent). Classes F to H: no data, uncorrelated tracks.
TRACK_COHERENCE: dict[str, tuple[float, float]] = {
    "A": (8.5, 3.5),
    "B": (5.3, 2.2),
    "C": (3.0, 1.3),
    "D": (1.6, 0.8),
    "E": (0.8, 0.5),
}

#: Wheel names of the half car (one track, front then rear axle).
HALF_CAR_WHEELS: tuple[str, ...] = ("front", "rear")
#: Wheel names of the full car: front left, front right, rear left, rear right.
FULL_CAR_WHEELS: tuple[str, ...] = ("FL", "FR", "RL", "RR")

#: Reference spatial frequency of ISO 8608, cycles/m.
_N0 = 0.1


def _class(road_class: Any) -> str:
    if not isinstance(road_class, str) or road_class.upper() not in ISO8608_GD0:
        raise ParameterError(
            f"ISO 8608 road_class must be one of {sorted(ISO8608_GD0)}; received {road_class!r}."
        )
    return road_class.upper()


def _check_road(what: str, road: Any) -> Road:
    if not isinstance(road, Road):
        raise ParameterTypeError(
            f"{what} must be a road (a suspension_ctrl.roads.Road, e.g. roads.bump()); "
            f"received {type(road).__name__}. Build it with a factory of "
            "suspension_ctrl.roads or suspension_ctrl.wheel_roads."
        )
    return road


@dataclass(frozen=True)
class Flat(Road):
    """A level road: ``z = 0`` m, ``zdot = 0`` m/s (the other side of a one-sided case).

    Parameters
    ----------
    duration : float
        Suggested horizon, s.

    Examples
    --------
    >>> Flat().z([0.0, 1.0]).tolist(), Flat().label
    ([0.0, 0.0], 'flat')
    """

    duration: float = 5.0

    def __post_init__(self) -> None:
        check_positive("flat duration", self.duration, unit="s")

    def z(self, t: float | np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))

    @property
    def label(self) -> str:
        return "flat"

    @property
    def description(self) -> str:
        return "a level road"


@dataclass(frozen=True)
class Delayed(Road):
    """The road ``road`` met ``delay`` s later: ``z(t) = road.z(t - delay)`` for ``t >= delay``.

    Before ``delay`` (the rear wheel has not reached the road's start) the road is level at
    ``road.z(0)`` with ``zdot = 0``: continuous in height, and zero for every road of
    :mod:`suspension_ctrl.roads` that starts level (the bumps, steps and faded ISO roads).
    Built by :func:`delayed`.

    Parameters
    ----------
    road : Road
        The road met first (the front wheel's).
    delay : float
        Delay, s (>= 0).

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> r = Delayed(roads.step(0.05, t0=0.5), 0.1)
    >>> float(r.z(0.55)), float(r.z(2.0)), r.label
    (0.0, 0.05, 'step+0.1s')
    """

    road: Road
    delay: float
    duration: float = field(init=False)

    def __post_init__(self) -> None:
        _check_road("delayed road", self.road)
        check_nonnegative(
            "delayed delay",
            self.delay,
            unit="s",
            fix="Pass the wheelbase over the speed, L / v, in s.",
        )
        object.__setattr__(self, "duration", float(self.road.duration) + float(self.delay))

    def _signals(self, t: float | np.ndarray, rows: str) -> np.ndarray:
        """``[z, zdot]`` (``rows="both"``), ``z`` or ``zdot`` at ``t``, shape ``(k, *t.shape)``.

        The road is asked only for times ``t - delay >= 0`` (a sorted uniform grid stays a
        uniform grid, so an ISO road keeps its fast path); before, level at ``road.z(0)``.
        """
        t = np.asarray(t, dtype=float)
        flat = np.atleast_1d(t).ravel()
        tt = flat - self.delay
        on = tt >= 0.0
        out = np.zeros((2, flat.size))
        out[0] = float(np.asarray(self.road.z(0.0)))
        if np.any(on):
            if rows == "both":
                out[:, on] = np.asarray(self.road(tt[on]), dtype=float)
            elif rows == "z":
                out[0, on] = np.asarray(self.road.z(tt[on]), dtype=float)
            else:
                out[1, on] = np.asarray(self.road.zdot(tt[on]), dtype=float)
        return out.reshape((2, *t.shape))

    def z(self, t: float | np.ndarray) -> np.ndarray:
        return np.asarray(self._signals(t, "z")[0])

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        return np.asarray(self._signals(t, "zdot")[1])

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        return self._signals(t, "both")

    @property
    def feature_time(self) -> float:
        return self.road.feature_time

    def horizon_note(self, T: float) -> str | None:
        return self.road.horizon_note(max(T - self.delay, 0.0))

    @property
    def label(self) -> str:
        return f"{self.road.label}+{self.delay:g}s"

    @property
    def description(self) -> str:
        return f"{self.road.description}, {self.delay:g} s later"


def _gamma(
    n: np.ndarray, track_width: float, omega_p: float, p: float, waviness: float, a: float
) -> np.ndarray:
    """Chrono's coherence at spatial frequencies ``n`` (cycles/m); see the module notes."""
    omega = 2.0 * np.pi * np.asarray(n, dtype=float)
    return np.asarray((1.0 + (omega * track_width**a / omega_p) ** waviness) ** (-p), dtype=float)


def _coherence_params(
    road_class: str, omega_p: float | None, p: float | None
) -> tuple[float, float] | None:
    """``(Omega_p, p)`` given or of the class; None for uncorrelated tracks (F to H)."""
    if (omega_p is None) != (p is None):
        raise ParameterError(
            f"omega_p and p of the coherence model go together; received omega_p={omega_p!r} "
            f"and p={p!r}. Pass both, or neither for class {road_class}'s values."
        )
    if omega_p is None or p is None:
        return TRACK_COHERENCE.get(road_class)
    return (
        check_positive("coherence omega_p", omega_p),
        check_nonnegative("coherence p", p),
    )


def track_coherence(
    n: Any,
    track_width: float = 1.5,
    road_class: str = "C",
    *,
    omega_p: float | None = None,
    p: float | None = None,
    waviness: float = 2.0,
    a: float = 1.0,
) -> np.ndarray:
    """Coherence of two road tracks ``track_width`` m apart (Chrono's per-class model).

    ``gamma(n) = (1 + (2 pi n b^a / Omega_p)^w)^(-p)``: the cross-spectrum of the tracks over
    their auto-spectrum, 1 for long waves, falling towards 0 for waves short against the
    track width (see the module notes for the source and the per-class values).

    Parameters
    ----------
    n : array_like
        Spatial frequencies, cycles/m.
    track_width : float
        Distance between the tracks ``b``, m.
    road_class : str
        ISO 8608 class "A" .. "H": selects ``(Omega_p, p)`` of :data:`TRACK_COHERENCE`
        (F to H: 0, uncorrelated, as Chrono).
    omega_p, p : float, optional
        The model's parameters instead of the class's (both or neither).
    waviness : float
        ``w`` (2 for ISO 8608).
    a : float
        Exponent of the track width (1 in Chrono's presets).

    Returns
    -------
    numpy.ndarray
        ``gamma`` in [0, 1], the shape of ``n``.

    Raises
    ------
    ParameterError
        A bad class, track width or model parameter.

    Examples
    --------
    >>> g = track_coherence([0.0, 0.1, 1.0], 1.5, "C")
    >>> [round(float(v), 3) for v in g]
    [1.0, 0.885, 0.045]
    >>> float(track_coherence(0.1, 1.5, "F")[()])
    0.0
    """
    cls = _class(road_class)
    b = check_positive("track_width", track_width, unit="m")
    w = check_positive("coherence waviness", waviness)
    aa = check_positive("coherence a", a)
    n_arr = np.asarray(n, dtype=float)
    params = _coherence_params(cls, omega_p, p)
    if params is None:
        return np.zeros_like(n_arr)
    return _gamma(np.abs(n_arr), b, params[0], params[1], w, aa)


@dataclass(frozen=True, eq=False)
class ISO8608Track(ISO8608Road):
    """One track (left or right) of a two-track ISO 8608 road; see :func:`iso8608_two_track`.

    The left track equals :func:`~suspension_ctrl.roads.iso8608` of the same arguments;
    the right track's wave ``i`` is shifted by ``(-1)^i arccos(gamma(n_i))``, ``gamma`` the
    coherence :func:`track_coherence` at the wave's spatial frequency (``coherence``).

    Parameters
    ----------
    road_class, speed, n_min, n_max, n_waves, seed, duration, fade_in
        As :class:`~suspension_ctrl.roads.ISO8608Road` (class, m/s, cycles/m, count,
        seed, s, s).
    track_width : float
        Distance between the two tracks, m.
    side : str
        "left" or "right".
    omega_p, p : float, optional
        The coherence model's parameters instead of the class's (both or neither).

    Examples
    --------
    >>> left = ISO8608Track("C", 20.0, side="left")
    >>> right = ISO8608Track("C", 20.0, side="right")
    >>> left.label, right.label, left == right
    ('isoC20L', 'isoC20R', False)
    >>> round(float(right.coherence[0]), 4)  # the longest wave: nearly one road
    0.9973
    """

    track_width: float = 1.5
    side: str = "left"
    omega_p: float | None = None
    p: float | None = None
    coherence: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.side not in ("left", "right"):
            raise ParameterError(
                f"ISO 8608 track side must be 'left' or 'right'; received {self.side!r}."
            )
        gamma = track_coherence(
            self.frequencies / self.speed,
            self.track_width,
            self.road_class,
            omega_p=self.omega_p,
            p=self.p,
        )
        object.__setattr__(self, "coherence", gamma)
        if self.side == "right":
            sign = np.where(np.arange(self.n_waves) % 2 == 0, 1.0, -1.0)
            shift = sign * np.arccos(np.clip(gamma, -1.0, 1.0))
            object.__setattr__(self, "phases", self.phases + shift)

    def __eq__(self, other: object) -> bool:
        # False, not NotImplemented, against a plain ISO8608Road: its __eq__ would compare
        # the shared fields only and call the right track equal to the single-track road
        if not isinstance(other, ISO8608Track):
            return False
        return self._key() == other._key()

    __hash__ = ISO8608Road.__hash__  # a class that defines __eq__ must restate its hash

    @property
    def label(self) -> str:
        return f"iso{self.road_class}{self.speed:g}{self.side[0].upper()}"

    @property
    def description(self) -> str:
        return (
            f"ISO 8608 class {self.road_class} road at {self.speed:g} m/s, {self.side} track "
            f"(tracks {self.track_width:g} m apart)"
        )


def flat(duration: float = 5.0) -> Flat:
    """A level road (``z = zdot = 0``), the untouched side of a one-sided case.

    Parameters
    ----------
    duration : float
        Suggested horizon, s.

    Examples
    --------
    >>> float(flat().z(1.0)), float(flat().zdot(1.0))
    (0.0, 0.0)
    """
    return Flat(duration)


def delayed(road: Road, delay: float) -> Delayed:
    """The road ``road`` met ``delay`` seconds later (the rear wheel: ``delay = L / v``).

    Parameters
    ----------
    road : Road
        Any road (ISO 8608, samples from a CSV file, bumps, ...).
    delay : float
        Delay, s (>= 0).

    Returns
    -------
    Delayed
        ``z(t) = road.z(t - delay)``, ``zdot(t) = road.zdot(t - delay)`` for ``t >= delay``;
        before, level at ``road.z(0)`` with ``zdot = 0``.

    Raises
    ------
    ParameterTypeError
        ``road`` is not a road.
    ParameterError
        A negative or non-finite delay.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> front = roads.bump(0.05, t0=0.5, length=0.25)
    >>> rear = delayed(front, 0.125)
    >>> round(float(rear.z(0.75)), 6), round(float(front.z(0.625)), 6), float(rear.z(0.1))
    (0.05, 0.05, 0.0)
    """
    return Delayed(road, delay)


def iso8608_two_track(
    road_class: str = "C",
    speed: float = 20.0,
    track_width: float = 1.5,
    *,
    duration: float = 5.0,
    seed: int = 0,
    n_min: float = ISO8608_BAND[0],
    n_max: float = ISO8608_BAND[1],
    n_waves: int = 400,
    fade_in: float = 1.0,
    omega_p: float | None = None,
    p: float | None = None,
) -> tuple[ISO8608Track, ISO8608Track]:
    """Left and right ISO 8608 tracks ``track_width`` m apart, coherent by :func:`track_coherence`.

    Both tracks have the displacement PSD ``Gd(n) = Gd(n0) (n / n0)^-2`` of the class; their
    cross-spectrum is ``gamma(n) Gd(n)``. The left track is ``roads.iso8608`` with the same
    arguments. Seeded and set in space: the same seed gives the same two profiles at any
    speed.

    Parameters
    ----------
    road_class : str
        "A" .. "H" (the coherence's parameters follow the class; F to H uncorrelated).
    speed : float
        Vehicle speed, m/s.
    track_width : float
        Distance between the wheel tracks, m (the car's track width).
    duration : float
        Suggested horizon, s.
    seed : int
        Seed of the random phases.
    n_min, n_max : float
        Spatial-frequency band, cycles/m.
    n_waves : int
        Cosines per track.
    fade_in : float
        Raised-cosine fade-in, s (as :func:`~suspension_ctrl.roads.iso8608`).
    omega_p, p : float, optional
        The coherence model's parameters instead of the class's (both or neither).

    Returns
    -------
    tuple of ISO8608Track
        ``(left, right)``.

    Raises
    ------
    ParameterError
        A bad class, speed, band, track width or coherence parameter.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> left, right = iso8608_two_track("C", 20.0, 1.5, seed=3)
    >>> t = np.linspace(1.0, 2.0, 5)
    >>> bool(np.array_equal(left.z(t), roads.iso8608("C", 20.0, seed=3).z(t)))
    True
    >>> bool(np.allclose(left.z(t), right.z(t)))
    False
    """
    args = (road_class, speed, n_min, n_max, n_waves, seed, duration, fade_in, track_width)
    return (
        ISO8608Track(*args, side="left", omega_p=omega_p, p=p),
        ISO8608Track(*args, side="right", omega_p=omega_p, p=p),
    )


def _one_sided(road: Road, side: Any, duration: float) -> tuple[Road, Road]:
    # (left, right): road under one side, level under the other
    if side not in ("left", "right"):
        raise ParameterError(f"side must be 'left' or 'right'; received {side!r}.")
    other = Flat(duration)
    return (road, other) if side == "left" else (other, road)


def one_sided_bump(
    height: float = 0.05,
    t0: float = 0.5,
    length: float = 0.25,
    side: str = "left",
    duration: float = 5.0,
) -> tuple[Road, Road]:
    """A cosine bump under one side only (the other is level): the car rolls.

    Parameters
    ----------
    height : float
        Bump height, m.
    t0 : float
        Start of the bump at the front wheel, s.
    length : float
        Duration of the bump, s.
    side : str
        "left" or "right": the side with the bump.
    duration : float
        Suggested horizon, s.

    Returns
    -------
    tuple of Road
        ``(left, right)``.

    Examples
    --------
    >>> left, right = one_sided_bump(0.05, side="left")
    >>> round(float(left.z(0.625)), 6), float(right.z(0.625))
    (0.05, 0.0)
    """
    return _one_sided(bump(height, t0, length, duration), side, duration)


def one_sided_pothole(
    depth: float = 0.05,
    t0: float = 0.5,
    length: float = 0.1,
    side: str = "left",
    duration: float = 5.0,
) -> tuple[Road, Road]:
    """A cosine pothole ``z = -d/2 (1 - cos(2 pi (t - t0)/length))`` under one side only.

    Parameters
    ----------
    depth : float
        Depth, m (> 0; the road goes down by this much).
    t0 : float
        Start of the pothole at the front wheel, s.
    length : float
        Duration of the pothole, s (0.1 s: a 2 m pothole at 20 m/s).
    side : str
        "left" or "right": the side with the pothole.
    duration : float
        Suggested horizon, s.

    Returns
    -------
    tuple of Road
        ``(left, right)``.

    Examples
    --------
    >>> left, right = one_sided_pothole(0.05, side="right")
    >>> float(left.z(0.55)), round(float(right.z(0.55)), 6)
    (0.0, -0.05)
    """
    d = check_positive("pothole depth", depth, unit="m", fix="Pass the depth as a positive m.")
    return _one_sided(Bumps(-d, (t0,), length, duration, name="pothole"), side, duration)


def symmetric_bump(
    height: float = 0.05, t0: float = 0.5, length: float = 0.25, duration: float = 5.0
) -> tuple[Road, Road]:
    """The same bump under both sides at once (heave and pitch, no roll): the contrast case.

    Parameters
    ----------
    height : float
        Bump height, m.
    t0 : float
        Start, s.
    length : float
        Duration of the bump, s.
    duration : float
        Suggested horizon, s.

    Returns
    -------
    tuple of Road
        ``(left, right)``, one and the same road.

    Examples
    --------
    >>> left, right = symmetric_bump()
    >>> left is right
    True
    """
    road = bump(height, t0, length, duration)
    return road, road


@dataclass(frozen=True, eq=False)
class WheelRoads:
    """The road under each wheel of a car, named (:func:`half_car_roads`, :func:`full_car_roads`).

    Sampling evaluates every wheel: ``z(t)`` and ``zdot(t)`` are ``(n_wheels, n)``,
    ``wheel x time``.

    Parameters
    ----------
    wheels : tuple of str
        Wheel names (e.g. :data:`HALF_CAR_WHEELS`, :data:`FULL_CAR_WHEELS`).
    roads : tuple of Road
        The road of each wheel (rear wheels: :class:`Delayed` views of the front's).
    speed : float
        Vehicle speed, m/s.
    wheelbase : float
        Distance between the axles, m.
    track_width : float, optional
        Distance between the left and right wheels, m (None for one track).
    name : str
        Label.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> w = WheelRoads(("front", "rear"), (roads.bump(), delayed(roads.bump(), 0.1)), 20.0, 2.0)
    >>> w.delay, w.sample(np.array([0.625, 0.725]))[0].round(6).tolist()
    (0.1, [[0.05, 0.004775], [0.004775, 0.05]])
    """

    wheels: tuple[str, ...]
    roads: tuple[Road, ...]
    speed: float
    wheelbase: float
    track_width: float | None = None
    name: str = "roads"

    def __post_init__(self) -> None:
        wheels, roads = tuple(self.wheels), tuple(self.roads)
        if len(wheels) != len(roads) or not wheels:
            raise ParameterError(
                f"WheelRoads needs one road per wheel; received {len(wheels)} wheel name(s) "
                f"and {len(roads)} road(s). Pass as many roads as wheels."
            )
        if len(set(wheels)) != len(wheels) or not all(isinstance(w, str) for w in wheels):
            raise ParameterError(f"wheel names must be distinct strings; received {list(wheels)}.")
        for w, r in zip(wheels, roads, strict=True):
            _check_road(f"the road of wheel {w!r}", r)
        object.__setattr__(self, "wheels", wheels)
        object.__setattr__(self, "roads", roads)
        check_positive("speed", self.speed, unit="m/s")
        check_positive("wheelbase", self.wheelbase, unit="m")
        if self.track_width is not None:
            check_positive("track_width", self.track_width, unit="m")

    @property
    def delay(self) -> float:
        """Wheelbase delay ``L / v`` of the rear axle behind the front, s."""
        return float(self.wheelbase) / float(self.speed)

    def __getitem__(self, wheel: str) -> Road:
        try:
            return self.roads[self.wheels.index(wheel)]
        except ValueError:
            raise ParameterError(
                f"no wheel {wheel!r}; the wheels are {list(self.wheels)}. Pass one of them."
            ) from None

    def __len__(self) -> int:
        return len(self.wheels)

    def sample(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(z, zdot)`` of every wheel at times ``t``: two ``(n_wheels, *t.shape)`` arrays."""
        tt = np.asarray(t, dtype=float)
        zz = np.stack([np.asarray(r(tt), dtype=float) for r in self.roads])
        return zz[:, 0], zz[:, 1]

    def z(self, t: float | np.ndarray) -> np.ndarray:
        """Road height under every wheel, m: ``(n_wheels, *t.shape)``."""
        return np.stack([np.asarray(r.z(t), dtype=float) for r in self.roads])

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        """Road height rate under every wheel, m/s: ``(n_wheels, *t.shape)``."""
        return np.stack([np.asarray(r.zdot(t), dtype=float) for r in self.roads])

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        """The signals :attr:`signal_names` by time: ``(2 n_wheels, *t.shape)``."""
        z, zd = self.sample(t)
        return np.stack([s for pair in zip(z, zd, strict=True) for s in pair])

    @property
    def signal_names(self) -> list[str]:
        """``["z_<wheel>", "zdot_<wheel>", ...]``, the rows of :meth:`__call__` (m, m/s)."""
        return [f"{s}_{w}" for w in self.wheels for s in ("z", "zdot")]

    @property
    def feature_time(self) -> float:
        """Shortest feature of any wheel's road, s."""
        return min(r.feature_time for r in self.roads)

    @property
    def duration(self) -> float:
        """Suggested horizon, s: the longest wheel road's."""
        return max(float(r.duration) for r in self.roads)

    def horizon_note(self, T: float) -> str | None:
        """Why simulating ``[0, T]`` s may mislead (a wheel's road), or None."""
        notes = [n for n in (r.horizon_note(T) for r in self.roads) if n]
        return "; ".join(dict.fromkeys(notes)) or None

    @property
    def label(self) -> str:
        """Short name for tables and legends."""
        return self.name

    @property
    def description(self) -> str:
        """Words for figure titles."""
        front = self.roads[0].description
        return f"{front} under {len(self)} wheels at {self.speed:g} m/s (L = {self.wheelbase:g} m)"


def half_car_roads(
    front: Road, speed: float, wheelbase: float, *, name: str | None = None
) -> WheelRoads:
    """The half car's roads: ``front``, and the rear wheel's, ``front`` delayed by ``L / v``.

    Parameters
    ----------
    front : Road
        Road under the front wheel.
    speed : float
        Vehicle speed ``v``, m/s.
    wheelbase : float
        Distance between the axles ``L``, m.
    name : str, optional
        Label (default: the front road's).

    Returns
    -------
    WheelRoads
        Wheels :data:`HALF_CAR_WHEELS` (``front``, ``rear``).

    Raises
    ------
    ParameterError
        A non-positive speed or wheelbase.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> w = half_car_roads(roads.bump(0.05, t0=0.5), speed=20.0, wheelbase=2.5)
    >>> w.wheels, w.delay, w.signal_names
    (('front', 'rear'), 0.125, ['z_front', 'zdot_front', 'z_rear', 'zdot_rear'])
    >>> z = w.z(np.array([0.625, 0.75]))
    >>> np.round(z, 6).tolist()
    [[0.05, 0.0], [0.0, 0.05]]
    """
    _check_road("front", front)
    v = check_positive("speed", speed, unit="m/s")
    L = check_positive("wheelbase", wheelbase, unit="m")
    return WheelRoads(
        HALF_CAR_WHEELS, (front, Delayed(front, L / v)), v, L, None, name or front.label
    )


def full_car_roads(
    left: Road,
    right: Road,
    speed: float,
    wheelbase: float,
    track_width: float,
    *,
    name: str | None = None,
) -> WheelRoads:
    """The full car's roads: ``left`` and ``right`` under the front wheels, delayed at the rear.

    Parameters
    ----------
    left, right : Road
        Roads under the front left and front right wheels (e.g. :func:`iso8608_two_track`,
        :func:`one_sided_bump`).
    speed : float
        Vehicle speed ``v``, m/s.
    wheelbase : float
        Distance between the axles ``L``, m.
    track_width : float
        Distance between the left and right wheels, m; must equal the tracks' own when
        they are :class:`ISO8608Track` (their coherence is for that distance).
    name : str, optional
        Label (default: the left road's).

    Returns
    -------
    WheelRoads
        Wheels :data:`FULL_CAR_WHEELS` (``FL, FR, RL, RR``).

    Raises
    ------
    ParameterError
        A non-positive speed, wheelbase or track width; ISO tracks generated for another
        track width or speed.

    Examples
    --------
    >>> left, right = one_sided_bump(0.05, t0=0.5, side="left")
    >>> w = full_car_roads(left, right, speed=20.0, wheelbase=2.5, track_width=1.5)
    >>> np.round(w.z(0.75), 6).tolist()  # FL, FR, RL, RR when the rear left meets it
    [0.0, 0.0, 0.05, 0.0]
    """
    _check_road("left", left)
    _check_road("right", right)
    v = check_positive("speed", speed, unit="m/s")
    L = check_positive("wheelbase", wheelbase, unit="m")
    b = check_positive("track_width", track_width, unit="m")
    for what, r in (("left", left), ("right", right)):
        if isinstance(r, ISO8608Track) and not math.isclose(r.track_width, b, rel_tol=1e-12):
            raise ParameterError(
                f"the {what} ISO track was generated for tracks {r.track_width:g} m apart, "
                f"but the car's track width is {b:g} m; its coherence would be wrong. Pass "
                f"track_width={b:g} to iso8608_two_track."
            )
        if isinstance(r, ISO8608Road) and not math.isclose(r.speed, v, rel_tol=1e-12):
            raise ParameterError(
                f"the {what} ISO road is driven at {r.speed:g} m/s, but speed is {v:g} m/s; "
                "the wheelbase delay L / v would not match the road. Use one speed."
            )
    tau = L / v
    return WheelRoads(
        FULL_CAR_WHEELS,
        (left, right, Delayed(left, tau), Delayed(right, tau)),
        v,
        L,
        b,
        name or left.label,
    )


def wheel_psd(
    f: Any,
    road_class: str = "C",
    speed: float = 20.0,
    wheelbase: float = 2.5,
    track_width: float | None = None,
    *,
    n_min: float = ISO8608_BAND[0],
    n_max: float = ISO8608_BAND[1],
    omega_p: float | None = None,
    p: float | None = None,
) -> np.ndarray:
    """Cross-spectral density matrix of the wheels' road heights on an ISO 8608 road, m^2/Hz.

    One-sided, in time, for the wheels of :func:`half_car_roads` (``track_width`` None) or
    :func:`full_car_roads` on :func:`iso8608_two_track`: with ``Gd(n)`` the class's PSD,
    ``n = f / v`` and ``gamma`` :func:`track_coherence`,

        ``S_ij(f) = c_ij Gd(f / v) / v * exp(-j 2 pi f (tau_j - tau_i))``,

    ``c_ij = 1`` on the same track and ``gamma`` across, ``tau = 0`` at the front and
    ``L / v`` at the rear; zero outside ``n_min v <= f <= n_max v``. The convention is
    scipy's ``csd(z_i, z_j)`` (``conj(Z_i) Z_j``). A linear loop with inputs ``z_i`` and
    frequency response ``H`` then has output PSD ``H S H^*`` (the several-wheel form of
    :func:`~suspension_ctrl.frequency.iso8608_rms`).

    Parameters
    ----------
    f : array_like
        Frequencies, Hz.
    road_class : str
        ISO 8608 class "A" .. "H".
    speed : float
        Vehicle speed, m/s.
    wheelbase : float
        Distance between the axles, m.
    track_width : float, optional
        Distance between the tracks, m; None for the half car (two wheels on one track).
    n_min, n_max : float
        The road's spatial band, cycles/m.
    omega_p, p : float, optional
        The coherence model's parameters instead of the class's.

    Returns
    -------
    numpy.ndarray
        Complex, ``(*f.shape, n_wheels, n_wheels)``, wheels in the order of
        :data:`HALF_CAR_WHEELS` or :data:`FULL_CAR_WHEELS`.

    Examples
    --------
    >>> S = wheel_psd([1.0], "C", 20.0, 2.5)
    >>> S.shape, bool(np.isclose(abs(S[0, 0, 1]), S[0, 0, 0].real))
    ((1, 2, 2), True)
    >>> S4 = wheel_psd([1.0], "C", 20.0, 2.5, 1.5)
    >>> round(float(S4[0, 0, 1].real / S4[0, 0, 0].real), 3)  # FL-FR: gamma(0.05 cycles/m)
    0.969
    """
    cls = _class(road_class)
    v = check_positive("speed", speed, unit="m/s")
    L = check_positive("wheelbase", wheelbase, unit="m")
    lo = check_positive("n_min", n_min, unit="cycles/m")
    hi = check_positive("n_max", n_max, unit="cycles/m")
    if hi <= lo:
        raise ParameterError(f"n_max ({hi:g}) must exceed n_min ({lo:g}) cycles/m.")
    ff = np.abs(np.asarray(f, dtype=float))
    n = ff / v
    inside = (n >= lo) & (n <= hi)
    gd = np.where(inside, ISO8608_GD0[cls] * (np.where(inside, n, 1.0) / _N0) ** -2.0, 0.0) / v
    if track_width is None:
        sides, taus = np.array([0, 0]), np.array([0.0, L / v])
        gamma = np.ones_like(n)
    else:
        sides, taus = np.array([0, 1, 0, 1]), np.array([0.0, 0.0, L / v, L / v])
        gamma = track_coherence(n, track_width, cls, omega_p=omega_p, p=p)
    same = sides[:, None] == sides[None, :]
    c = np.where(same, 1.0, gamma[..., None, None])
    phase = np.exp(-2j * np.pi * ff[..., None, None] * (taus[None, :] - taus[:, None]))
    return np.asarray(c * gd[..., None, None] * phase, dtype=complex)


def wheel_rms(
    A: Any,
    B: Any,
    C: Any,
    D: Any,
    road_class: str = "C",
    speed: float = 20.0,
    wheelbase: float = 2.5,
    track_width: float | None = None,
    *,
    rates: bool = False,
    n_min: float = ISO8608_BAND[0],
    n_max: float = ISO8608_BAND[1],
    n_points: int = 4000,
    omega_p: float | None = None,
    p: float | None = None,
) -> np.ndarray:
    """RMS of every output of a linear loop driven by the wheels' roads (two-track ISO 8608).

    ``x' = A x + B u``, ``y = C x + D u`` with ``u`` the wheels' road heights in the order
    of :data:`HALF_CAR_WHEELS` (``track_width`` None) or :data:`FULL_CAR_WHEELS`, or with
    ``rates`` the pairs ``[z, zdot]`` of each wheel (:attr:`WheelRoads.signal_names`). The
    output PSD is ``H S H^*`` with ``S`` :func:`wheel_psd` (the tracks' coherence and the
    wheelbase delay included) and ``H(j w) = C (j w - A)^-1 B + D`` the response to the
    heights (``H_z + j w H_zdot`` with ``rates``); its integral over the band
    ``n_min v .. n_max v`` (Simpson's rule on a logarithmic grid of ``n_points``) is the
    variance.

    Parameters
    ----------
    A, B, C, D : array_like
        State-space matrices, ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``; ``m`` is the
        number of wheels (twice it with ``rates``). ``A`` may be empty (a static map).
    road_class : str
        ISO 8608 class "A" .. "H".
    speed : float
        Vehicle speed, m/s.
    wheelbase : float
        Distance between the axles, m.
    track_width : float, optional
        Distance between the tracks, m; None for the half car.
    rates : bool
        Inputs are ``[z, zdot]`` per wheel instead of ``z``.
    n_min, n_max : float
        The road's spatial band, cycles/m.
    n_points : int
        Frequency grid points (the front-rear phase turns once every ``v / L`` Hz: the
        default resolves it 100 times over at 20 m/s and L = 2.5 m; raise it for a lightly
        damped loop).
    omega_p, p : float, optional
        The coherence model's parameters instead of the class's.

    Returns
    -------
    numpy.ndarray
        ``(p,)``: RMS of each output, in its unit.

    Raises
    ------
    ParameterError
        Matrices of mismatched shapes, an unstable ``A``, a bad band or grid.

    Examples
    --------
    >>> # the difference of the front and rear heights of a half car on ISO C at 20 m/s
    >>> rms = wheel_rms(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[1.0, -1.0]])
    >>> round(float(rms[0]), 4)
    0.0108
    """
    from scipy.integrate import simpson

    nw = 2 if track_width is None else 4
    m = 2 * nw if rates else nw
    A_ = np.atleast_2d(np.asarray(A, dtype=float)) if np.size(A) else np.zeros((0, 0))
    n = A_.shape[0]
    B_ = np.asarray(B, dtype=float).reshape(n, -1) if n else np.zeros((0, m))
    D_ = np.atleast_2d(np.asarray(D, dtype=float))
    C_ = np.asarray(C, dtype=float).reshape(D_.shape[0], n) if n else np.zeros((D_.shape[0], 0))
    if A_.shape != (n, n) or B_.shape != (n, m) or D_.shape[1] != m:
        raise ParameterError(
            f"wheel_rms needs A (n, n), B (n, {m}), C (p, n), D (p, {m}) for {nw} wheels"
            f"{' with [z, zdot] each' if rates else ''}; received A {A_.shape}, "
            f"B {B_.shape}, D {D_.shape}. Order the inputs as the wheels."
        )
    if n and np.max(np.linalg.eigvals(A_).real) >= 0:
        raise ParameterError(
            f"the loop is not stable (a pole at Re = {np.max(np.linalg.eigvals(A_).real):+.3g}"
            " 1/s); its response to a stationary road has no RMS."
        )
    if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)) or n_points < 16:
        raise ParameterError(f"n_points must be an integer >= 16; received {n_points!r}.")
    v = check_positive("speed", speed, unit="m/s")
    lo = check_positive("n_min", n_min, unit="cycles/m")
    hi = check_positive("n_max", n_max, unit="cycles/m")
    if hi <= lo:
        raise ParameterError(f"n_max ({hi:g}) must exceed n_min ({lo:g}) cycles/m.")
    f = np.geomspace(lo * v, hi * v, int(n_points))
    S = wheel_psd(
        f, road_class, v, wheelbase, track_width, n_min=lo, n_max=hi, omega_p=omega_p, p=p
    )
    jw = 2j * np.pi * f
    if n:
        X = np.linalg.solve(jw[:, None, None] * np.eye(n) - A_, np.broadcast_to(B_, (f.size, n, m)))
        H = C_ @ X + D_  # (nf, p, m)
    else:
        H = np.broadcast_to(D_.astype(complex), (f.size, *D_.shape))
    if rates:
        H = H[:, :, 0::2] + jw[:, None, None] * H[:, :, 1::2]
    psd_y = np.einsum("fpi,fij,fpj->fp", H.conj(), S, H).real  # conj(H_i) S_ij H_j
    var = simpson(psd_y * f[:, None], x=np.log(f), axis=0)
    return np.asarray(np.sqrt(np.maximum(var, 0.0)), dtype=float)
