"""The equations of the system, written once as plain scalar functions.

Every function here is ordinary Python (python-control blocks call it directly)
and is also registered with numba (``register_jitable``) so that the batch
kernel in :mod:`suspension_ctrl.batch` compiles the very same code. Keep them
scalar, use :mod:`math` only, and pass parameters as floats.

Conventions (paper, eq. 5): ``x1 = xs - xsr`` (m), ``x2 = xs'`` (m/s),
``x3 = xu - xur`` (m), ``x4 = xu'`` (m/s).

Sliding surfaces ``sigma = s(d) + x2 + c4 x4`` on the displacement ``d = x1 + m3 x3``
(the paper's surfaces are ``m3 = c4 = 0``: ``sigma = s(x1) + x2``). The shape ``s`` is
coded by a family number and three coefficients ``(S, b, c)``:

* ``SURF_LINEAR`` (0): ``s = S d`` (eq. 13);
* ``SURF_TANH`` (1): ``s = S d + (b - S) c tanh(d / c)``: slope ``b`` near
  ``d = 0`` falling to ``S`` for ``|d| >> c``;
* ``SURF_CUBIC`` (2): ``s = S d + b d^3``: slope rising with ``|d|``.

Along the plant (``x2' = (-Fs - Fd + u)/ms - g``, ``x4' = (Fs + Fd - Ft - u)/mu``)
``sigma' = kappa + g_s u + e`` with the kinematic part ``kappa = s'(d) (x2 + m3 x4)``
(:func:`sliding_variable`), the input gain ``g_s = 1/ms - c4/mu`` (:func:`surface_gain`)
and ``e`` the rest (spring, damper, tyre and gravity over the masses), which the
observer estimates. The law and the observer read ``kappa`` and ``g_s``.

Observer gains ``p(sigma) = l1 sigma + l3 sigma^3`` (eq. 29).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, TypeVar

from numba.extending import register_jitable

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    FloatArray = NDArray[np.float64]
    # the arithmetic-only functions also run elementwise on arrays (one value per design)
    Real = TypeVar("Real", float, NDArray[np.float64])

# The parameter tuples of :func:`hardware_loop_rhs` (its docstring names the fields) and
# what it returns.
PlantTuple = tuple[float, float, float, float, float, float, float, float, float]
LawTuple = tuple[int, float, float, float, float, float, float, float, float, float, float, int]
ActuatorTuple = tuple[float, ...]
#: A surface's coefficients ``(S, b, c, m3, c4)`` (its code after ``kind``).
SurfaceTuple = tuple[float, float, float, float, float]
HardwareRates = tuple[float, float, float, float, float, float, float, float, float, float]

__all__ = [
    "SURF_LINEAR",
    "SURF_TANH",
    "SURF_CUBIC",
    "spring_force",
    "spring_stiffness",
    "tyre_static_deflection",
    "damper_coefficient",
    "NO_CONTACT",
    "tyre_force",
    "stop_force",
    "contact_state",
    "plant_rhs",
    "plant_outputs",
    "dynamic_tyre_force",
    "surface_value",
    "surface_slope",
    "surface_value_slope",
    "surface_gain",
    "wheel_acceleration",
    "lumped_uncertainty",
    "sliding_variable",
    "gain_value",
    "gain_slope",
    "sat",
    "control_law",
    "smc_force",
    "observer_estimate",
    "observer_law",
    "observer_rate",
    "smc_terms",
    "loop_rhs_cs",
    "actuator_force",
    "hardware_loop_rhs",
    "loop_rhs",
    "clip",
    "first_order_rate",
    "relief_pressure",
    "hydraulic_rates",
    "valve_flow_term",
    "supply_power",
    "valve_saturated",
    "actuator_power",
    "force_loop",
    "white_noise",
    "sensor_reading",
    "estimator_step",
    "sampled_gain_value",
    "hold_factor",
    "observer_hold_step",
    "force_average_coefficients",
    "interval_force",
    "smc_sample",
    "digital_step",
    "clipped_damping",
    "clipped_force",
    "variable_damping",
    "variable_damper_rate",
    "damper_force",
    "ACT_MR",
    "MR_N_PARAMS",
    "bouc_wen_rate",
    "mr_damper_force",
    "clipped_optimal_voltage",
    "mr_damper_step",
]

SURF_LINEAR = 0
SURF_TANH = 1
SURF_CUBIC = 2

#: The plant's contact options ``(unilateral, travel_max, k_stop, k3_stop)`` of today's
#: model (eq. 2): a tyre that also pulls (0) and no end stops (``travel_max = inf``);
#: :data:`~suspension_ctrl.params.CONTACT_PARAMS` declares them.
NO_CONTACT = (0.0, math.inf, 0.0, 0.0)
#: A contact option tuple ``(unilateral, travel_max m, k_stop N/m, k3_stop N/m^3)``.
ContactTuple = tuple[float, float, float, float]


#: A corner's parameters ``(mu, k1s, k2s, kt, ct, delta0, xur, lift, travel_max, k_stop,
#: k3_stop)`` (kg, N/m, N/m^3, N/m, N s/m, m, m, -, m, N/m, N/m^3): the quarter car's
#: without the sprung mass (the body carries it); ``delta0`` and ``xur`` are the static
#: spring and tyre deflections under the corner's static load.
# (not in __all__: a tuple alias, which autodoc cannot render as a class)
CornerTuple = tuple[float, float, float, float, float, float, float, float, float, float, float]


@register_jitable
def spring_force(d: Real, k1s: Real, k2s: Real) -> Real:
    """Spring force, N, for deflection ``d = xs - xu`` (m): ``k1s d + k2s d^3``."""
    return k1s * d + k2s * d * d * d


@register_jitable
def spring_stiffness(d: Real, k1s: Real, k2s: Real) -> Real:
    """Tangent stiffness ``d(spring_force)/dd = k1s + 3 k2s d^2``, N/m."""
    return k1s + 3.0 * k2s * d * d


@register_jitable
def tyre_static_deflection(ms: Real, mu: Real, kt: Real, g: Real) -> Real:
    """Static tyre deflection ``x_ur = -(ms + mu) g / kt``, m (eq. 3, with ``m_s`` for the
    paper's undefined ``m_sm``)."""
    return -(ms + mu) * g / kt


@register_jitable
def damper_coefficient(t: float, c0: float, amplitude: float, freq: float, phase: float) -> float:
    """``cs(t) = c0 (1 + amplitude sin(2 pi freq t + phase))``, N s/m."""
    return c0 * (1.0 + amplitude * math.sin(2.0 * math.pi * freq * t + phase))


@register_jitable
def tyre_force(
    x3: float, x4: float, z: float, zdot: float, kt: float, ct: float, xur: float, lift: float
) -> float:
    """Force of the tyre on the wheel, N, positive downwards (static load included).

    ``kt (x3 + xur - z) + ct (x4 - zdot)``: at rest it is ``kt xur = -(ms + mu) g``, the
    road pushing the car up. The contact force the road gives is its negative,
    ``N = kt (z - x3) + ct (zdot - x4) + (ms + mu) g``. With ``lift != 0`` (the unilateral
    tyre) the tyre can only push, ``N = max(0, ...)``: where the sum would pull the wheel
    down, the wheel is off the road and the force is 0 (lift-off, flight, landing).
    With ``lift = 0`` it is eq. (2)'s linear tyre, which also pulls. The law switches where
    ``N`` reaches 0, which with tyre damping ``ct`` is a little before the tyre's
    undeformed radius leaves the road (the damper cannot pull either).
    """
    f = kt * (x3 + xur - z) + ct * (x4 - zdot)
    # a select, not a branch: the lane loops stay vectorised; lift = 0 returns eq. (2)'s f
    return min(f, 0.0) if lift != 0.0 else f


@register_jitable
def dynamic_tyre_force(
    x3: float, x4: float, z: float, zdot: float, corner: CornerTuple, in_flight: float
) -> float:
    """The dynamic part of the tyre's contact force, N: ``-(kt (x3 - z) + ct (x4 - zdot))``.

    Positive when the tyre carries more than its static load; zero at rest. With the
    unilateral tyre (``lift != 0``) in flight (:func:`tyre_force` is 0) it is
    ``in_flight``, the caller's expression for minus the static load (N): the quarter
    car's ``-(ms + mu) g``, a corner's ``kt xur``. One expression for
    :func:`plant_outputs` and :func:`corner_outputs`; ``corner`` as :data:`CornerTuple`.
    """
    mu, k1s, k2s, kt, ct, delta0, xur, lift, travel_max, k_stop, k3_stop = corner
    if lift != 0.0 and tyre_force(x3, x4, z, zdot, kt, ct, xur, lift) == 0.0:
        return in_flight
    return -(kt * (x3 - z) + ct * (x4 - zdot))


@register_jitable
def stop_force(travel: float, travel_max: float, k_stop: float, k3_stop: float) -> float:
    """Force of the bump and rebound stops, N, in the sign of the spring's force.

    Past ``+-travel_max`` (m, of the travel ``d = x1 - x3`` from the static position) a
    progressive spring ``k_stop e + k3_stop e^3`` acts on the excess ``e = d - travel_max``
    (rebound, ``d > 0``) or ``e = d + travel_max`` (bump, ``d < 0``); inside it is 0, and
    ``travel_max = inf`` is no stops (exactly 0.0: python-control's plant is today's bit
    for bit; the compiled kernels' fastmath may regroup the sum to within rounding).
    Like :func:`spring_force`, positive pulls the body down (it resists extension).
    """
    e = max(travel - travel_max, 0.0) + min(travel + travel_max, 0.0)
    return k_stop * e + k3_stop * e * e * e


@register_jitable
def contact_state(
    x1: float,
    x3: float,
    x4: float,
    z: float,
    zdot: float,
    kt: float,
    ct: float,
    xur: float,
    lift: float,
    travel_max: float,
) -> int:
    """Which contact law is active: 1 (wheel in flight) + 2 (rebound stop) + 4 (bump stop).

    The plant's forces have kinks where this changes (:func:`tyre_force` reaching 0,
    :func:`stop_force`'s travel reaching ``+-travel_max``); the batch engine redoes a step
    across which it changes in substeps, as for ``|sigma| = phi``.
    """
    d = x1 - x3
    fly = 1 if (lift != 0.0 and tyre_force(x3, x4, z, zdot, kt, ct, xur, lift) == 0.0) else 0
    return fly + (2 if d > travel_max else 0) + (4 if d < -travel_max else 0)


@register_jitable
def plant_rhs(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    u: float,
    z: float,
    zdot: float,
    cs: float,
    ms: float,
    mu: float,
    k1s: float,
    k2s: float,
    kt: float,
    ct: float,
    g: float,
    delta0: float,
    xur: float,
    lift: float = 0.0,
    travel_max: float = math.inf,
    k_stop: float = 0.0,
    k3_stop: float = 0.0,
) -> tuple[float, float, float, float]:
    """State derivative of the quarter car, from Newton's laws (1)-(2).

    Not the paper's eq. (12): its ``+(ms/mu)(f + g_r)`` has the wrong sign. The force
    that spring and damper put on the wheel is the opposite of the one on the body,
    ``-ms (f + g_r)``, so ``x4' = -(ms/mu)(f + g_r) - (u + kt(x3 + xur - z)
    + ct(x4 - zdot) + mu g_r)/mu``. With that sign ``x = 0`` is an equilibrium.

    The contact options (:data:`NO_CONTACT` by default, today's model): ``lift != 0`` the
    unilateral tyre (:func:`tyre_force`), ``travel_max`` (m), ``k_stop`` (N/m) and
    ``k3_stop`` (N/m^3) the end stops (:func:`stop_force`), which act between body and
    wheel beside the spring.

    Returns ``(x1', x2', x3', x4')`` in (m/s, m/s^2, m/s, m/s^2).
    """
    # the force sum is written once, in corner_rhs (the half and full cars' corner): the
    # quarter car is one corner under its own body, with no anti-roll bar
    corner = (mu, k1s, k2s, kt, ct, delta0, xur, lift, travel_max, k_stop, k3_stop)
    f_body, a_u = corner_rhs(x1, x2, x3, x4, u, z, zdot, cs, 0.0, corner, g)
    return x2, f_body / ms - g, x4, a_u


@register_jitable
def plant_outputs(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    u: float,
    z: float,
    zdot: float,
    cs: float,
    ms: float,
    mu: float,
    k1s: float,
    k2s: float,
    kt: float,
    ct: float,
    g: float,
    delta0: float,
    xur: float,
    lift: float = 0.0,
    travel_max: float = math.inf,
    k_stop: float = 0.0,
    k3_stop: float = 0.0,
) -> tuple[float, float, float]:
    """``(body_acc m/s^2, susp_travel m, tyre_force N)``.

    ``tyre_force`` is the dynamic part of the tyre's contact force, positive when the
    tyre carries more than its static load ``(ms + mu) g``; it is zero at rest. With the
    unilateral tyre (``lift != 0``) it is ``-(ms + mu) g`` in flight (no contact force).
    The contact options as in :func:`plant_rhs`.
    """
    corner = (mu, k1s, k2s, kt, ct, delta0, xur, lift, travel_max, k_stop, k3_stop)
    f_body, _ = corner_rhs(x1, x2, x3, x4, u, z, zdot, cs, 0.0, corner, g)
    # in flight the dynamic part is minus the static load, here the reducer's own
    # expression for it (so that the flight test is exact), not the corner's kt xur
    tyre = dynamic_tyre_force(x3, x4, z, zdot, corner, -(ms + mu) * g)
    return f_body / ms - g, x1 - x3, tyre


@register_jitable
def surface_value(kind: int, S: float, b: float, c: float, d: float) -> float:
    """``s(d)`` in m/s for the surface family ``kind`` with coefficients ``(S, b, c)``."""
    if kind == 0:
        return S * d
    elif kind == 1:
        return S * d + (b - S) * c * math.tanh(d / c)
    else:
        return S * d + b * d * d * d


@register_jitable
def surface_slope(kind: int, S: float, b: float, c: float, d: float) -> float:
    """``ds/dd`` in 1/s for the surface family ``kind``."""
    if kind == 0:
        return S
    elif kind == 1:
        th = math.tanh(d / c)
        return S + (b - S) * (1.0 - th * th)  # sech^2 without overflow for large |d|
    else:
        return S + 3.0 * b * d * d


@register_jitable
def surface_value_slope(kind: int, S: float, b: float, c: float, d: float) -> tuple[float, float]:
    """``(s(d), s'(d))`` with one transcendental call (``sech^2 = 1 - tanh^2``)."""
    if kind == 0:
        return S * d, S
    elif kind == 1:
        th = math.tanh(d / c)
        return S * d + (b - S) * c * th, S + (b - S) * (1.0 - th * th)
    else:
        return S * d + b * d * d * d, S + 3.0 * b * d * d


@register_jitable
def surface_gain(gm: Real, gmu: Real, c4: Real) -> Real:
    """The surface's input gain ``g_s = 1/ms - c4/mu``, 1/kg, from ``gm = 1/ms`` and
    ``gmu = 1/mu`` (of the belief for a controller).

    ``u`` enters ``x2'`` with ``1/ms`` and ``x4'`` with ``-1/mu``, so it enters
    ``sigma' = ... + x2' + c4 x4'`` with ``1/ms - c4/mu``; ``gm`` itself when ``c4 = 0``.
    """
    return gm - c4 * gmu


@register_jitable
def wheel_acceleration(body_acc: Real, tyre_force: Real, ms: Real, mu: Real) -> Real:
    """The wheel's acceleration ``x4'`` (m/s^2) from the body's and the dynamic tyre force.

    Newton on the whole car: the dynamic tyre force (``tyre_force`` of
    :func:`plant_outputs`, N) is the only force that moves it (spring, damper and
    actuator are internal, gravity is balanced by the static load), so
    ``ms x2' + mu x4' = tyre_force``; ``ms, mu`` the true masses, kg.
    """
    return (tyre_force - ms * body_acc) / mu


@register_jitable
def lumped_uncertainty(
    body_acc: Real, wheel_acc: Real, u: Real, gm: Real, gmu: Real, c4: Real
) -> Real:
    """The lumped uncertainty ``e = sigma' - kappa - g_s u`` (m/s^2) the observer
    estimates, from the true accelerations.

    ``sigma = s(d) + x2 + c4 x4`` gives ``sigma' = kappa + x2' + c4 x4'``, so ``e = x2' +
    c4 x4' - g_s u`` with the believed input gain ``g_s = gm - c4 gmu``
    (:func:`surface_gain`; ``gm, gmu`` the belief's ``1/ms, 1/mu`` in 1/kg, ``u`` the
    applied force in N, the accelerations in m/s^2). The paper's surfaces (``c4 = 0``)
    give its eq. (17), ``e = x2' - gm u``.
    """
    return body_acc + c4 * wheel_acc - surface_gain(gm, gmu, c4) * u


@register_jitable
def sliding_variable(
    kind: int,
    S: float,
    b: float,
    c: float,
    m3: float,
    c4: float,
    x1: float,
    x2: float,
    x3: float,
    x4: float,
) -> tuple[float, float]:
    """``(sigma, kappa)``: the sliding variable ``s(d) + x2 + c4 x4`` (m/s) on ``d = x1 +
    m3 x3`` and its kinematic rate ``kappa = s'(d) (x2 + m3 x4)`` (m/s^2).

    With ``m3 = c4 = 0`` (the paper's surfaces) they are ``s(x1) + x2`` and ``s'(x1) x2``
    exactly (adding ``0.0 * x`` changes no bit).
    """
    s, sprime = surface_value_slope(kind, S, b, c, x1 + m3 * x3)
    return s + x2 + c4 * x4, sprime * (x2 + m3 * x4)


@register_jitable
def gain_value(l1: float, l3: float, sigma: float) -> float:
    """Observer gain function ``p(sigma) = l1 sigma + l3 sigma^3``, m/s^2 (eq. 29)."""
    return l1 * sigma + l3 * sigma * sigma * sigma


@register_jitable
def gain_slope(l1: float, l3: float, sigma: float) -> float:
    """``dp/dsigma = l1 + 3 l3 sigma^2``, 1/s."""
    return l1 + 3.0 * l3 * sigma * sigma


@register_jitable
def sat(v: float) -> float:
    """Unit saturation ``max(-1, min(1, v))``."""
    if v > 1.0:
        return 1.0
    if v < -1.0:
        return -1.0
    return v


@register_jitable
def control_law(
    sigma: float,
    kappa: float,
    ehat: float,
    K: float,
    kst: float,
    phi: float,
    gm: float,
    u_max: float,
) -> float:
    """``u = u_eq + u_n + u_s`` (N) given ``sigma`` (m/s) and its kinematic rate ``kappa``
    (m/s^2, :func:`sliding_variable`; ``s'(x1) x2`` for the paper's surfaces).

    ``u_eq = -(kappa + K sigma)/gm`` (eq. 20 for a general surface), ``u_n = -ehat/gm``
    (eq. 22), ``u_s = -(kst/gm) sat(sigma/phi)``: eq. (27) needs the ``1/gm`` for eq. (28)
    to hold. ``gm`` is the surface's believed input gain (:func:`surface_gain`, 1/kg).
    Clipped to ``|u| <= u_max`` (``inf`` for no limit).
    """
    u = -(kappa + K * sigma + ehat + kst * sat(sigma / phi)) / gm
    if u > u_max:
        u = u_max
    elif u < -u_max:
        u = -u_max
    return u


@register_jitable
def smc_force(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    ehat: float,
    kind: int,
    S: float,
    b: float,
    c: float,
    m3: float,
    c4: float,
    K: float,
    kst: float,
    phi: float,
    gm: float,
    u_max: float,
) -> tuple[float, float]:
    """Sliding-mode control force, N, and the sliding variable, m/s (eq. 26).

    Returns ``(u, sigma)``; see :func:`control_law` (``gm`` the surface's input gain).
    """
    sigma, kappa = sliding_variable(kind, S, b, c, m3, c4, x1, x2, x3, x4)
    u = control_law(sigma, kappa, ehat, K, kst, phi, gm, u_max)
    return u, sigma


@register_jitable
def observer_estimate(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    dhat: float,
    kind: int,
    S: float,
    b: float,
    c: float,
    m3: float,
    c4: float,
    l1: float,
    l3: float,
) -> float:
    """Estimate of the lumped uncertainty ``ehat = dhat + p(sigma)``, m/s^2 (eq. 29)."""
    sigma, _kappa = sliding_variable(kind, S, b, c, m3, c4, x1, x2, x3, x4)
    return dhat + gain_value(l1, l3, sigma)


@register_jitable
def observer_law(
    sigma: float, kappa: float, ehat: float, u: float, l1: float, l3: float, gm: float
) -> float:
    """``dhat' = -p'(sigma) (kappa + ehat + gm u)`` (m/s^3) given ``sigma`` and ``kappa``
    (:func:`sliding_variable`) and the surface's input gain ``gm`` (:func:`surface_gain`)."""
    return -gain_slope(l1, l3, sigma) * (kappa + ehat + gm * u)


@register_jitable
def observer_rate(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    dhat: float,
    u: float,
    kind: int,
    S: float,
    b: float,
    c: float,
    m3: float,
    c4: float,
    l1: float,
    l3: float,
    gm: float,
) -> float:
    """``dhat' = -p'(sigma) (kappa + ehat + gm u)``, m/s^3.

    This is eq. (32) with the control actually applied: the paper's (32) predates the
    switching term of (26) and uses ``gm u_n - K sigma`` in place of ``gm u``; with it
    ``ehat' = p' e_tilde`` (eq. 33) fails as soon as ``u_s != 0`` or ``u`` is clipped.
    ``gm`` is the surface's input gain (:func:`surface_gain`).
    """
    sigma, kappa = sliding_variable(kind, S, b, c, m3, c4, x1, x2, x3, x4)
    ehat = dhat + gain_value(l1, l3, sigma)
    return observer_law(sigma, kappa, ehat, u, l1, l3, gm)


@register_jitable
def smc_terms(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    dhat: float,
    kind: int,
    S: float,
    b: float,
    c: float,
    m3: float,
    c4: float,
    K: float,
    kst: float,
    phi: float,
    gm: float,
    u_max: float,
    l1: float,
    l3: float,
    use_obs: int,
) -> tuple[float, float, float, float]:
    """The SMC law with its observer's estimate: ``(u N, sigma m/s, kappa m/s^2, ehat
    m/s^2)``, ``gm`` the surface's input gain (:func:`surface_gain`).

    The surface is evaluated once and shared by the control law and the observer (whose
    rate :func:`observer_law` takes ``sigma``, ``kappa`` and ``ehat``); ``use_obs = 0``
    gives ``ehat = 0``. One composition for :func:`loop_rhs_cs` and
    :func:`hardware_loop_rhs`.
    """
    sigma, kappa = sliding_variable(kind, S, b, c, m3, c4, x1, x2, x3, x4)
    ehat = dhat + gain_value(l1, l3, sigma) if use_obs != 0 else 0.0
    return control_law(sigma, kappa, ehat, K, kst, phi, gm, u_max), sigma, kappa, ehat


@register_jitable
def loop_rhs_cs(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    dhat: float,
    z: float,
    zdot: float,
    cs: float,
    ms: float,
    mu: float,
    k1s: float,
    k2s: float,
    kt: float,
    ct: float,
    g: float,
    delta0: float,
    xur: float,
    kind: int,
    surf: SurfaceTuple,
    K: float,
    kst: float,
    phi: float,
    gm: float,
    gmu: float,
    u_max: float,
    l1: float,
    l3: float,
    use_ctrl: int,
    use_obs: int,
    contact: ContactTuple = NO_CONTACT,
) -> tuple[float, float, float, float, float, float]:
    """:func:`loop_rhs` with the damper coefficient ``cs`` (N s/m) given.

    The surface's coefficients come as one tuple ``surf = (S, b, c, m3, c4)``
    (:class:`~suspension_ctrl.surfaces.SurfaceCode` after ``kind``): a call of more than
    30 arguments is one numba cannot inline, and the kernels inline this one. The surface
    is evaluated once and shared by control law and observer, as the blocks of
    :mod:`blocks` share their state inputs. ``contact`` holds the plant's contact
    options ``(unilateral, travel_max, k_stop, k3_stop)`` of :func:`plant_rhs` (default
    :data:`NO_CONTACT`, eq. (2)'s plant).
    """
    S, b, c, m3, c4 = surf
    u = 0.0
    ddhat = 0.0
    if use_ctrl != 0:
        gs = surface_gain(gm, gmu, c4)
        u, sigma, kappa, ehat = smc_terms(
            x1, x2, x3, x4, dhat, kind, S, b, c, m3, c4, K, kst, phi, gs, u_max, l1, l3, use_obs
        )
        if use_obs != 0:
            ddhat = observer_law(sigma, kappa, ehat, u, l1, l3, gs)
    d1, d2, d3, d4 = plant_rhs(
        x1, x2, x3, x4, u, z, zdot, cs, ms, mu, k1s, k2s, kt, ct, g, delta0, xur, *contact
    )
    return d1, d2, d3, d4, ddhat, u


@register_jitable
def loop_rhs(
    t: float,
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    dhat: float,
    z: float,
    zdot: float,
    c0: float,
    amp: float,
    freq: float,
    phase: float,
    ms: float,
    mu: float,
    k1s: float,
    k2s: float,
    kt: float,
    ct: float,
    g: float,
    delta0: float,
    xur: float,
    kind: int,
    S: float,
    b: float,
    c: float,
    K: float,
    kst: float,
    phi: float,
    gm: float,
    u_max: float,
    l1: float,
    l3: float,
    use_ctrl: int,
    use_obs: int,
    m3: float = 0.0,
    c4: float = 0.0,
    gmu: float = 0.0,
) -> tuple[float, float, float, float, float, float]:
    """Closed loop of plant, SMC and observer (the blocks of :mod:`blocks`, composed).

    ``use_ctrl = 0`` gives the passive car, ``use_obs = 0`` the SMC without observer.
    ``gm = 1/ms`` and ``gmu = 1/mu`` (1/kg) are the controller's belief; the surface's
    ``m3, c4`` default to the paper's ``0`` (``gmu`` is then not read).
    Returns the five state derivatives and ``u``.
    """
    return loop_rhs_cs(
        x1,
        x2,
        x3,
        x4,
        dhat,
        z,
        zdot,
        damper_coefficient(t, c0, amp, freq, phase),
        ms,
        mu,
        k1s,
        k2s,
        kt,
        ct,
        g,
        delta0,
        xur,
        kind,
        (S, b, c, m3, c4),
        K,
        kst,
        phi,
        gm,
        gmu,
        u_max,
        l1,
        l3,
        use_ctrl,
        use_obs,
    )


# --- actuators, force loop, sensors (the hardware of suspension_ctrl.hardware) -------------


@register_jitable
def clip(v: float, limit: float) -> float:
    """``max(-limit, min(limit, v))`` (``limit`` may be ``inf``)."""
    if v > limit:
        return limit
    if v < -limit:
        return -limit
    return v


@register_jitable
def first_order_rate(
    force: float, u_demand: float, w: float, f_max: float, rate_max: float
) -> float:
    """``dF/dt`` (N/s) of the force lag ``F = u_d / (1 + s/w)`` with limits.

    The demand is clipped to ``+-f_max`` (N) before the lag, so ``|F| <= f_max``; the rate
    ``w (u_d - F)`` (``w`` in rad/s) is clipped to ``+-rate_max`` (N/s).
    """
    return clip(w * (clip(u_demand, f_max) - force), rate_max)


@register_jitable
def relief_pressure(p_relief: float, u_max: float, area: float) -> float:
    """The bound on the load pressure ``|P_L|``, Pa: the relief valves' setting ``p_relief``
    (Pa), or ``u_max / area`` where the force limit ``u_max`` (N) is the tighter one.

    ``u_max`` is the force the actuator can apply: a hydraulic cylinder's force is limited by
    setting its cross-port relief valves to ``u_max / A`` (``inf``: the setting alone).
    """
    return min(p_relief, u_max / area)


@register_jitable
def hydraulic_rates(
    p_load: float,
    x_v: float,
    volt: float,
    x2: float,
    x4: float,
    area: float,
    alpha: float,
    beta: float,
    gamma: float,
    p_s: float,
    tau: float,
    k_v: float,
    v_max: float,
    p_lim: float,
) -> tuple[float, float]:
    """``(P_L', x_v')`` of the electro-hydraulic actuator (Alleyne & Hedrick 1995) with
    cross-port relief valves.

    ``P_L' = -beta P_L - alpha A (xs' - xu') + gamma x_v sqrt(P_s - sgn(x_v) P_L)`` (Pa/s),
    ``x_v' = (K_v v - x_v)/tau`` (m/s) with the voltage ``v`` clipped to ``+-v_max``.
    The square root is guarded: where ``sgn(x_v) P_L >= P_s`` (the chamber the valve feeds
    is at supply pressure) the valve passes no flow.

    Relief: ``|P_L| <= p_lim`` (Pa, from :func:`relief_pressure`, ``<= P_s``). Two relief
    valves across the cylinder's ports (Merritt, *Hydraulic Control Systems*, Wiley 1967)
    open at ``|P_L| = p_lim`` and pass from the high to the low chamber whatever net flow
    would raise ``|P_L|`` further (ideal valves: no pressure override), so there
    ``P_L' = 0`` while the other terms push outwards, and ``P_L'`` as above once they
    push back. Without them a fast stroke drives ``|P_L|`` past ``P_s`` through the
    ``alpha A`` term. ``P_L`` beyond ``p_lim`` (a numerical integrator's overshoot within
    a step) is read as ``p_lim``.
    """
    p = clip(p_load, p_lim)
    flow = valve_flow_term(p, x_v, gamma, p_s)
    dp = -beta * p - alpha * area * (x2 - x4) + flow
    # bitwise, not short-circuit: one select in the batch engine's lane loops
    if ((p_load >= p_lim) & (dp > 0.0)) | ((p_load <= -p_lim) & (dp < 0.0)):
        dp = 0.0  # the relief valve passes the excess flow
    return dp, (k_v * clip(volt, v_max) - x_v) / tau


@register_jitable
def valve_flow_term(p: float, x_v: float, gamma: float, p_s: float) -> float:
    """``gamma x_v sqrt(P_s - sgn(x_v) P_L)``, Pa/s: the servo-valve's flow ``Q`` (m^3/s)
    times the hydraulic coefficient ``alpha`` (Alleyne & Hedrick 1995: ``P_L' = alpha (Q -
    C_tm P_L - A (xs' - xu'))`` with ``Q = C_d w x_v sqrt((P_s - sgn(x_v) P_L)/rho)``, so
    ``gamma = alpha C_d w / sqrt(rho)``).

    ``p`` is the load pressure (Pa, already within the relief bound), ``x_v`` the spool
    position (m). Where ``sgn(x_v) P_L >= P_s`` the valve passes no flow (the square root's
    guard, as :func:`hydraulic_rates`).
    """
    sg = 1.0 if x_v > 0.0 else (-1.0 if x_v < 0.0 else 0.0)
    arg = p_s - sg * p
    return gamma * x_v * math.sqrt(arg) if arg > 0.0 else 0.0


@register_jitable
def supply_power(
    p_load: float, x_v: float, alpha: float, gamma: float, p_s: float, p_lim: float
) -> float:
    """Hydraulic supply power ``P_s |Q|``, W: what a constant-pressure supply delivers to
    the servo-valve, ``Q = valve_flow_term / alpha`` (m^3/s, :func:`valve_flow_term`).

    A four-way valve draws its flow ``|Q|`` from the supply at ``P_s`` (Pa) whichever way
    the spool is open; the power is the pump's whatever the piston does with it (the
    relief valves and the valve's metering throw the rest away as heat). ``p_load`` is
    read within the relief bound ``p_lim`` (Pa), as :func:`hydraulic_rates` reads it.
    """
    return p_s * abs(valve_flow_term(clip(p_load, p_lim), x_v, gamma, p_s)) / alpha


@register_jitable
def valve_saturated(
    u_demand: float,
    force: float,
    xi: float,
    travel_rate: float,
    k_p: float,
    k_i: float,
    k_aw: float,
    k_vel: float,
    v_max: float,
) -> float:
    """1.0 when the force loop (:func:`force_loop`) drives the servo-valve at its voltage
    limit ``|v| = v_max`` (the spool is sent to full opening: the valve passes the most flow
    it can at this pressure drop, its flow is saturated), else 0.0.

    Arguments as :func:`force_loop` (N, N, N s, m/s, its gains, V).
    """
    v = force_loop(u_demand, force, xi, travel_rate, k_p, k_i, k_aw, k_vel, v_max)[0]
    return 1.0 if abs(v) >= v_max else 0.0


@register_jitable
def actuator_power(u: Real, travel_rate: Real) -> Real:
    """Mechanical power of the actuator, W: ``P = u (xs' - xu')`` with the force ``u`` (N)
    and the travel rate ``xs' - xu' = x2 - x4`` (m/s).

    Sign: :func:`plant_rhs` applies ``+u`` to the body and ``-u`` to the wheel, so the
    actuator's work on the car is ``u x2 - u x4``: ``P > 0`` when it does work on the car
    (pushes the body and wheel apart while they separate), ``P < 0`` when the car does work
    on it (it acts as a damper).
    """
    return u * travel_rate


@register_jitable
def force_loop(
    u_demand: float,
    force: float,
    xi: float,
    travel_rate: float,
    k_p: float,
    k_i: float,
    k_aw: float,
    k_vel: float,
    v_max: float,
) -> tuple[float, float]:
    """Valve voltage (V) and integrator rate (N) of the force loop.

    ``v = sat(k_p e + k_i xi + k_vel (xs' - xu'))`` with ``e = u_d - F`` (N): proportional,
    integral, and a travel-rate feedforward that opens the valve to supply the flow the
    moving piston displaces (with ``k_vel = alpha A / (gamma sqrt(P_s) K_v)`` it cancels
    the actuator's natural velocity feedback ``-alpha A (xs' - xu')`` at low frequency;
    without it the cylinder acts as a damper of ``alpha A^2 / w_c`` N s/m and locks the
    suspension). ``xi' = e + k_aw (v - v_raw)/k_i``: back-calculation anti-windup
    (Lipschitz, so fixed-step RK4 keeps its order); with ``k_i = 0``, ``xi`` stays at 0.
    """
    e = u_demand - force
    raw = k_p * e + k_i * xi + k_vel * travel_rate
    v = clip(raw, v_max)
    dxi = e + k_aw * (v - raw) / k_i if k_i > 0.0 else 0.0
    return v, dxi


@register_jitable
def actuator_force(act: int, u_demand: float, s1: float, area: float, p_lim: float) -> float:
    """The force an actuator applies, N: the demand (ideal, ``act = 0``), its state ``F``
    (first order, 1), or ``area * P_L`` (hydraulic, 2; ``s1 = P_L`` in Pa, ``area`` m^2,
    ``P_L`` read within the relief bound ``+-p_lim``, Pa, of :func:`hydraulic_rates`)."""
    if act == 1:
        return s1
    if act == 2:
        return area * clip(s1, p_lim)
    return u_demand


@register_jitable
def hardware_loop_rhs(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    s1: float,
    s2: float,
    s3: float,
    dhat: float,
    z: float,
    zdot: float,
    cs: float,
    u_in: float,
    smc: float,
    plant: PlantTuple,
    law: LawTuple,
    act: int,
    hw: ActuatorTuple,
    m3: float = 0.0,
    c4: float = 0.0,
    gmu: float = 0.0,
    contact: ContactTuple = NO_CONTACT,
) -> HardwareRates:
    """The continuous loop with an actuator: plant, actuator and (``smc != 0``) the SMC law
    with its observer, which then acts on the force ``F`` the actuator applies.

    ``s1, s2, s3`` are the actuator's states (first order: ``F``; hydraulic: ``P_L``,
    ``x_v`` and the force loop's integrator; variable damper: ``dc = c - c_min``); ``act``
    is its code (0 ideal, 1 first order, 2 hydraulic, 3 variable damper, as
    :data:`~suspension_ctrl.hardware.ACTUATORS`). Without the SMC law the
    demand is ``u_in`` (N): a held sample, or an LTI law's output. The parameters come as
    tuples (a call of more than 30 arguments is one numba cannot inline): ``plant = (ms,
    mu, k1s, k2s, kt, ct, g, delta0, xur)``, ``law = (kind, S, b, c, K, kst, phi, gm, u_max,
    l1, l3, use_obs)`` (``gm = 1/ms`` of the belief), ``hw = (w, f_max, rate_max, area,
    alpha, beta, gamma, p_s, p_relief, tau, k_v, v_max, k_p, k_i, k_aw, k_vel, c_min, c_max,
    tau_c, v_dead, ...)``, SI units as in :mod:`suspension_ctrl.hardware`, the MR damper's
    (``act = ACT_MR``, states ``y, z, u``: :func:`mr_damper_step`) its last
    :data:`MR_N_PARAMS`. The surface's weights ``m3, c4`` and the belief's ``gmu = 1/mu``
    (1/kg) follow, the paper's surfaces (0) by default.
    The law's ``u_max`` bounds the force every actuator applies: the demand is clipped to
    it, and the hydraulic actuator's load pressure to :func:`relief_pressure`.
    ``contact`` holds the plant's contact options of :func:`plant_rhs` (default
    :data:`NO_CONTACT`, eq. (2)'s plant).
    Returns ``(x1', x2', x3', x4', s1', s2', s3', dhat', F, u_demand)``.
    """
    kind, S, b, c, K, kst, phi, gm, u_max, l1, l3, use_obs = law
    gs = surface_gain(gm, gmu, c4)
    (
        w,
        f_max,
        rate_max,
        area,
        alpha,
        beta,
        gamma,
        p_s,
        p_relief,
        tau,
        k_v,
        v_max,
        k_p,
        k_i,
        k_aw,
        k_vel,
        c_min,
        c_max,
        tau_c,
        v_dead,
    ) = hw[:20]  # the MR damper's MR_N_PARAMS follow (hw[-16:] below)
    p_lim = relief_pressure(p_relief, u_max, area)
    ud = u_in
    sigma = 0.0
    kappa = 0.0
    ehat = 0.0
    if smc != 0:
        ud, sigma, kappa, ehat = smc_terms(
            x1, x2, x3, x4, dhat, kind, S, b, c, m3, c4, K, kst, phi, gs, u_max, l1, l3, use_obs
        )
    ds1 = 0.0
    ds2 = 0.0
    ds3 = 0.0
    if act == ACT_MR:  # its parameters are the tail of hw (MR_N_PARAMS)
        force, ds1, ds2, ds3 = mr_damper_step(x1 - x3, x2 - x4, s1, s2, s3, ud, hw[-16:])
    else:
        force = actuator_force(act, ud, s1, area, p_lim)
    if act == 3:  # the variable damper in the passive one's place (damper_force)
        force = damper_force(variable_damping(s1, c_min, c_max), x2 - x4, u_max, cs)
        # the damper's own force demand: the controller's on top of the passive cs's
        ds1 = variable_damper_rate(s1, ud - cs * (x2 - x4), x2 - x4, c_min, c_max, tau_c, v_dead)
    elif act == 1:
        ds1 = first_order_rate(s1, ud, w, f_max, rate_max)
    elif act == 2:
        volt, ds3 = force_loop(ud, force, s3, x2 - x4, k_p, k_i, k_aw, k_vel, v_max)
        ds1, ds2 = hydraulic_rates(
            s1, s2, volt, x2, x4, area, alpha, beta, gamma, p_s, tau, k_v, v_max, p_lim
        )
    ddhat = 0.0
    if smc != 0 and use_obs != 0:
        ddhat = observer_law(sigma, kappa, ehat, force, l1, l3, gs)
    # plant_rhs takes the plant's tuple in its own order (ms, mu, ..., xur), then contact
    d1, d2, d3, d4 = plant_rhs(x1, x2, x3, x4, force, z, zdot, cs, *plant, *contact)
    return d1, d2, d3, d4, ds1, ds2, ds3, ddhat, force, ud


@register_jitable
def _hash32(x: int) -> int:
    x = x & 0xFFFFFFFF
    x = (((x >> 16) ^ x) * 0x45D9F3B) & 0xFFFFFFFF
    x = (((x >> 16) ^ x) * 0x45D9F3B) & 0xFFFFFFFF
    return (x >> 16) ^ x


@register_jitable
def white_noise(seed: int, channel: int, k: int) -> float:
    """Sample ``k`` of a standard normal white sequence: stream ``seed``, ``channel``.

    Counter-based (an integer hash of ``(seed, channel, k)`` and Box-Muller), so both
    engines draw the very same sample for a given sensor reading without sharing state.
    """
    h = _hash32(_hash32(_hash32(seed) ^ (channel * 0x9E3779B1 & 0xFFFFFFFF)) ^ k)
    h2 = _hash32(h ^ 0x68E31DA4)
    u1 = (h + 0.5) / 4294967296.0
    u2 = (h2 + 0.5) / 4294967296.0
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@register_jitable
def sensor_reading(
    value: float, bias: float, noise: float, seed: int, channel: int, k: int
) -> float:
    """A sensor's reading of ``value`` at sample ``k``: ``value + bias + noise * n_k``
    with ``n_k = white_noise(seed, channel, k)``; without noise the draw is skipped."""
    if noise == 0.0:
        return value + bias
    return value + bias + noise * white_noise(seed, channel, k)


@register_jitable
def estimator_step(
    p: float,
    v: float,
    acc: float,
    f11: float,
    f12: float,
    f21: float,
    f22: float,
    g1: float,
    g2: float,
) -> tuple[float, float]:
    """One sample of the integrated accelerometer with a high-pass (discrete, exact ZOH).

    Continuous form ``p' = v``, ``v' = a - 2 zeta w v - w^2 p``: ``p`` and ``v`` are the
    displacement and velocity high-passed by ``s^2/(s^2 + 2 zeta w s + w^2)``. ``(f, g)``
    are its ZOH transition matrix and input vector at the sample time.
    """
    return f11 * p + f12 * v + g1 * acc, f21 * p + f22 * v + g2 * acc


@register_jitable
def hold_factor(l1: float, ts: float) -> float:
    """The linear observer gain's relaxation over one hold, ``beta = 1 - exp(-l1 ts)`` (1).

    ``l1`` (1/s) is the gain's linear coefficient and ``ts`` (s) the sample time: both are
    constants of a design, so the engines compute ``beta`` once per design and pass it to
    :func:`smc_sample` (an ``exp`` per sample and lane doubled the batch engine's time at
    1 kHz). ``-expm1`` keeps its relative precision for ``l1 ts`` near 0.
    """
    return -math.expm1(-l1 * ts)


@register_jitable
def observer_hold_step(l1: float, l3: float, sigma: float, ts: float, beta: float = -1.0) -> float:
    """The sampled observer's step, s: ``(1 - exp(-p'(sigma) ts)) / p'(sigma)``.

    One forward step of :func:`observer_law` of this length over a hold of ``ts`` (s) is
    the continuous observer's exact relaxation over the hold, the gain's slope
    ``p'(sigma)`` (1/s, :func:`gain_slope`) frozen at the sample (see :func:`smc_sample`).
    It tends to ``ts`` as ``p' ts -> 0`` and to ``1/p'`` (never past it) for a slow sample.
    ``beta`` is :func:`hold_factor` ``(l1, ts)`` where the caller has it (a negative value:
    computed here); with ``l3 = 0`` the slope is ``l1`` and the step ``beta / l1`` exactly.
    """
    if l3 == 0.0:
        return (beta if beta >= 0.0 else hold_factor(l1, ts)) / l1
    lam = gain_slope(l1, l3, sigma)
    return -math.expm1(-lam * ts) / lam


@register_jitable
def sampled_gain_value(l1: float, l3: float, sigma: float, ts: float, beta: float = -1.0) -> float:
    """The sampled observer's gain function ``p_d(sigma)``, m/s^2: the ``p`` of
    :func:`gain_value` for a controller sampled every ``ts`` (s).

    ``p_d(sigma) = int_0^sigma (1 - exp(-p'(s) ts)) / ts ds``, so that its slope times
    ``ts`` is the exact relaxation factor of one hold (:func:`observer_hold_step`). With
    ``p' = l1 + 3 l3 s^2`` the integral is closed: ``p_d = (beta sigma + exp(-l1 ts) (sigma -
    sqrt(pi) erf(q sigma) / (2 q))) / ts``, ``beta = 1 - exp(-l1 ts)``, ``q = sqrt(3 l3
    ts)``; for ``l3 = 0``, ``p_d = beta sigma / ts``. ``p_d -> p`` as ``ts -> 0``.
    ``beta`` is :func:`hold_factor` ``(l1, ts)`` where the caller has it (a negative value:
    computed here).
    """
    if beta < 0.0:
        beta = hold_factor(l1, ts)
    if l3 == 0.0:
        return beta * sigma / ts
    q = math.sqrt(3.0 * l3 * ts)
    rest = sigma - 0.5 * math.sqrt(math.pi) * math.erf(q * sigma) / q
    return (beta * sigma + (1.0 - beta) * rest) / ts


@register_jitable
def force_average_coefficients(act: int, w: float, f_max: float, ts: float) -> tuple[float, float]:
    """``(lag, f_lim)`` of :func:`interval_force` for the actuator ``act``, at sample time
    ``ts`` (s).

    ``act`` as :func:`actuator_force`: ideal (0) ``(0, inf)``: the force is the demand;
    first order (1, bandwidth ``w`` rad/s, limit ``f_max`` N) ``((1 - exp(-w ts))/(w ts),
    f_max)``: the exact mean over the hold of ``F' = w (clip(u_d, f_max) - F)`` from the
    measured ``F`` (its rate limit is not modelled); hydraulic (2) ``(1, inf)``: the
    measured force, held (its force loop has no closed-form mean), and so are the
    semi-active dampers (3 and on: their force follows the travel rate).
    """
    if act == 1:
        return -math.expm1(-w * ts) / (w * ts), f_max
    if act >= 2:
        return 1.0, math.inf
    return 0.0, math.inf


@register_jitable
def interval_force(u_demand: float, force: float, lag: float, f_lim: float) -> float:
    """The mean force (N) over a hold interval: ``(1 - lag) clip(u_d, f_lim) + lag F``.

    ``u_demand`` is the demand that acts over the interval (N), ``force`` the force measured
    at its start (N), ``(lag, f_lim)`` from :func:`force_average_coefficients`.
    """
    return (1.0 - lag) * clip(u_demand, f_lim) + lag * force


@register_jitable
def smc_sample(
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    dhat: float,
    force: float,
    u_hold: float,
    delay: int,
    lag: float,
    f_lim: float,
    ts: float,
    kind: int,
    S: float,
    b: float,
    c: float,
    m3: float,
    c4: float,
    K: float,
    kst: float,
    phi: float,
    gm: float,
    u_max: float,
    l1: float,
    l3: float,
    use_obs: int,
    beta: float = -1.0,
) -> tuple[float, float]:
    """One sample of the digital SMC (+ DOB): ``(u_demand N, dhat at the next sample)``.

    The law of :func:`control_law` on the measured (or estimated) ``x1..x4`` (the surface
    reads those its ``m3, c4`` weigh, :func:`sliding_variable`; ``gm`` is the surface's
    input gain, :func:`surface_gain`), with ``ehat = dhat + p_d(sigma)``
    (:func:`sampled_gain_value`); the observer advanced over the hold ``ts``
    (s) by the discretisation below, fed the force that acts over the coming interval.

    Derivation. With ``sigma' = kappa + gm F + e`` (``kappa = s'(d) (x2 + m3 x4)`` the
    kinematic term, ``F`` the applied force, ``e`` the lumped rest) and ``ehat = dhat + p(sigma)``,
    the continuous observer (32) ``dhat' = -p'(sigma) (kappa + ehat + gm F)`` gives
    ``ehat' = dhat' + p'(sigma) sigma' = p'(sigma) (e - ehat)``: ``ehat`` relaxes towards
    ``e``. Over one hold ``[t_k, t_k + ts]`` take ``e``, ``kappa`` and the gain's slope
    ``lam = p'(sigma_k)`` at their sample values (zero-order hold) and ``F`` at its mean
    ``F_bar`` over the interval. Then exactly ``ehat_(k+1) = ehat_k + beta (e - ehat_k)``
    with ``beta = 1 - exp(-lam ts)``. The update ``dhat_(k+1) = dhat_k - beta (kappa_k +
    ehat_k + gm F_bar)`` with ``ehat = dhat + p_d(sigma)``, ``p_d' = beta/ts``, gives it:
    ``sigma_(k+1) - sigma_k = ts (kappa + gm F_bar + e)``, so ``ehat_(k+1) - ehat_k =
    p_d' (sigma_(k+1) - sigma_k) - beta (kappa + ehat_k + gm F_bar) = beta (e - ehat_k)``.
    For ``p = L sigma`` (``l3 = 0``) this holds exactly with ``p_d = sigma (1 - exp(-L
    ts))/ts``, i.e. forward Euler of (32) with the gain ``L`` replaced by its sampled
    equivalent; for the cubic gain ``p = l1 sigma + l3 sigma^3`` it is the rule ``p_d'(sigma)
    = (1 - exp(-p'(sigma) ts))/ts`` (the slope frozen over the hold), exact to first order in
    ``sigma_(k+1) - sigma_k``. The step is :func:`observer_hold_step` ``= beta/lam``
    (``beta`` of the linear gain is :func:`hold_factor`, passed by the engines, which
    compute it once per design; a negative ``beta``: computed here). As
    ``ts -> 0`` both tend to (32) and ``p``; for any ``ts`` the relaxation factor ``1 -
    beta`` lies in ``(0, 1)`` (forward Euler's ``1 - lam ts`` leaves it at ``lam ts > 2``).

    The force over the interval: :func:`interval_force` of the demand that acts over it
    (this sample's ``u``; the held ``u_hold`` with a computation delay, ``delay = 1``) and
    the ``force`` measured at the sample (N), with the actuator's ``(lag, f_lim)`` from
    :func:`force_average_coefficients`: an ideal actuator applies the new demand, a first-order
    one its exact mean over the hold, the hydraulic one is taken at its measured force.
    (The force measured at the sample is the previous interval's, ``u_(k-1)`` for an ideal
    actuator: feeding it in diverges at 50 Hz with the paper's gains.)
    """
    sigma, kappa = sliding_variable(kind, S, b, c, m3, c4, x1, x2, x3, x4)
    ehat = dhat + sampled_gain_value(l1, l3, sigma, ts, beta) if use_obs != 0 else 0.0
    u = control_law(sigma, kappa, ehat, K, kst, phi, gm, u_max)
    if use_obs != 0:
        fi = interval_force(u if delay == 0 else u_hold, force, lag, f_lim)
        step = observer_hold_step(l1, l3, sigma, ts, beta)
        dhat = dhat + step * observer_law(sigma, kappa, ehat, fi, l1, l3, gm)
    return u, dhat


@register_jitable
def digital_step(
    D: FloatArray,
    meas: FloatArray,
    force: float,
    lag: float,
    f_lim: float,
    k: int,
    ts: float,
    delay: int,
    est: int,
    E: FloatArray,
    noise: FloatArray,
    bias: FloatArray,
    seed: int,
    use_ctrl: int,
    kind: int,
    S: float,
    b: float,
    c: float,
    K: float,
    kst: float,
    phi: float,
    gm: float,
    u_max: float,
    l1: float,
    l3: float,
    use_obs: int,
    L: FloatArray,
    nc: int,
    m: int,
    row: int,
    m3: float = 0.0,
    c4: float = 0.0,
    gmu: float = 0.0,
    beta: float = -1.0,
) -> float:
    """One sample ``k`` of the digital controller; updates its state ``D[row]`` in place.

    ``D``, ``E``, ``noise``, ``bias`` and ``L`` are tables with one row per controller
    (``row`` picks this one's): the batch engine's lanes pass theirs whole, which costs
    nothing per sample, where a row view costs two reference counts.

    ``D`` is :data:`~suspension_ctrl.hardware.DIGITAL_STATES` (held demand, the two
    accelerometer filters, the observer's ``dhat``, the LTI states). ``meas`` holds the true
    ``x1, x2, x3, x4, body_acc, wheel_acc, susp_travel`` at the sample
    (:data:`~suspension_ctrl.hardware.SENSOR_SIGNALS`); each reading gets its bias and
    ``noise * white_noise(seed, channel, k)``. ``est = 1`` replaces ``x1..x4`` by the
    accelerometer filters (state before this sample's reading: causal), whose ZOH
    matrices are ``E``; ``est = 2`` as 1, and the wheel's height by ``x1_hat`` less the
    travel sensor's reading, so that the law's ``x1 - x3`` is the measured travel. The
    law: none (``use_ctrl = 0``), :func:`smc_sample` (1), or the
    discrete LTI law ``u = C xc + D x``, ``xc+ = Ad xc + Bd x`` read from ``L`` (2, ``nc``
    states, block size ``m``). ``force`` is the applied force measured at the sample (N);
    the observer is fed the force over the coming interval from it, the demand that acts
    over that interval and the actuator's ``(lag, f_lim)``
    (:func:`force_average_coefficients`, :func:`smc_sample`). The sliding surface reads
    the (estimated) ``x1..x4``; its ``m3, c4`` and the belief's ``gmu = 1/mu`` (1/kg;
    ``gm = 1/ms``) default to the paper's surfaces; ``beta`` is the observer's
    :func:`hold_factor` ``(l1, ts)``, a constant of the design (negative: computed here).
    Returns the demand to hold until the next sample (the previous one with ``delay``).
    """
    y0 = sensor_reading(meas[0], bias[row, 0], noise[row, 0], seed, 0, k)
    y1 = sensor_reading(meas[1], bias[row, 1], noise[row, 1], seed, 1, k)
    y2 = sensor_reading(meas[2], bias[row, 2], noise[row, 2], seed, 2, k)
    y3 = sensor_reading(meas[3], bias[row, 3], noise[row, 3], seed, 3, k)
    if est != 0:
        ab = sensor_reading(meas[4], bias[row, 4], noise[row, 4], seed, 4, k)
        aw = sensor_reading(meas[5], bias[row, 5], noise[row, 5], seed, 5, k)
        y0, y1, y2, y3 = D[row, 1], D[row, 2], D[row, 3], D[row, 4]
        f11, f12, f21, f22, g1, g2 = (
            E[row, 0],
            E[row, 1],
            E[row, 2],
            E[row, 3],
            E[row, 4],
            E[row, 5],
        )
        D[row, 1], D[row, 2] = estimator_step(D[row, 1], D[row, 2], ab, f11, f12, f21, f22, g1, g2)
        D[row, 3], D[row, 4] = estimator_step(D[row, 3], D[row, 4], aw, f11, f12, f21, f22, g1, g2)
        if est == 2:  # the travel sensor (LVDT): x3_hat = x1_hat - travel read
            y2 = y0 - sensor_reading(meas[6], bias[row, 6], noise[row, 6], seed, 6, k)
    u = 0.0
    if use_ctrl == 1:
        u, D[row, 5] = smc_sample(
            y0,
            y1,
            y2,
            y3,
            D[row, 5],
            force,
            D[row, 0],
            delay,
            lag,
            f_lim,
            ts,
            kind,
            S,
            b,
            c,
            m3,
            c4,
            K,
            kst,
            phi,
            surface_gain(gm, gmu, c4),
            u_max,
            l1,
            l3,
            use_obs,
            beta,
        )
    elif use_ctrl == 2:
        ob, oc, od = m * m, m * m + 4 * m, m * m + 5 * m
        u = L[row, od] * y0 + L[row, od + 1] * y1 + L[row, od + 2] * y2 + L[row, od + 3] * y3
        for q in range(nc):
            u += L[row, oc + q] * D[row, 6 + q]
        for q in range(nc):  # Ad xc + Bd y into the unused tail, then copied back
            v = (
                L[row, ob + 4 * q] * y0
                + L[row, ob + 4 * q + 1] * y1
                + L[row, ob + 4 * q + 2] * y2
                + L[row, ob + 4 * q + 3] * y3
            )
            for r in range(nc):
                v += L[row, m * q + r] * D[row, 6 + r]
            D[row, 6 + m + q] = v
        for q in range(nc):
            D[row, 6 + q] = D[row, 6 + m + q]
        u = clip(u, u_max)
    out = D[row, 0] if delay != 0 else u
    D[row, 0] = u
    return out


# --- half and full car
# A corner of the half and the full car is the quarter car's corner: spring (with its cubic
# term), damper, end stops and tyre are the functions above, summed here as plant_rhs sums
# them (the same expressions in the same order, so a corner's forces are the quarter car's
# bit for bit). The body is rigid, its pitch and roll small: a corner at (x, y) of the CG
# (ISO 8855 axes: x forward, y left, z up) moves by heave - x pitch + y roll, so positive
# pitch lowers the front and positive roll raises the left side.

__all__ += [
    "corner_rhs",
    "corner_outputs",
    "half_car_rhs",
    "half_car_outputs",
    "full_car_rhs",
    "full_car_outputs",
]


@register_jitable
def corner_rhs(
    zc: float,
    vc: float,
    x3: float,
    x4: float,
    u: float,
    z: float,
    zdot: float,
    cs: float,
    f_extra: float,
    corner: CornerTuple,
    g: float,
) -> tuple[float, float]:
    """``(f_body N, wheel_acc m/s^2)`` of one corner: the force of the suspension on the
    body at the corner (upwards, gravity excluded) and the wheel's acceleration ``x4'``.

    ``zc, vc`` are the body's height and velocity at the corner (m, m/s, from the static
    position), ``x3, x4`` the wheel's, ``u`` the actuator's force (N, pushing body up and
    wheel down), ``z, zdot`` the road's, ``cs`` the damper now (N s/m), ``f_extra`` a
    force between body and wheel beside the spring and in its sign (N; an anti-roll
    bar's share, 0 for none). With ``f_extra = 0`` the forces are :func:`plant_rhs`'s:
    ``plant_rhs`` is ``(u - fsd)/ms - g`` with ``f_body = u - fsd``.
    """
    mu, k1s, k2s, kt, ct, delta0, xur, lift, travel_max, k_stop, k3_stop = corner
    # forces on the body from spring+damper (positive = pulling body down)
    fsd = spring_force(zc - x3 + delta0, k1s, k2s) + cs * (vc - x4)
    if travel_max < math.inf:  # no stops: 0.0, not added (a kernel without them drops it)
        fsd += stop_force(zc - x3, travel_max, k_stop, k3_stop)
    fsd += f_extra
    ftyre = tyre_force(x3, x4, z, zdot, kt, ct, xur, lift)
    return u - fsd, (fsd - ftyre - u) / mu - g


@register_jitable
def corner_outputs(
    zc: float, x3: float, x4: float, z: float, zdot: float, corner: CornerTuple
) -> tuple[float, float, float]:
    """``(susp_travel m, tyre_force N, tyre_defl m)`` of one corner.

    ``susp_travel = zc - x3`` as the quarter car's; ``tyre_force`` the dynamic part of the
    contact force as :func:`plant_outputs`' (zero at rest; minus the static load
    ``-kt xur`` in flight with the unilateral tyre); ``tyre_defl = x3 - z`` the tyre's
    dynamic extension (m; negative: compressed past its static deflection).
    """
    mu, k1s, k2s, kt, ct, delta0, xur, lift, travel_max, k_stop, k3_stop = corner
    # no contact force in flight: the dynamic part is minus the static one
    tyre = dynamic_tyre_force(x3, x4, z, zdot, corner, kt * xur)
    return zc - x3, tyre, x3 - z


@register_jitable
def half_car_rhs(
    x: FloatArray,
    u_f: float,
    u_r: float,
    z_f: float,
    z_r: float,
    zd_f: float,
    zd_r: float,
    cs_f: float,
    cs_r: float,
    body: tuple[float, float, float, float, float],
    front: CornerTuple,
    rear: CornerTuple,
) -> tuple[float, float, float, float, float, float, float, float]:
    """State derivative of the half car (4 DOF).

    ``x = (heave, heave_vel, pitch, pitch_vel, x3_f, x4_f, x3_r, x4_r)`` (m, m/s, rad,
    rad/s, m, m/s, m, m/s) from the static equilibrium, ``body = (M, I, a, b, g)`` (kg,
    kg m^2, m, m, m/s^2), the corners at ``x = a`` (front) and ``x = -b`` (rear):
    ``M heave'' = f_f + f_r - M g``, ``I pitch'' = b f_r - a f_f`` with ``f`` the corners'
    :func:`corner_rhs` forces. Returns ``x'`` in the units of ``x`` per s.
    """
    M, inertia, a, b, g = body
    f_f, aw_f = corner_rhs(
        x[0] - a * x[2], x[1] - a * x[3], x[4], x[5], u_f, z_f, zd_f, cs_f, 0.0, front, g
    )
    f_r, aw_r = corner_rhs(
        x[0] + b * x[2], x[1] + b * x[3], x[6], x[7], u_r, z_r, zd_r, cs_r, 0.0, rear, g
    )
    return x[1], (f_f + f_r) / M - g, x[3], (b * f_r - a * f_f) / inertia, x[5], aw_f, x[7], aw_r


@register_jitable
def half_car_outputs(
    x: FloatArray,
    u_f: float,
    u_r: float,
    z_f: float,
    z_r: float,
    zd_f: float,
    zd_r: float,
    cs_f: float,
    cs_r: float,
    body: tuple[float, float, float, float, float],
    front: CornerTuple,
    rear: CornerTuple,
    seat_x: float,
) -> tuple[float, ...]:
    """The half car's outputs after its states, in the order of
    :data:`~suspension_ctrl.vehicle.HALF_CAR_OUTPUTS`: ``heave_acc`` (m/s^2),
    ``pitch_acc`` (rad/s^2), ``seat_acc`` (m/s^2, the body's vertical acceleration at
    ``x = seat_x`` m), then per corner (front, rear) ``x1, x2`` (the body's height and
    velocity at the corner, m, m/s), ``body_acc`` (m/s^2), ``susp_travel`` (m),
    ``tyre_force`` (N) and ``tyre_defl`` (m) of :func:`corner_outputs`.
    """
    M, inertia, a, b, g = body
    d = half_car_rhs(x, u_f, u_r, z_f, z_r, zd_f, zd_r, cs_f, cs_r, body, front, rear)
    ha, pa = d[1], d[3]
    zf, zr = x[0] - a * x[2], x[0] + b * x[2]
    tf_, tyf, dyf = corner_outputs(zf, x[4], x[5], z_f, zd_f, front)
    tr_, tyr, dyr = corner_outputs(zr, x[6], x[7], z_r, zd_r, rear)
    return (
        ha,
        pa,
        ha - seat_x * pa,
        zf,
        x[1] - a * x[3],
        ha - a * pa,
        tf_,
        tyf,
        dyf,
        zr,
        x[1] + b * x[3],
        ha + b * pa,
        tr_,
        tyr,
        dyr,
    )


@register_jitable
def _full_car_corners(
    x: FloatArray, body: tuple[float, ...]
) -> tuple[float, float, float, float, float, float, float, float]:
    # the body's height and velocity at the four corners (fl, fr, rl, rr)
    a, b, yf, yr = body[3], body[4], 0.5 * body[5], 0.5 * body[6]
    return (
        x[0] - a * x[2] + yf * x[4],
        x[1] - a * x[3] + yf * x[5],
        x[0] - a * x[2] - yf * x[4],
        x[1] - a * x[3] - yf * x[5],
        x[0] + b * x[2] + yr * x[4],
        x[1] + b * x[3] + yr * x[5],
        x[0] + b * x[2] - yr * x[4],
        x[1] + b * x[3] - yr * x[5],
    )


@register_jitable
def full_car_rhs(
    x: FloatArray,
    u: FloatArray,
    z: FloatArray,
    zd: FloatArray,
    cs: FloatArray,
    body: tuple[float, float, float, float, float, float, float, float, float, float],
    front: CornerTuple,
    rear: CornerTuple,
) -> tuple[float, ...]:
    """State derivative of the full car (7 DOF).

    ``x = (heave, heave_vel, pitch, pitch_vel, roll, roll_vel, x3_fl, x4_fl, x3_fr, x4_fr,
    x3_rl, x4_rl, x3_rr, x4_rr)`` (m, m/s, rad, rad/s, ...) from the static equilibrium;
    ``u, z, zd, cs`` hold the four corners' actuator force (N), road height (m) and rate
    (m/s) and damper (N s/m) in the order fl, fr, rl, rr; ``body = (M, I_pitch, I_roll,
    a, b, track_f, track_r, k_arb_f, k_arb_r, g)`` (kg, kg m^2, kg m^2, m, m, m, m, N/m,
    N/m, m/s^2), the CG on the centre line. The anti-roll bar of an axle adds
    ``k_arb (d_l - d_r)`` to the left corner's spring force and its negative to the
    right's (``d`` the travels): a roll stiffness ``k_arb track^2`` N m/rad. ``front`` and
    ``rear`` are the axles' corners (left and right alike). ``M heave'' = sum f - M g``,
    ``I_pitch pitch'' = b (f_rl + f_rr) - a (f_fl + f_fr)``, ``I_roll roll'' =
    track_f/2 (f_fl - f_fr) + track_r/2 (f_rl - f_rr)``.
    """
    M, ip, ir, a, b, tf, tr, kf, kr, g = body
    zfl, vfl, zfr, vfr, zrl, vrl, zrr, vrr = _full_car_corners(x, body)
    bar_f = kf * ((zfl - x[6]) - (zfr - x[8]))
    bar_r = kr * ((zrl - x[10]) - (zrr - x[12]))
    f1, a1 = corner_rhs(zfl, vfl, x[6], x[7], u[0], z[0], zd[0], cs[0], bar_f, front, g)
    f2, a2 = corner_rhs(zfr, vfr, x[8], x[9], u[1], z[1], zd[1], cs[1], -bar_f, front, g)
    f3, a3 = corner_rhs(zrl, vrl, x[10], x[11], u[2], z[2], zd[2], cs[2], bar_r, rear, g)
    f4, a4 = corner_rhs(zrr, vrr, x[12], x[13], u[3], z[3], zd[3], cs[3], -bar_r, rear, g)
    return (
        x[1],
        (f1 + f2 + f3 + f4) / M - g,
        x[3],
        (b * (f3 + f4) - a * (f1 + f2)) / ip,
        x[5],
        (0.5 * tf * (f1 - f2) + 0.5 * tr * (f3 - f4)) / ir,
        x[7],
        a1,
        x[9],
        a2,
        x[11],
        a3,
        x[13],
        a4,
    )


@register_jitable
def full_car_outputs(
    x: FloatArray,
    u: FloatArray,
    z: FloatArray,
    zd: FloatArray,
    cs: FloatArray,
    body: tuple[float, float, float, float, float, float, float, float, float, float],
    front: CornerTuple,
    rear: CornerTuple,
    seat_x: float,
    seat_y: float,
) -> tuple[float, ...]:
    """The full car's outputs after its states, in the order of
    :data:`~suspension_ctrl.vehicle.FULL_CAR_OUTPUTS`: ``heave_acc`` (m/s^2),
    ``pitch_acc``, ``roll_acc`` (rad/s^2), ``seat_acc`` (m/s^2 at ``(seat_x, seat_y)``
    m), then per corner (fl, fr, rl, rr) ``x1, x2, body_acc, susp_travel, tyre_force,
    tyre_defl`` as :func:`half_car_outputs`'.
    """
    a, b, yf, yr = body[3], body[4], 0.5 * body[5], 0.5 * body[6]
    d = full_car_rhs(x, u, z, zd, cs, body, front, rear)
    ha, pa, ra = d[1], d[3], d[5]
    c = _full_car_corners(x, body)
    t1, y1, e1 = corner_outputs(c[0], x[6], x[7], z[0], zd[0], front)
    t2, y2, e2 = corner_outputs(c[2], x[8], x[9], z[1], zd[1], front)
    t3, y3, e3 = corner_outputs(c[4], x[10], x[11], z[2], zd[2], rear)
    t4, y4, e4 = corner_outputs(c[6], x[12], x[13], z[3], zd[3], rear)
    return (
        ha,
        pa,
        ra,
        ha - seat_x * pa + seat_y * ra,
        c[0],
        c[1],
        ha - a * pa + yf * ra,
        t1,
        y1,
        e1,
        c[2],
        c[3],
        ha - a * pa - yf * ra,
        t2,
        y2,
        e2,
        c[4],
        c[5],
        ha + b * pa + yr * ra,
        t3,
        y3,
        e3,
        c[6],
        c[7],
        ha + b * pa - yr * ra,
        t4,
        y4,
        e4,
    )


# --- semi-active dampers: clipped control and the ideal variable damper -------------------
# (hardware.ACTUATORS "variable-damper"; clipped_damping / clipped_force serve any damper
# that can only dissipate, e.g. an MR damper's force target)


@register_jitable
def clipped_damping(
    u_demand: float, travel_rate: float, c_min: float, c_max: float, v_dead: float = 0.0
) -> float:
    """The damping (N s/m) a semi-active damper is commanded for a demanded force: **clipped**
    control (Karnopp, Crosby & Harwood 1974; Savaresi et al. 2010).

    A damper gives ``F = -c v`` with ``v = xs' - xu' = x2 - x4`` (m/s, ``travel_rate``) and
    ``c`` in ``[c_min, c_max]``: forces between ``-c_min v`` and ``-c_max v``, all with
    ``F v <= 0`` (the toolbox's ``u`` pushes the body up and the wheel down,
    :func:`plant_rhs`, so ``u v`` is the power it puts into the car, :func:`actuator_power`).
    Where the demand ``u_d`` (N) is dissipative, ``u_d v < 0``, the command is ``-u_d / v``
    clipped to the range; otherwise (``u_d v >= 0``, including ``v = 0``) ``c_min``. Either
    way ``-c v`` is the force of the range nearest ``u_d``.

    Below ``|v| <= v_dead`` (m/s) the command is ``c_min``: there ``-u_d / v`` is
    ill-conditioned (a car at rest has ``v ~ 1e-17`` m/s of rounding, whose sign would
    command ``c_min`` or ``c_max`` at random, a state the next motion then starts from),
    and the forces the damper can give differ by at most ``(c_max - c_min) v_dead``.
    """
    if (u_demand * travel_rate < 0.0) & (abs(travel_rate) > v_dead):
        return min(c_max, max(c_min, -u_demand / travel_rate))
    return c_min


@register_jitable
def clipped_force(
    u_demand: float, travel_rate: float, c_min: float, c_max: float, v_dead: float = 0.0
) -> float:
    """The force (N) of the range ``[c_min, c_max]`` (N s/m) nearest the demand ``u_demand``
    (N) at the travel rate ``x2 - x4`` (m/s): ``-clipped_damping(...) * travel_rate``; what a
    damper without lag applies under clipped control (:func:`clipped_damping`)."""
    return -clipped_damping(u_demand, travel_rate, c_min, c_max, v_dead) * travel_rate


@register_jitable
def variable_damping(dc: float, c_min: float, c_max: float) -> float:
    """The variable damper's damping ``c = c_min + dc`` (N s/m) from its state ``dc``, read
    within ``[c_min, c_max]`` (the lag keeps it there; an integrator's rounding cannot
    leave it)."""
    return min(c_max, max(c_min, c_min + dc))


@register_jitable
def variable_damper_rate(
    dc: float,
    u_demand: float,
    travel_rate: float,
    c_min: float,
    c_max: float,
    tau_c: float,
    v_dead: float,
) -> float:
    """``d(dc)/dt`` (N s/(m s)) of the variable damper: ``c = c_min + dc`` lags its clipped
    command (:func:`clipped_damping` of the demand ``u_demand`` N at the travel rate m/s)
    by ``1/(1 + s tau_c)`` (``tau_c`` in s; ``v_dead`` m/s as there). From ``dc = 0``
    (``c = c_min``) a lag towards a command in ``[c_min, c_max]`` stays in the range."""
    return (clipped_damping(u_demand, travel_rate, c_min, c_max, v_dead) - c_min - dc) / tau_c


@register_jitable
def damper_force(c: float, travel_rate: float, u_max: float, cs: float) -> float:
    """The variable damper's force beyond the plant's passive damper, N: ``u = F + cs (x2 -
    x4)``.

    The damper takes the passive damper's place: its own force is ``F = -c (x2 - x4)``
    (``c`` N s/m, the travel rate m/s) within ``+-u_max`` (N, the loop's force limit: a
    blow-off valve), and since :func:`plant_rhs` keeps the passive ``cs (x2 - x4)``
    (``cs`` N s/m), the actuator's force ``u`` is ``F`` less that. The clip keeps ``F``'s
    sign, so ``F (x2 - x4) <= 0`` always: the damper only dissipates.
    """
    return clip(-c * travel_rate, u_max) + cs * travel_rate


# --- MR damper (Spencer, Dyke, Sain & Carlson 1997: the modified Bouc-Wen model) --------

#: The MR damper's code in :data:`~suspension_ctrl.hardware.ACTUATORS` (after the variable
#: damper's 3), the code :func:`hardware_loop_rhs` dispatches on.
ACT_MR = 4
#: How many entries the MR damper's parameters take at the END of
#: :func:`hardware_loop_rhs`'s ``hw`` tuple (it is the last actuator declared, so its
#: parameters are the tuple's tail, in :func:`mr_damper_step`'s order).
MR_N_PARAMS = 16


@register_jitable
def bouc_wen_rate(z: float, vrel: float, gamma: float, beta: float, a: float, n: float) -> float:
    """``z'`` of the Bouc-Wen evolutionary variable (Spencer et al. 1997, eq. 8), m/s.

    ``z' = -gamma |vrel| z |z|^(n-1) - beta vrel |z|^n + A vrel`` with ``vrel = x' - y'``
    (m/s), ``gamma, beta`` in m^-n, ``A`` and ``n >= 1`` dimensionless. Where ``vrel`` keeps
    its sign ``z`` tends to ``sgn(vrel) (A / (gamma + beta))^(1/n)``: the yield plateau.
    """
    az = abs(z)
    azn1: float = az ** (n - 1.0)  # float ** float is Any to mypy
    return -gamma * abs(vrel) * z * azn1 - beta * vrel * azn1 * az + a * vrel


@register_jitable
def mr_damper_force(
    x: float,
    xd: float,
    y: float,
    z: float,
    u: float,
    c0a: float,
    c0b: float,
    k0: float,
    c1a: float,
    c1b: float,
    k1: float,
    x0: float,
    alpha_a: float,
    alpha_b: float,
) -> tuple[float, float]:
    """``(F, y')``: the MR damper's force (N) and its internal displacement's rate (m/s).

    Spencer et al. 1997, eqs. (9)-(13): ``y' = (alpha z + c0 x' + k0 (x - y)) / (c0 + c1)``,
    ``F = c1 y' + k1 (x - x0)``, with the filtered voltage ``u`` (V) setting
    ``alpha = alpha_a + alpha_b u`` (N/m), ``c0 = c0a + c0b u``, ``c1 = c1a + c1b u``
    (N s/m). ``x`` is the damper's displacement (m) and ``x'`` its rate (m/s), ``y`` and
    ``z`` (m) the model's internal states; ``F`` is the force the damper resists with
    (positive in tension, as the paper's), ``k1 (x - x0)`` the accumulator's spring.
    """
    c0 = c0a + c0b * u
    c1 = c1a + c1b * u
    alpha = alpha_a + alpha_b * u
    yd = (alpha * z + c0 * xd + k0 * (x - y)) / (c0 + c1)
    return c1 * yd + k1 * (x - x0), yd


@register_jitable
def clipped_optimal_voltage(f_c: float, f: float, v_max: float) -> float:
    """The clipped-optimal command voltage of Dyke, Spencer, Sain & Carlson 1996:
    ``v = V_max H((f_c - f) f)``, V.

    ``f_c`` is the force a controller demands and ``f`` the damper's force (N, one sign
    convention for both); ``H`` is the unit step (``H(0) = 0``). Where the damper's force
    must grow in magnitude to reach the demand the voltage is set to ``v_max``, otherwise
    to 0: the damper can only dissipate, so the law chooses the voltage, not the force.
    """
    return v_max if (f_c - f) * f > 0.0 else 0.0


@register_jitable
def mr_damper_step(
    travel: float,
    travel_rate: float,
    y: float,
    z: float,
    u: float,
    f_demand: float,
    mr: tuple[float, ...],
) -> tuple[float, float, float, float]:
    """The MR damper as an actuator: ``(u_applied, y', z', u')``, N and rates.

    ``travel = xs - xu`` (m, the damper's displacement from the static position) and its
    rate (m/s); states ``y`` (m), ``z`` (m) of :func:`mr_damper_force` and
    :func:`bouc_wen_rate`, the filtered voltage ``u`` (V) with ``u' = -eta (u - v)``
    (Spencer et al. 1997, eq. 14). ``mr`` = ``(c0a, c0b, k0, c1a, c1b, k1, x0, alpha_a,
    alpha_b, gamma, beta, A, n, eta, v_max, mode)`` (SI; a damper scaled to another
    force level has its force coefficients scaled, :func:`~suspension_ctrl.hardware.mr_damper`).
    The command ``v``: ``mode = 0`` the clipped-optimal law (:func:`clipped_optimal_voltage`)
    towards ``f_demand`` (N, on the body), ``mode = 1`` the constant ``v_max``.
    The applied force on the body is ``-F`` (the damper resists the travel's rate).
    """
    c0a, c0b, k0, c1a, c1b, k1, x0, aa, ab, gamma, beta, a, n, eta, v_max, mode = mr
    F, yd = mr_damper_force(travel, travel_rate, y, z, u, c0a, c0b, k0, c1a, c1b, k1, x0, aa, ab)
    force = -F
    v = v_max if mode != 0.0 else clipped_optimal_voltage(f_demand, force, v_max)
    dz = bouc_wen_rate(z, travel_rate - yd, gamma, beta, a, n)
    return force, yd, dz, -eta * (u - v)
