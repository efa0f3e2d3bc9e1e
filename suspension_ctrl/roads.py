"""Road profiles: height ``z(t)`` (m) and its exact derivative ``zdot(t)`` (m/s).

A road is a callable object: ``road(t)`` returns a ``(2, n)`` array ``[z, zdot]``
(signals x time, as in python-control). Each road also states its shortest feature
(``feature_time``, s) so that :func:`suspension_ctrl.simulate.simulate` can bound the
solver's step.
"""

from __future__ import annotations

import io
import math
import os
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from ._validation import (
    ParameterError,
    ParameterTypeError,
    SignalError,
    check_nonnegative,
    check_positive,
    check_real,
)

__all__ = [
    "label_words",
    "RoadHorizonWarning",
    "warn_horizon",
    "Road",
    "Step",
    "Bumps",
    "Sine",
    "ISO8608Road",
    "SampledRoad",
    "ISO8608_GD0",
    "ISO8608_BAND",
    "step",
    "bump",
    "two_bump",
    "sine",
    "iso8608",
    "from_samples",
    "MIN_FEATURE_TIME",
    "MAX_SPEED",
    "MAX_WAVES",
    "MAX_CSV_BYTES",
    "MAX_SAMPLES",
]

FloatArray = NDArray[np.float64]

#: Shortest road feature (a step's rise, a bump, a sine's period, ISO 8608's shortest wave
#: in time), s. The tyre's contact patch (about 0.1 m) smooths anything it passes faster
#: than 1 ms even at 100 m/s, and the solver's step is bounded by the feature: a shorter
#: one would make a run take hours for no physical content.
MIN_FEATURE_TIME = 1e-3
#: Fastest ISO 8608 road speed, m/s (360 km/h, beyond any road vehicle).
MAX_SPEED = 100.0
#: Most cosines of an ISO 8608 road: every evaluation costs one product per wave (the
#: standard's PSD is met to 10 % with 2000).
MAX_WAVES = 10_000
#: Largest road CSV file read, bytes (64 MiB, some 3 million rows of ``t,z``).
MAX_CSV_BYTES = 64 * 2**20
#: Most samples of a road CSV (1 kHz for 1000 s); resample longer logs.
MAX_SAMPLES = 1_000_000

#: What a road CSV must hold, said in every message about one.
_CSV_EXPECTED = (
    "expected a UTF-8 text file with a header line 't,z' and at least 4 rows "
    "of time t in s (increasing) and road height z in m"
)


def _check_feature(what: str, seconds: float, fix: str) -> None:
    """Refuse a feature shorter than :data:`MIN_FEATURE_TIME` (see its comment)."""
    if seconds < MIN_FEATURE_TIME:
        raise ParameterError(
            f"{what} gives a road feature of {seconds:g} s, shorter than "
            f"{MIN_FEATURE_TIME:g} s (the tyre's contact patch smooths anything faster, and "
            f"the solver would crawl). {fix}"
        )


class RoadHorizonWarning(UserWarning):
    """A simulation runs outside the span of a road's samples (the road is held there)."""


def warn_horizon(road: Road, T: float) -> None:
    """Warn (:class:`RoadHorizonWarning`) when ``road`` does not cover ``[0, T]`` s.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     warn_horizon(from_samples([0.5, 0.6, 0.7, 0.8], [0, 0.01, 0, 0]), 1.0)
    >>> "held at its end values" in str(w[0].message)
    True
    """
    note = road.horizon_note(T)
    if note:
        warnings.warn(note, RoadHorizonWarning, stacklevel=3)


class Road:
    """Base class of road profiles. Subclasses implement :meth:`z` and :meth:`zdot`."""

    #: Suggested simulation horizon, s.
    duration: float = 5.0

    def z(self, t: float | np.ndarray) -> np.ndarray:
        """Road height, m."""
        raise NotImplementedError

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        """Road height rate, m/s (the exact derivative of :meth:`z`)."""
        raise NotImplementedError

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.stack([self.z(t), self.zdot(t)])

    @property
    def feature_time(self) -> float:
        """Shortest time scale of the profile, s (a rise time, a bump, a period)."""
        return math.inf

    def horizon_note(self, T: float) -> str | None:
        """Why simulating ``[0, T]`` s on this road may mislead, or None (see SampledRoad)."""
        return None

    @property
    def label(self) -> str:
        """Short name for tables and legends."""
        return type(self).__name__.lower()

    @property
    def description(self) -> str:
        """Words for figure titles (``label`` is the short id of tables)."""
        return self.label


def label_words(label: str) -> str:
    """Words for a road's short label, for figure titles (``"isoC20"`` -> ISO 8608 C ...).

    Examples
    --------
    >>> label_words("isoC20"), label_words("two_bump"), label_words("my_road")
    ('ISO 8608 class C road at 20 m/s', 'two 5 cm bumps', 'my road')
    """
    m = re.fullmatch(r"iso([A-H])(\d+(?:\.\d+)?)", str(label))
    if m:
        return f"ISO 8608 class {m.group(1)} road at {m.group(2)} m/s"
    known = {"two_bump": "two 5 cm bumps", "bump": "a 5 cm bump", "step": "5 cm step"}
    return known.get(str(label), str(label).replace("_", " "))


def _cos_ramp(tau: np.ndarray) -> tuple[FloatArray, FloatArray]:
    """Smooth 0->1 ramp on tau in [0, 1] and its derivative d/dtau."""
    tau_c = np.clip(tau, 0.0, 1.0)
    inside = (tau > 0.0) & (tau < 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * tau_c)), np.where(
        inside, 0.5 * np.pi * np.sin(np.pi * tau_c), 0.0
    )


@dataclass(frozen=True)
class Step(Road):
    """Step of ``height`` m starting at ``t0`` s with a half-cosine rise over ``rise_time`` s."""

    height: float = 0.05
    t0: float = 0.5
    rise_time: float = 0.02
    duration: float = 5.0

    def __post_init__(self) -> None:
        check_real("step height", self.height, unit="m")
        check_nonnegative("step t0", self.t0, unit="s")
        rise = check_positive(
            "step rise_time",
            self.rise_time,
            unit="s",
            fix="A step needs a finite rise time; pass e.g. 0.02 s.",
        )
        _check_feature(f"step rise_time {rise:g} s", rise, "Pass a rise_time >= 0.001 s.")
        check_positive("step duration", self.duration, unit="s")

    def z(self, t: float | np.ndarray) -> np.ndarray:
        r, _ = _cos_ramp((np.asarray(t, dtype=float) - self.t0) / self.rise_time)
        return self.height * r

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        _, dr = _cos_ramp((np.asarray(t, dtype=float) - self.t0) / self.rise_time)
        return self.height * dr / self.rise_time

    @property
    def feature_time(self) -> float:
        return self.rise_time

    @property
    def label(self) -> str:
        return "step"

    @property
    def description(self) -> str:
        return f"{self.height * 100:g} cm step"


@dataclass(frozen=True)
class Bumps(Road):
    """One or more cosine bumps ``z = h/2 (1 - cos(2 pi (t - t_i)/length))``."""

    height: float = 0.05
    starts: tuple[float, ...] = (0.5,)
    length: float = 0.25
    duration: float = 5.0
    name: str = field(default="bump", compare=False)

    def __post_init__(self) -> None:
        check_real("bump height", self.height, unit="m")
        length = check_positive("bump length", self.length, unit="s")
        _check_feature(f"bump length {length:g} s", length, "Pass a length >= 0.001 s.")
        check_positive("bump duration", self.duration, unit="s")
        given: object = self.starts  # any object at run time, whatever the annotation says
        if isinstance(given, (str, bytes)) or not hasattr(given, "__iter__"):
            raise ParameterTypeError(
                f"bump starts must be a sequence of start times in s; received "
                f"{given!r}. Pass e.g. starts=(0.5, 3.0)."
            )
        starts = tuple(
            check_nonnegative(
                f"bump starts[{i}]",
                s,
                unit="s",
                fix="Pass finite start times >= 0, e.g. starts=(0.5, 3.0).",
            )
            for i, s in enumerate(self.starts)
        )
        if not starts:
            raise ParameterError(
                "bump starts must hold at least one start time in s; "
                "received none. Pass e.g. starts=(0.5,)."
            )
        ordered = sorted(starts)
        if any(b - a < self.length for a, b in zip(ordered, ordered[1:], strict=False)):
            raise ParameterError(
                f"bumps overlap: starts {', '.join(f'{v:g}' for v in starts)} s are closer "
                f"than the bump length {length:g} s. Space the starts by at least the length."
            )
        object.__setattr__(self, "starts", tuple(sorted(starts)))

    def _phase(self, t: float | np.ndarray) -> tuple[FloatArray, FloatArray]:
        t = np.asarray(t, dtype=np.float64)
        zs = np.zeros_like(t)
        dzs = np.zeros_like(t)
        w = 2.0 * np.pi / self.length
        for s in self.starts:
            inside = (t > s) & (t < s + self.length)
            zs = zs + np.where(inside, 0.5 * self.height * (1.0 - np.cos(w * (t - s))), 0.0)
            dzs = dzs + np.where(inside, 0.5 * self.height * w * np.sin(w * (t - s)), 0.0)
        return zs, dzs

    def z(self, t: float | np.ndarray) -> np.ndarray:
        return self._phase(t)[0]

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        return self._phase(t)[1]

    @property
    def feature_time(self) -> float:
        return self.length

    @property
    def label(self) -> str:
        return self.name

    @property
    def description(self) -> str:
        n = len(self.starts)
        return f"{'two' if n == 2 else n} {self.height * 100:g} cm bump{'s' if n > 1 else ''}"


@dataclass(frozen=True)
class Sine(Road):
    """Sinusoidal road ``z = amplitude sin(2 pi freq t + phase)``."""

    amplitude: float = 0.01
    freq: float = 1.5
    phase: float = 0.0
    duration: float = 5.0

    def __post_init__(self) -> None:
        check_real("sine amplitude", self.amplitude, unit="m")
        freq = check_positive("sine freq", self.freq, unit="Hz")
        _check_feature(f"sine freq {freq:g} Hz", 1.0 / freq, "Pass a freq <= 1000 Hz.")
        check_real("sine phase", self.phase, unit="rad")
        check_positive("sine duration", self.duration, unit="s")

    def z(self, t: float | np.ndarray) -> np.ndarray:
        w = 2 * np.pi * self.freq
        return self.amplitude * np.sin(w * np.asarray(t, np.float64) + self.phase)

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        w = 2 * np.pi * self.freq
        return self.amplitude * w * np.cos(w * np.asarray(t, np.float64) + self.phase)

    @property
    def feature_time(self) -> float:
        return 1.0 / self.freq

    @property
    def label(self) -> str:
        return f"sine{self.freq:g}Hz"

    @property
    def description(self) -> str:
        return f"{self.amplitude * 1e3:g} mm sine at {self.freq:g} Hz"


#: ISO 8608's band of spatial frequencies, cycles/m (wavelengths 91 m .. 0.35 m).
ISO8608_BAND: tuple[float, float] = (0.011, 2.83)

#: ISO 8608 geometric-mean displacement PSD at n0 = 0.1 cycles/m, m^3, by class.
ISO8608_GD0: dict[str, float] = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}


@dataclass(frozen=True, eq=False)
class ISO8608Road(Road):
    """Random road of ISO 8608 as a sum of cosines (the standard's harmonic method).

    ``z(x) = sum_i sqrt(2 Gd(n_i) dn) cos(2 pi n_i x + phi_i)`` with
    ``Gd(n) = Gd(n0) (n/n0)^-2``, ``x = speed t``, phases uniform on [0, 2 pi).

    The sum starts wherever its phases put it (class C, seed 0: 9.3 mm at 0.65 m/s), while
    the car starts at rest; so the profile is faded in over ``fade_in`` seconds by the
    raised cosine ``w(t) = (1 - cos(pi t / fade_in)) / 2``: ``z_f = w z`` and
    ``zdot_f = w' z + w zdot`` (exact), identical to the sum from ``fade_in`` on.
    """

    road_class: str = "C"
    speed: float = 20.0
    n_min: float = ISO8608_BAND[0]
    n_max: float = ISO8608_BAND[1]
    n_waves: int = 400
    seed: int = 0
    duration: float = 5.0
    fade_in: float = 1.0
    frequencies: np.ndarray = field(init=False, repr=False)
    amplitudes: np.ndarray = field(init=False, repr=False)
    phases: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.road_class, str) or self.road_class.upper() not in ISO8608_GD0:
            raise ParameterError(
                f"ISO 8608 road_class must be one of {sorted(ISO8608_GD0)}; received "
                f"{self.road_class!r}."
            )
        object.__setattr__(self, "road_class", self.road_class.upper())
        speed = check_positive("iso8608 speed", self.speed, unit="m/s")
        if speed > MAX_SPEED:
            raise ParameterError(
                f"iso8608 speed must be <= {MAX_SPEED:g} m/s (360 km/h, beyond any road "
                f"vehicle); received {speed:g} m/s. Pass a road speed in m/s (20 m/s is "
                "72 km/h)."
            )
        n_min = check_positive("iso8608 n_min", self.n_min, unit="cycles/m")
        n_max = check_positive("iso8608 n_max", self.n_max, unit="cycles/m")
        if n_max <= n_min:
            raise ParameterError(
                f"iso8608 n_max ({n_max:g}) must exceed n_min ({n_min:g}) cycles/m."
            )
        _check_feature(
            f"iso8608 n_max {n_max:g} cycles/m at {speed:g} m/s",
            1.0 / (n_max * speed),
            "Lower n_max (ISO 8608's is 2.83 cycles/m).",
        )
        if (
            isinstance(self.n_waves, bool)
            or not isinstance(self.n_waves, (int, np.integer))
            or not 2 <= self.n_waves <= MAX_WAVES
        ):
            raise ParameterError(
                f"iso8608 n_waves must be an integer from 2 to {MAX_WAVES} "
                f"(each wave costs every evaluation); received "
                f"{_plain(self.n_waves)}."
            )
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)):
            raise ParameterTypeError(
                f"iso8608 seed must be an integer; received {_plain(self.seed)}."
            )
        if self.seed < 0:
            raise ParameterError(
                f"iso8608 seed must be >= 0 (numpy's generators take "
                f"non-negative seeds); received {self.seed}."
            )
        check_positive("iso8608 duration", self.duration, unit="s")
        check_nonnegative("iso8608 fade_in", self.fade_in, unit="s")
        dn = (self.n_max - self.n_min) / self.n_waves
        n = self.n_min + dn * (np.arange(self.n_waves) + 0.5)
        gd = ISO8608_GD0[self.road_class] * (n / 0.1) ** -2.0
        rng = np.random.default_rng(self.seed)
        object.__setattr__(self, "frequencies", n * self.speed)  # Hz in time
        object.__setattr__(self, "amplitudes", np.sqrt(2.0 * gd * dn))
        object.__setattr__(self, "phases", rng.uniform(0.0, 2.0 * np.pi, self.n_waves))

    def _sums(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``z = sum a_i cos(2 pi f_i t + phi_i)`` and its exact derivative.

        On a uniform grid ``t_0 + h (b B + k)`` the phasor of wave ``i`` is the product
        of ``exp(j (2 pi f_i (t_0 + h b B) + phi_i))`` (block ``b``) and
        ``exp(j 2 pi f_i h k)`` (``k < B``): two correctly rounded factors, so no error
        accumulates, and the sums over the waves become one complex matrix product.
        """
        w = 2 * np.pi * self.frequencies
        flat = t.ravel()
        block = 256
        # uniform up to rounding: the grid t_0 + h k then differs from t by < 1e-9 h
        if flat.size <= block or not np.allclose(
            np.diff(flat),
            flat[1] - flat[0],
            rtol=1e-9,
            atol=1e-12 * float(np.max(np.abs(flat[[0, -1]]))),
        ):
            e = np.exp(1j * (w[:, None] * flat[None, :] + self.phases[:, None]))
            z, zd = self.amplitudes @ e.real, -((w * self.amplitudes) @ e.imag)
            return z.reshape(t.shape), zd.reshape(t.shape)
        h = flat[1] - flat[0]
        nb = -(-flat.size // block)
        starts = flat[0] + h * block * np.arange(nb)
        start = np.exp(1j * (starts[:, None] * w[None, :] + self.phases[None, :]))
        table = np.exp(1j * w[:, None] * (h * np.arange(block))[None, :])
        zc = (start * self.amplitudes) @ table  # (nb, block)
        zdc = (start * (w * self.amplitudes)) @ table
        n = flat.size
        return (zc.real.ravel()[:n].reshape(t.shape), (-zdc.imag).ravel()[:n].reshape(t.shape))

    def _faded(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        z, zd = self._sums(t)
        if self.fade_in > 0.0 and np.any(t < self.fade_in):
            w, dw = _cos_ramp(t / self.fade_in)
            z, zd = w * z, dw / self.fade_in * z + w * zd
        return z, zd

    def z(self, t: float | np.ndarray) -> np.ndarray:
        return self._faded(np.asarray(t, dtype=float))[0]

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        return self._faded(np.asarray(t, dtype=float))[1]

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        return np.stack(self._faded(np.asarray(t, dtype=float)))

    @property
    def feature_time(self) -> float:
        return 1.0 / (self.n_max * self.speed)

    @property
    def label(self) -> str:
        return f"iso{self.road_class}{self.speed:g}"

    @property
    def description(self) -> str:
        return f"ISO 8608 class {self.road_class} road at {self.speed:g} m/s"

    def _key(self) -> tuple[Any, ...]:
        # the constructor's arguments, read from the declaration (the waves follow from
        # them); a subclass's fields (wheel_roads.ISO8608Track's) join its key
        return tuple(getattr(self, f.name) for f in fields(self) if f.init)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ISO8608Road):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


def _plain(v: Any) -> str:
    """``repr`` without numpy's wrapper (``1.5``, not ``np.float64(1.5)``)."""
    return repr(v.item()) if isinstance(v, np.generic) else repr(v)


def _check_samples(
    t: Any, z: Any, *, source: str = "from_samples", where: Callable[[int], str] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """``(t, z)`` as float vectors fit for a spline, or a :class:`SignalError` in one line.

    ``source`` starts every message (the call, or the CSV file); ``where(i)`` names sample
    ``i`` (default ``"sample i"``; a CSV names its line).
    """
    where = where or (lambda i: f"sample {i}")
    arrays = []
    for what, v in (("t", t), ("z", z)):
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            unit = "times in s" if what == "t" else "heights in m"
            raise SignalError(
                f"{source} {what} must be numbers ({unit}); received {type(v).__name__} "
                f"{str(v)[:60]!r}. Pass a 1-D array of floats."
            ) from None
        arrays.append(arr)
    t_arr, z_arr = arrays
    if t_arr.ndim != 1 or t_arr.size < 4:
        raise SignalError(
            f"{source} t must be a 1-D array of at least 4 sample times (a cubic spline); "
            f"received shape {t_arr.shape}. Pass times in s and heights in m, 4 or more."
        )
    if z_arr.shape != t_arr.shape:
        raise SignalError(
            f"{source} z must have the shape of t {t_arr.shape}; received {z_arr.shape}. "
            "Pass one height in m per time."
        )
    for what, arr, unit in (("t", t_arr, "s"), ("z", z_arr, "m")):
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.argmax(bad))
            raise SignalError(
                f"{source} {what} has {int(bad.sum())} NaN or inf value(s), first at "
                f"{where(i)} ({arr[i]:g}); expected finite values in {unit}. Fill or drop "
                "them first."
            )
    step = np.diff(t_arr)
    if np.any(step <= 0):
        i = int(np.argmax(step <= 0))
        a, b = float(t_arr[i]), float(t_arr[i + 1])
        how = (
            f"repeats t = {b:g} s of {where(i)}; drop one of the two"
            if a == b
            else f"has t = {b:g} s, before {a:g} s at {where(i)}; sort the samples by t"
        )
        raise SignalError(
            f"{source} t must be strictly increasing (time in s); {where(i + 1)} {how}."
        )
    return t_arr, z_arr


@dataclass(frozen=True, eq=False)
class SampledRoad(Road):
    """Road from samples, interpolated by a C2 cubic spline (``zdot`` is its derivative).

    Outside the sampled range the road is held at its end values with ``zdot = 0``.
    """

    t: np.ndarray
    z_samples: np.ndarray
    name: str = "samples"
    spline: Any = field(init=False, repr=False)

    def __post_init__(self) -> None:
        t, z = _check_samples(self.t, self.z_samples)
        if not isinstance(self.name, str):
            raise ParameterTypeError(
                f"from_samples name must be a str (a label); received {_plain(self.name)}."
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "z_samples", z)
        object.__setattr__(self, "spline", CubicSpline(t, z, bc_type="natural"))
        object.__setattr__(self, "duration", float(t[-1]))

    def horizon_note(self, T: float) -> str | None:
        lo, hi = float(self.t[0]), float(self.t[-1])
        if lo <= 0.0 and hi >= T:
            return None
        return (
            f"road {self.name!r} has samples from {lo:g} s to {hi:g} s, but the run covers "
            f"0 to {T:g} s; outside its samples the road is held at its end values "
            "(zdot = 0). Shorten T or supply samples over the whole run."
        )

    def z(self, t: float | np.ndarray) -> np.ndarray:
        tc = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return np.asarray(self.spline(tc), dtype=float)

    def zdot(self, t: float | np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        return np.where(inside, self.spline(np.clip(t, self.t[0], self.t[-1]), 1), 0.0)

    @property
    def feature_time(self) -> float:
        # the sample spacing, but not below MIN_FEATURE_TIME: a 10 kHz log would otherwise
        # bound the solver to microsecond steps for detail the tyre does not pass on
        return max(float(np.min(np.diff(self.t))), MIN_FEATURE_TIME)

    @property
    def label(self) -> str:
        return self.name


# ---- factories ---------------------------------------------------------------------------
def step(
    height: float = 0.05, t0: float = 0.5, rise_time: float = 0.02, duration: float = 5.0
) -> Step:
    """Step road: the paper's "unit step" scaled to a physical kerb.

    Parameters
    ----------
    height : float
        Step height, m (default 0.05: a 5 cm kerb; the paper's 1 m "unit" step would
        exceed any suspension travel).
    t0 : float
        Start time, s.
    rise_time : float
        Half-cosine rise time, s (default 0.02: a 5 cm kerb taken at about 5 m/s
        with a 0.1 m tyre contact patch).
    duration : float
        Suggested horizon, s.

    Examples
    --------
    >>> r = step()
    >>> float(r.z(1.0)), float(r.zdot(1.0))
    (0.05, 0.0)
    """
    return Step(height, t0, rise_time, duration)


def bump(
    height: float = 0.05, t0: float = 0.5, length: float = 0.25, duration: float = 5.0
) -> Bumps:
    """A single cosine bump ``z = h/2 (1 - cos(2 pi (t - t0)/length))``.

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

    Examples
    --------
    >>> round(float(bump().z(0.625)), 6)
    0.05
    """
    return Bumps(height, (t0,), length, duration, name="bump")


def two_bump(
    height: float = 0.05,
    starts: tuple[float, float] = (0.5, 3.0),
    length: float = 0.25,
    duration: float = 5.0,
) -> Bumps:
    """The paper's two-bump road (Figs. 3, 5): 5 cm cosine bumps, 0.25 s long, at 0.5 and 3 s.

    Parameters
    ----------
    height : float
        Height of each bump, m.
    starts : tuple of float
        Start times, s.
    length : float
        Duration of each bump, s.
    duration : float
        Suggested horizon, s.

    Examples
    --------
    >>> r = two_bump()
    >>> round(float(r.z(3.125)), 6), float(r.z(2.0))
    (0.05, 0.0)
    """
    return Bumps(height, starts, length, duration, name="two_bump")  # Bumps checks starts


def sine(
    amplitude: float = 0.01, freq: float = 1.5, phase: float = 0.0, duration: float = 5.0
) -> Sine:
    """Sinusoidal road ``z = amplitude sin(2 pi freq t + phase)``.

    Parameters
    ----------
    amplitude : float
        Amplitude, m.
    freq : float
        Frequency, Hz (> 0).
    phase : float
        Phase at t = 0, rad.
    duration : float
        Suggested horizon, s.

    Examples
    --------
    >>> float(sine(0.01, 1.0).zdot(0.0)) == 0.01 * 2 * 3.141592653589793
    True
    """
    return Sine(amplitude, freq, phase, duration)


def iso8608(
    road_class: str = "C",
    speed: float = 20.0,
    *,
    duration: float = 5.0,
    seed: int = 0,
    n_min: float = ISO8608_BAND[0],
    n_max: float = ISO8608_BAND[1],
    n_waves: int = 400,
    fade_in: float = 1.0,
) -> ISO8608Road:
    """Random road of ISO 8608 class ``road_class`` driven at ``speed`` m/s.

    Parameters
    ----------
    road_class : str
        "A" (very good) .. "H" (very poor); Gd(n0) = 16e-6 * 4^i m^3 at n0 = 0.1 cycles/m.
    speed : float
        Vehicle speed, m/s.
    duration : float
        Suggested horizon, s.
    seed : int
        Seed of the random phases: the same seed gives the same road.
    n_min, n_max : float
        Spatial-frequency band, cycles/m (default: ISO 8608's 0.011 .. 2.83).
    n_waves : int
        Number of cosines.
    fade_in : float
        Raised-cosine fade-in, s (the car starts at rest on a level road; 0 for the raw
        sum, which starts at its own height and rate).

    Examples
    --------
    >>> r = iso8608("C", 20.0, seed=1)
    >>> bool(np.allclose(r.z([0.1, 0.2]), iso8608("C", 20.0, seed=1).z([0.1, 0.2])))
    True
    """
    return ISO8608Road(road_class, speed, n_min, n_max, n_waves, seed, duration, fade_in)


def _decode(data: bytes, shown: str) -> str:
    """Text of a road CSV: UTF-8 (with or without BOM) or UTF-16 (BOM, or ASCII in UTF-16)."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        encodings = ["utf-16"]
    elif b"\x00" in data:
        # UTF-16 without a BOM (ASCII: every other byte zero) or a binary file
        even, odd = data[0::2], data[1::2]
        encodings = (
            ["utf-16-le"]
            if len(data) % 2 == 0 and not odd.strip(b"\x00")
            else ["utf-16-be"]
            if len(data) % 2 == 0 and not even.strip(b"\x00")
            else []
        )
        if not encodings:
            raise SignalError(
                f"road CSV {shown} is a binary file (byte {data.index(0)} is NUL), not text; "
                f"{_CSV_EXPECTED}. Export the road as CSV text."
            )
    else:
        encodings = ["utf-8-sig"]
    try:
        return data.decode(encodings[0])
    except UnicodeDecodeError as exc:
        raise SignalError(
            f"road CSV {shown} is not {encodings[0].upper().replace('-SIG', '')} text (byte "
            f"{exc.start} is 0x{data[exc.start]:02x}); {_CSV_EXPECTED}. Save it as UTF-8 "
            "CSV."
        ) from None


def _read_csv(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray]:
    """``(t, z)`` of a road CSV file, or one :class:`SignalError` line saying what is wrong."""
    import pandas as pd

    shown = repr(os.fspath(path))
    if os.path.isdir(path):
        raise SignalError(
            f"road CSV {shown} is a folder, not a file; pass the path of a CSV "
            f"file ({_CSV_EXPECTED})."
        )
    try:
        size, data = os.path.getsize(path), b""
        if size <= MAX_CSV_BYTES:
            with open(path, "rb") as fh:
                # a bounded read: a device such as /dev/zero reports size 0 and never ends
                data = fh.read(MAX_CSV_BYTES + 1)
            size = max(len(data), size)
        if size > MAX_CSV_BYTES:
            raise SignalError(
                f"road CSV {shown} is {'over ' if size == len(data) else ''}"
                f"{size / 2**20:.1f} MiB, past the {MAX_CSV_BYTES >> 20} MiB limit of a road "
                f"file; resample the road to at most {MAX_SAMPLES:,} samples (1 kHz is ample "
                "for a car)."
            )
    except FileNotFoundError:
        raise SignalError(
            f"road CSV file {shown} not found; pass the path of an existing file ({_CSV_EXPECTED})."
        ) from None
    except OSError as exc:
        raise SignalError(
            f"road CSV {shown} cannot be read ({exc.strerror}); pass a readable file."
        ) from None
    text = _decode(data, shown)
    if not text.strip():
        raise SignalError(f"road CSV {shown} is empty ({size} bytes); {_CSV_EXPECTED}.")
    try:
        # fast path: a clean file parses to numbers in its own lines (line = index + 2)
        df = pd.read_csv(io.StringIO(text), skip_blank_lines=False, skipinitialspace=True)
        df.columns = [str(c).strip() for c in df.columns]
        if (
            {"t", "z"} <= set(df.columns)
            and 4 <= len(df) <= MAX_SAMPLES
            and all(df[c].dtype.kind in "if" for c in ("t", "z"))
            and np.isfinite(df[["t", "z"]].to_numpy(float)).all()
        ):
            lines = df.index.to_numpy() + 2
            return _check_samples(
                df["t"].to_numpy(float),
                df["z"].to_numpy(float),
                source=f"road CSV {shown}:",
                where=lambda i: f"line {int(lines[i])}",
            )
        # otherwise every cell as text: an empty cell, 'nan' and 'abc' each get a message
        df = pd.read_csv(
            io.StringIO(text),
            dtype=str,
            keep_default_na=False,
            skip_blank_lines=False,
            skipinitialspace=True,
        )
    except pd.errors.EmptyDataError:
        raise SignalError(f"road CSV {shown} has no header line; {_CSV_EXPECTED}.") from None
    except pd.errors.ParserError as exc:
        detail = str(exc).strip().splitlines()[-1].replace("C error: ", "")
        raise SignalError(
            f"road CSV {shown} is not a table ({detail}); "
            f"{_CSV_EXPECTED}. Give every line the header's columns."
        ) from None
    df.columns = [str(c).strip() for c in df.columns]
    missing = {"t", "z"} - set(df.columns)
    if missing:
        hint = (
            " (its separator is not a comma: separate the columns with ',')"
            if len(df.columns) == 1 and any(c in df.columns[0] for c in ";\t ")
            else ""
        )
        raise SignalError(
            f"road CSV {shown} lacks column(s) {sorted(missing)}; it has "
            f"{list(df.columns)}{hint}. Write a header line 't,z' (s, m)."
        )
    df = df[["t", "z"]]
    # blank lines keep their place (line = index + 2) but carry no sample
    df = df[(df["t"].str.strip() != "") | (df["z"].str.strip() != "")]
    if df.empty:
        raise SignalError(f"road CSV {shown} has a header but no rows; {_CSV_EXPECTED}.")
    if len(df) > MAX_SAMPLES:
        raise SignalError(
            f"road CSV {shown} has {len(df):,} rows, over the limit of {MAX_SAMPLES:,} "
            "samples; resample the road (1 kHz is ample for a car)."
        )
    cols = {}
    for col, unit in (("t", "s"), ("z", "m")):
        cells = df[col].str.strip()
        num = pd.to_numeric(cells, errors="coerce")
        bad = ~np.isfinite(num.to_numpy(float))
        if bad.any():
            k = int(np.argmax(bad))
            cell = cells.iloc[k]
            # 'abc' does not parse (NaN by coercion); 'nan' and 'inf' parse but are not finite
            what = (
                "is empty"
                if not cell
                else f"holds {cell!r}, not a number"
                if pd.isna(num.iloc[k]) and cell.lower().lstrip("+-") != "nan"
                else f"holds {cell!r}, not a finite number"
            )
            raise SignalError(
                f"road CSV {shown}, line {int(df.index[k]) + 2} of the file: column {col} "
                f"{what}; expected {'the time' if col == 't' else 'the road height'} in "
                f"{unit}. Fix or delete that line."
            )
        cols[col] = num.to_numpy(float)
    if len(df) < 4:
        raise SignalError(
            f"road CSV {shown} has {len(df)} sample row(s); a road needs at least 4 (a cubic "
            "spline through t in s, z in m). Add rows."
        )
    lines = df.index.to_numpy() + 2
    return _check_samples(
        cols["t"], cols["z"], source=f"road CSV {shown}:", where=lambda i: f"line {int(lines[i])}"
    )


def from_samples(t: Any, z: Any = None, *, name: str = "samples") -> SampledRoad:
    """Road from samples ``(t, z)`` or from a CSV file with columns ``t, z`` (s, m).

    Parameters
    ----------
    t : array_like or str or os.PathLike
        Sample times, s, strictly increasing (at least 4); or the path of a CSV file with
        a header containing ``t`` and ``z`` (UTF-8, or UTF-16; at most
        :data:`MAX_CSV_BYTES` bytes and :data:`MAX_SAMPLES` rows; blank lines are skipped).
    z : array_like, optional
        Heights, m (not given when ``t`` is a path).
    name : str
        Label.

    Raises
    ------
    SignalError
        A missing, empty, binary or oversized file, a header without ``t`` and ``z``, an
        empty or non-numeric cell (its line is named), NaN or inf, times not strictly
        increasing (unsorted or repeated), fewer than 4 samples. The message says what
        was received, what a road file holds and how to fix it.

    Examples
    --------
    >>> r = from_samples([0, 1, 2, 3], [0, 0.01, 0.0, 0.0])
    >>> round(float(r.z(1.0)), 6)
    0.01
    """
    if isinstance(t, (str, os.PathLike)):
        if z is not None:
            raise SignalError(
                "from_samples reads z from the CSV file when t is a path; "
                "received z too. Pass from_samples(path) or from_samples(t, z)."
            )
        tt, zz = _read_csv(t)
        return SampledRoad(
            tt, zz, name=name if name != "samples" else os.path.basename(os.fspath(t))
        )
    if z is None:
        raise SignalError("from_samples needs z when t is an array; pass from_samples(t, z).")
    return SampledRoad(t, z, name=name)
