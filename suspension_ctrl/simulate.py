"""Simulation of a loop on a road, returning :class:`control.TimeResponseData`."""

from __future__ import annotations

import math
from typing import Any

import control as ct
import numpy as np

from ._validation import ParameterError, ParameterTypeError, SimulationError, check_positive
from .roads import Road, warn_horizon

__all__ = ["simulate", "road_source"]


def road_source(road: Road, *, name: str = "road") -> ct.NonlinearIOSystem:
    """A static python-control block whose outputs ``z, zdot`` are ``road(t)``.

    Feeding the road as a block (rather than as sampled inputs that python-control
    interpolates linearly) gives the solver the exact profile at every stage.

    Parameters
    ----------
    road : Road
        The road profile.
    name : str
        Block name.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> src = road_source(roads.step())
    >>> src.output_labels
    ['z', 'zdot']
    """
    if not isinstance(road, Road):
        raise ParameterTypeError(
            f"road must be a suspension_ctrl.roads.Road (e.g. roads.two_bump()); received "
            f"{type(road).__name__}. Wrap samples with roads.from_samples(t, z)."
        )

    last: list = [None, None]

    def out(t, x, u, params):
        # python-control evaluates every block several times per step at the same t
        if last[0] != t:
            last[0], last[1] = t, road(t)
        return last[1]

    return ct.nlsys(None, out, inputs=0, outputs=["z", "zdot"], name=name)


def _check_overrides(system: ct.InputOutputSystem, params: dict[str, Any] | None
                     ) -> dict[str, Any]:
    """Validate ``params=`` overrides by the rules of whatever declares them."""
    if not params:
        return {}
    if not isinstance(params, dict):
        raise ParameterTypeError(f"params must be a dict of name -> value; received "
                                 f"{type(params).__name__}.")
    from dataclasses import fields

    from .components import SMC_PARAMS
    from .params import QuarterCarParams
    from .surfaces import PolynomialGain, Surface

    known = set(system.params)
    unknown = sorted(set(params) - known)
    if unknown:
        raise ParameterError(f"unknown parameter(s) {unknown} for {system.name}; it takes "
                             f"{sorted(known)}. Check the spelling.")
    plant = {f.name for f in fields(QuarterCarParams)} - {"name"}
    out = dict(params)
    truth = {k: v for k, v in params.items() if k in plant}
    if truth:  # the plant's own validation, on the merged values
        QuarterCarParams(**{**{k: system.params[k] for k in plant if k in system.params},
                            **truth})
    for k, v in params.items():
        if k in SMC_PARAMS:
            out[k] = SMC_PARAMS[k].check(v, "params ")
        elif k == "gm":
            out[k] = check_positive("params gm", v, unit="1/kg",
                                    fix="gm is 1/ms_nominal, e.g. 1/290.")
        elif k == "surface" and not isinstance(v, Surface):
            raise ParameterTypeError(f"params surface must be a Surface; received {v!r}.")
        elif k == "gain" and not isinstance(v, PolynomialGain):
            raise ParameterTypeError(f"params gain must be a PolynomialGain; received {v!r}.")
    return out


def simulate(system: ct.InputOutputSystem, road: Road, T: float | None = None, *,
             X0: Any = 0.0, params: dict[str, Any] | None = None, dt: float = 1e-3,
             rtol: float = 1e-6, atol: float = 1e-9, max_step: float | None = None,
             method: str = "RK45", engine: str = "python-control") -> ct.TimeResponseData:
    """Simulate a loop with inputs ``z, zdot`` driven by ``road``.

    Wraps :func:`control.input_output_response`. As python-control's documentation
    advises for inputs with short features, the solver's step is bounded
    (``max_step``) so that it cannot stride over a bump or a step's rise.

    Parameters
    ----------
    system : control.InputOutputSystem or SampledLoop
        A loop from :func:`~suspension_ctrl.blocks.closed_loop` or
        :func:`~suspension_ctrl.controllers.controller_loop` (inputs ``z, zdot``). A
        :class:`~suspension_ctrl.hardware.SampledLoop` (digital controller) runs with an
        explicit zero-order hold: ``scipy.integrate.solve_ivp`` on the continuous part's
        python-control dynamics over each sample interval with the demand held, the
        controller's python-control update at each sample.
    road : Road
        Road profile.
    T : float, optional
        Horizon, s (default: ``road.duration``).
    X0 : array_like or float
        Initial state (default 0: the static equilibrium, observer at rest).
    params : dict, optional
        Parameter overrides for every block (see :mod:`suspension_ctrl.blocks`).
    dt : float
        Output sampling interval, s.
    rtol, atol : float
        Solver tolerances (relative; absolute in the states' SI units).
    max_step : float, optional
        Largest solver step, s. Default: ``min(road.feature_time / 8, 0.01)``.
    method : str
        ``scipy.integrate.solve_ivp`` method.
    engine : {"python-control", "compiled", "auto"}
        ``"python-control"`` (the reference): :func:`control.input_output_response`.
        ``"compiled"``: the batch engine's kernel for this one loop (fixed-step RK4 at
        ``dt/2``, tested equal to the reference to 1e-6 of the peak), for loops built by
        :func:`~suspension_ctrl.controllers.controller_loop` from rest without
        ``params`` overrides; ``rtol``, ``atol``, ``max_step`` and ``method`` do not apply.
        ``"auto"``: compiled when it can, else python-control; ``resp.params["engine"]``
        says which ran.

    Returns
    -------
    control.TimeResponseData
        Outputs and states of ``system`` (with a controller and observer also ``e``, the
        true lumped uncertainty ``body_acc - gm u`` of eq. 17, and ``e_tilde = e - ehat``,
        m/s^2); inputs ``z`` (m) and ``zdot`` (m/s) sampled
        from the road; ``params`` holds the merged parameters.

    Examples
    --------
    >>> from suspension_ctrl import roads, smc_dob_loop
    >>> resp = simulate(smc_dob_loop(), roads.two_bump(), T=1.0)
    >>> resp.outputs.shape[1] == resp.time.size
    True
    """
    from .hardware import SampledLoop

    if isinstance(system, SampledLoop):
        return _sampled(system, road, T, params=params, dt=dt, rtol=rtol, atol=atol,
                        max_step=max_step, method=method, engine=engine, X0=X0)
    if not isinstance(system, ct.InputOutputSystem):
        raise ParameterTypeError(
            f"system must be a python-control system (e.g. smc_dob_loop()); received "
            f"{type(system).__name__}."
        )
    if list(system.input_labels) != ["z", "zdot"]:
        raise ParameterError(
            f"system inputs must be ['z', 'zdot']; received {list(system.input_labels)}. "
            "Build the loop with closed_loop(...) or smc_dob_loop(...)."
        )
    if engine not in ("python-control", "compiled", "auto"):
        raise ParameterError(f"engine must be 'python-control', 'compiled' or 'auto'; received "
                             f"{engine!r}.")
    spec = getattr(system, "_sc_spec", None)
    if _use_compiled(spec, params, X0, engine):
        return _compiled(system, spec, road, T, dt)
    params = _check_overrides(system, params)
    src = road_source(road)
    T = check_positive("simulate T", road.duration if T is None else T, unit="s")
    warn_horizon(road, T)
    dt = check_positive("simulate dt", dt, unit="s")
    if max_step is None:
        max_step = min(road.feature_time / 8.0, 0.01)
    max_step = check_positive("simulate max_step", max_step, unit="s")
    n = int(math.floor(T / dt + 1e-9)) + 1
    t_eval = np.linspace(0.0, (n - 1) * dt, n)
    blocks = getattr(system, "_sc_blocks", None)
    if blocks is not None:
        aug = ct.interconnect([*blocks, src], inputs=[], outputs=list(system.output_labels),
                              name=f"{system.name}+road")
        rename = {f"{b.name}_{s}": s for b in blocks for s in b.state_labels}
    else:
        aug = ct.interconnect([src, system], inputs=[], outputs=list(system.output_labels),
                              name=f"{system.name}+road")
        rename = {f"{system.name}_{s}": s for s in system.state_labels}
    try:
        resp = ct.input_output_response(
            aug, t_eval, 0.0, X0=X0, params=params,
            solve_ivp_method=method,
            solve_ivp_kwargs={"rtol": rtol, "atol": atol, "max_step": max_step},
        )
    except RuntimeError as exc:
        raise SimulationError(
            f"the solver failed ({exc}); the loop probably diverged. Reduce the gains or the "
            "road amplitude, or check the nominal parameters."
        ) from None
    states = resp.states
    # python-control names joined states "<block>_<state>"; give back the block's names
    labels = [rename.get(s, s) for s in resp.state_labels]
    if states is not None and not np.all(np.isfinite(states)):
        raise SimulationError(
            "the simulation diverged (NaN/inf states); the gains or the road are outside "
            "what the loop can follow. Reduce the gains or the road amplitude."
        )
    merged = dict(system.params)
    merged.update(params)
    outputs, out_labels = resp.outputs, list(system.output_labels)
    if {"body_acc", "u", "ehat"} <= set(out_labels) and "gm" in merged:
        # true lumped uncertainty of eq. (17): e = f + (g - gm) u = body_acc - gm u
        e = outputs[out_labels.index("body_acc")] - merged["gm"] * outputs[out_labels.index("u")]
        outputs = np.vstack([outputs, e, e - outputs[out_labels.index("ehat")]])
        out_labels += ["e", "e_tilde"]
    merged["engine"] = "python-control"
    return ct.TimeResponseData(
        resp.time, outputs, states, road(resp.time),
        output_labels=out_labels, state_labels=labels,
        input_labels=["z", "zdot"], title=f"{system.name} on {road.description}",
        sysname=system.name, params=merged, plot_inputs=True,
    )


def _use_compiled(spec: dict[str, Any] | None, params: Any, X0: Any, engine: str) -> bool:
    """Whether the batch kernel runs this call; refuses ``engine='compiled'`` with the reason."""
    why = ("the loop was not built by controllers.controller_loop" if spec is None
           else "params overrides need the python-control path" if params
           else "a non-zero X0 needs the python-control path" if np.any(np.asarray(X0) != 0)
           else None)
    if engine == "compiled" and why:
        raise ParameterError(f"engine='compiled' cannot run this call: {why}. Use "
                             "engine='auto' or 'python-control'.")
    return engine != "python-control" and why is None


def _compiled(system: ct.InputOutputSystem, spec: dict[str, Any], road: Road,
              T: float | None, dt: float) -> ct.TimeResponseData:
    """The loop of ``spec`` in the batch kernel, returned as simulate() returns it."""
    from . import equations as eq
    from .batch import controller_table, simulate_batch
    from .controllers import controller

    T = check_positive("simulate T", road.duration if T is None else T, unit="s")
    dt = check_positive("simulate dt", dt, unit="s")
    warn_horizon(road, T)
    c = controller(spec["name"])
    tab = controller_table(spec["name"], spec["values"], spec["params"],
                           nominal=spec["nominal"], u_max=spec["u_max"],
                           hardware=spec.get("hardware"))
    keep = ["x1", "x2", "x3", "x4", "dhat", "u", "body_acc", "susp_travel", "tyre_force",
            "u_demand"]
    res = simulate_batch(tab, road, T=T, h=dt / 2, dt=dt, keep=keep)
    if res.metrics["status"].iloc[0] != "ok":
        raise SimulationError(f"the simulation diverged ({res.metrics['status'].iloc[0]}); the "
                              "gains or the road are outside what the loop can follow.")
    sig = {k: v[0] for k, v in res.signals.items()}
    labels = list(system.output_labels)
    if c.kind == "smc" and "sigma" in labels:  # the SMC's signals from its states
        d = c.design(spec["values"])
        kind, a, b, cc = d.surface.code
        sigma = np.array([eq.surface_value(kind, a, b, cc, v) for v in sig["x1"]]) + sig["x2"]
        sig["sigma"] = sigma
        sig["ehat"] = (sig["dhat"] + np.array([eq.gain_value(d.gain.l1, d.gain.l3, v)
                                               for v in sigma]) if c.observer
                       else np.zeros_like(sigma))
    outputs = np.vstack([sig[k] for k in labels])
    own = [s.split("_")[-1] for s in getattr(system, "state_labels", [])] + (
        ["x1", "x2", "x3", "x4", "dhat"] if hasattr(system, "continuous") else [])
    states = [k for k in ("x1", "x2", "x3", "x4", "dhat") if k in own]
    merged = dict(getattr(system, "params", {}))
    if c.kind == "smc" and "ehat" in labels and "gm" in merged:
        e = sig["body_acc"] - merged["gm"] * sig["u"]
        outputs = np.vstack([outputs, e, e - sig["ehat"]])
        labels += ["e", "e_tilde"]
    merged["engine"] = "compiled"
    return ct.TimeResponseData(
        res.time, outputs, np.vstack([sig[k] for k in states]), road(res.time),
        output_labels=labels, state_labels=states, input_labels=["z", "zdot"],
        title=f"{system.name} on {road.description}", sysname=system.name, params=merged,
        plot_inputs=True)


def _sampled(loop: Any, road: Road, T: float | None, *, params: dict[str, Any] | None,
             dt: float, rtol: float, atol: float, max_step: float | None, method: str,
             engine: str, X0: Any) -> ct.TimeResponseData:
    """A :class:`~suspension_ctrl.hardware.SampledLoop` with an explicit zero-order hold."""
    from scipy.integrate import solve_ivp

    if engine not in ("python-control", "compiled", "auto"):
        raise ParameterError(f"engine must be 'python-control', 'compiled' or 'auto'; received "
                             f"{engine!r}.")
    if _use_compiled(loop.spec, params, X0, engine):
        return _compiled(loop, loop.spec, road, T, dt)
    if params:
        raise ParameterError("params overrides are not taken by a sampled-data loop; build "
                             "it with the values instead (controller_loop(..., params=...)).")
    if np.any(np.asarray(X0) != 0):
        raise ParameterError("a sampled-data loop starts from rest; X0 must be 0.")
    T = check_positive("simulate T", road.duration if T is None else T, unit="s")
    warn_horizon(road, T)
    dt = check_positive("simulate dt", dt, unit="s")
    if max_step is None:
        max_step = min(road.feature_time / 8.0, 0.01)
    ts = loop.hardware.sampling.ts
    src = road_source(road)
    blocks = loop.continuous._sc_blocks
    car = ct.interconnect([*blocks, src], inputs=["u_demand"],
                          outputs=list(loop.continuous.output_labels), name="car+road")
    ctrl = loop.controller
    n_out = int(math.floor(T / dt + 1e-9)) + 1
    t_out = np.arange(n_out) * dt
    n_samp = int(math.floor(T / ts + 1e-9)) + 1
    x = np.zeros(car.nstates)
    d = np.zeros(ctrl.nstates)
    u_hold = 0.0
    ys = np.empty((car.noutputs, n_out))
    held = np.empty(n_out)
    dh = np.zeros(n_out)
    labels = list(car.output_labels)
    i_u = labels.index("u")
    j = 0
    for k in range(n_samp):
        tk = k * ts
        y = car.output(tk, x, [u_hold])          # the sensors at t_k, with the old hold
        meas = np.concatenate([y[:4], [y[labels.index("body_acc")],
                                       y[labels.index("wheel_acc")], y[i_u]]])
        u_new = float(ctrl.output(tk, d, meas)[0])
        d = np.asarray(ctrl.dynamics(tk, d, meas), dtype=float)
        u_hold = u_new
        t1 = min((k + 1) * ts, T) if k + 1 < n_samp else T
        sel = [q for q in range(j, n_out) if t_out[q] < t1 - 1e-12 or (k + 1 == n_samp)]
        te = t_out[sel]
        if t1 > tk:
            sol = solve_ivp(lambda t, xx, uh=u_hold: car.dynamics(t, xx, [uh]), (tk, t1), x,
                            method=method, t_eval=np.append(te, t1) if te.size else [t1],
                            rtol=rtol, atol=atol, max_step=max_step)
            if not sol.success or not np.all(np.isfinite(sol.y)):
                raise SimulationError("the sampled-data simulation diverged; the controller "
                                      "cannot hold this loop at this sample time.")
            xs = sol.y
        else:
            xs = x[:, None]
        for q_i, q in enumerate(sel):
            ys[:, q] = car.output(t_out[q], xs[:, q_i], [u_hold])
            held[q] = u_hold
            dh[q] = d[5] if d.size > 5 else 0.0
        j = sel[-1] + 1 if sel else j
        x = xs[:, -1]
    keep = [q for q, k in enumerate(labels) if k != "wheel_acc"]
    outputs = np.vstack([ys[keep], held])
    out_labels = [labels[q] for q in keep] + ["u_demand"]
    states = np.vstack([ys[:4], dh])
    return ct.TimeResponseData(
        t_out, outputs, states, road(t_out), output_labels=out_labels,
        state_labels=["x1", "x2", "x3", "x4", "dhat"], input_labels=["z", "zdot"],
        title=f"{loop.name} on {road.description}", sysname=loop.name,
        params={"engine": "python-control", "ts": ts}, plot_inputs=True)
