"""Classroom demo: one plain callback that redraws a controller against the passive car.

:func:`demo_figure` is what a slider calls: it builds the loop from the registry, runs it
with the compiled engine (the batch kernel, a few ms), and draws ``x1``, travel, tyre
force and force against the passive car. :func:`interactive` wires it to ipywidgets
sliders where a widget front end exists and draws one static figure where none does.
``benchmarks/classroom_speed.py`` times the callback (target 150 ms).
"""

from __future__ import annotations

import functools
from typing import Any

import matplotlib
import matplotlib.pyplot as plt

from . import roads as roads_mod
from ._validation import ParameterError, check_positive
from .controllers import REGISTRY, controller_loop
from .params import QuarterCarParams, lin_kanellakopoulos
from .plots import controller_color, plot_responses, shown_scale
from .simulate import simulate

__all__ = ["DEMO_ROADS", "demo_figure", "interactive"]

#: The demo's roads: name -> factory of (speed m/s, horizon s).
DEMO_ROADS: dict[str, Any] = {
    "two_bump": lambda v, T: roads_mod.two_bump(duration=T),
    "step": lambda v, T: roads_mod.step(duration=T),
    "iso8608 C": lambda v, T: roads_mod.iso8608("C", v, duration=T),
    "sine 1.5 Hz": lambda v, T: roads_mod.sine(0.01, 1.5, duration=T),
}

_SIGNALS = ["x1", "susp_travel", "tyre_force", "u"]


@functools.lru_cache(maxsize=16)
def _passive(road: str, speed: float, T: float, params: QuarterCarParams) -> Any:
    return simulate(controller_loop("passive", params), DEMO_ROADS[road](speed, T), T,
                    engine="compiled")


def demo_figure(controller: str = "smc-dob", *, road: str = "two_bump", speed: float = 20.0,
                belief: float = 1.0, T: float = 5.0, params: QuarterCarParams | None = None,
                fig: matplotlib.figure.Figure | None = None,
                **values: float) -> matplotlib.figure.Figure:
    """Simulate ``controller`` and the passive car on ``road`` and draw both (the slider callback).

    Parameters
    ----------
    controller : str
        A name of :data:`~suspension_ctrl.controllers.REGISTRY`.
    road : str
        A key of :data:`DEMO_ROADS`.
    speed : float
        Vehicle speed for the ISO road, m/s.
    belief : float
        The controller's belief of the sprung mass over the truth, 1 (e.g. 1.2: 20 % high).
    T : float
        Horizon, s.
    params : QuarterCarParams, optional
        Plant truth (default: Lin & Kanellakopoulos).
    fig : matplotlib.figure.Figure, optional
        Figure to redraw (a slider passes the same one each time).
    **values
        The controller's parameters (``S, K, kst, phi, L`` for SMC + DOB; ``c_sky`` for
        skyhook; ...), validated by their declarations.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = demo_figure("smc-dob", S=5.0, K=15.0, T=2.0)
    >>> len(fig.axes)
    4
    """
    params = lin_kanellakopoulos() if params is None else params
    if road not in DEMO_ROADS:
        raise ParameterError(f"road must be one of {list(DEMO_ROADS)}; received {road!r}.")
    belief = check_positive("belief", belief)
    T = check_positive("T", T, unit="s")
    speed = check_positive("speed", speed, unit="m/s")
    c = REGISTRY.get(controller)
    if c is None:
        raise ParameterError(f"unknown controller {controller!r}; expected one of "
                             f"{list(REGISTRY)}.")
    loop = controller_loop(controller, params, nominal=params.replace(ms=belief * params.ms),
                           values=values)
    resp = simulate(loop, DEMO_ROADS[road](speed, T), T, engine="compiled")
    passive = _passive(road, speed, T, params)
    title = f"{c.label} against the passive car, {DEMO_ROADS[road](speed, T).description}"
    if fig is not None and getattr(fig, "_sc_demo", None) == len(fig.axes) == len(_SIGNALS):
        # a slider change: new data in the same lines (no axes rebuilt: the cheap redraw)
        for ax, sig in zip(fig.axes, _SIGNALS, strict=True):
            scale = shown_scale(sig)
            base, active = ax.get_lines()[:2]
            base.set_data(passive.time, scale * passive.outputs[
                passive.output_labels.index(sig)])
            active.set_data(resp.time, scale * resp.outputs[resp.output_labels.index(sig)])
            active.set_color(controller_color(controller))
            active.set_label(c.label)
            ax.relim()
            ax.autoscale_view()
        fig.axes[0].legend(loc="upper right", fontsize="small")
        fig.texts[0].set_text(title) if fig.texts else fig.suptitle(title)
        return fig
    if fig is not None:
        fig.clear()
    responses = {"passive": passive, c.label: resp}
    colors = {"passive": controller_color("passive"), c.label: controller_color(controller)}
    fig = plot_responses(responses, _SIGNALS, fig=fig, colors=colors, tight=False, title=title)
    fig.subplots_adjust(left=0.15, right=0.97, bottom=0.06, top=0.94, hspace=0.12)
    fig._sc_demo = len(_SIGNALS)
    return fig


def interactive(controller: str = "smc-dob") -> Any:
    """Sliders for the demo in Jupyter; a static figure where widgets are not available.

    Parameters
    ----------
    controller : str
        The controller the sliders start with.

    Returns
    -------
    ipywidgets.Widget or matplotlib.figure.Figure
        The widget box (JupyterLab), or the default figure (a plain or headless run).

    Examples
    --------
    >>> out = interactive()   # without ipywidgets: one static figure
    >>> hasattr(out, "children") or hasattr(out, "axes")
    True
    """
    try:
        import ipywidgets as w
        from IPython import get_ipython
    except ImportError:
        return demo_figure(controller)
    shell = get_ipython()
    if shell is None or "IPKernelApp" not in getattr(shell, "config", {}):
        return demo_figure(controller)
    sliders = {
        "controller": w.Dropdown(options=list(REGISTRY), value=controller,
                                 description="controller"),
        "road": w.Dropdown(options=list(DEMO_ROADS), value="two_bump", description="road"),
        "speed": w.FloatSlider(20.0, min=5.0, max=40.0, step=1.0, description="speed m/s"),
        "belief": w.FloatSlider(1.0, min=0.8, max=1.2, step=0.05, description="ms belief"),
        "S": w.FloatLogSlider(5.0, base=10, min=-0.3, max=1.3, description="S 1/s"),
        "K": w.FloatLogSlider(15.0, base=10, min=0.0, max=2.0, description="K 1/s"),
        "kst": w.FloatSlider(0.5, min=0.0, max=3.0, step=0.1, description="kst m/s^2"),
        "phi": w.FloatLogSlider(0.05, base=10, min=-2.0, max=-0.7, description="phi m/s"),
        "L": w.FloatLogSlider(50.0, base=10, min=0.0, max=2.3, description="L 1/s"),
    }
    out = w.Output()
    fig = plt.figure(figsize=(8, 9))

    def redraw(_: Any = None) -> None:
        v = {k: s.value for k, s in sliders.items()}
        name = v.pop("controller")
        gains = {k: v.pop(k) for k in ("S", "K", "kst", "phi", "L")}
        gains = {k: g for k, g in gains.items() if k in REGISTRY[name].params}
        with out:
            out.clear_output(wait=True)
            demo_figure(name, fig=fig, **v, **gains)
            plt.show()

    for s in sliders.values():
        s.observe(redraw, names="value")
    redraw()
    return w.HBox([w.VBox(list(sliders.values())), out])
