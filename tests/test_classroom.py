"""The classroom demo's callback, its fallback without widgets, and the demo command."""

import numpy as np
import pytest

import suspension_ctrl as sc
from suspension_ctrl import classroom
from suspension_ctrl.cli import main


@pytest.mark.parametrize("controller, values", [("smc-dob", {"S": 8.0, "K": 30.0}),
                                                ("skyhook", {"c_sky": 3000.0}),
                                                ("lqr", {})])
def test_callback_draws_the_controller_against_passive(controller, values):
    fig = classroom.demo_figure(controller, road="two_bump", T=2.0, **values)
    ax = fig.axes[0]
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert "passive" in labels and sc.controllers.REGISTRY[controller].label in labels
    # the drawn x1 is the compiled simulation's x1 (independent python-control run)
    loop = sc.controllers.controller_loop(controller, values=values)
    ref = sc.simulate(loop, sc.roads.two_bump(), 2.0)
    drawn = ax.get_lines()[labels.index(sc.controllers.REGISTRY[controller].label)].get_ydata()
    assert "[mm]" in ax.get_ylabel()
    drawn = np.asarray(drawn) / 1e3   # drawn in millimetres
    assert np.max(np.abs(drawn - ref.outputs[0])) <= 1e-4 * np.max(np.abs(ref.outputs[0]))


def test_redraw_reuses_the_figure():
    fig = classroom.demo_figure("smc-dob", T=1.0)
    again = classroom.demo_figure("smc-dob", T=1.0, S=10.0, fig=fig)
    assert again is fig and len(fig.axes) == 4


def test_without_widgets_it_is_a_static_figure():
    out = classroom.interactive()
    assert hasattr(out, "axes")


@pytest.mark.parametrize("kwargs, match", [({"road": "cobbles"}, r"road must be one of"),
                                           ({"controller": "sky"}, r"unknown controller"),
                                           ({"belief": 0.0}, r"belief must be > 0"),
                                           ({"S": -1.0}, r"smc-dob S must be > 0")])
def test_callback_rejects(kwargs, match):
    args = {"controller": "smc-dob", **kwargs}
    with pytest.raises(sc.ParameterError, match=match):
        classroom.demo_figure(args.pop("controller"), T=0.5, **args)


def test_demo_command_says_how(capsys):
    assert main(["demo", "--print-only"]) == 0
    assert "00_classroom.ipynb" in capsys.readouterr().out


def test_a_slider_change_updates_the_lines_in_place():
    fig = classroom.demo_figure("smc-dob", T=2.0)
    axes_before = list(fig.axes)
    fig = classroom.demo_figure("skyhook", T=2.0, c_sky=4000.0, fig=fig)
    assert list(fig.axes) == axes_before          # same axes: only the data changed
    fresh = classroom.demo_figure("skyhook", T=2.0, c_sky=4000.0)
    for ax_a, ax_b in zip(fig.axes, fresh.axes, strict=True):
        a, b = ax_a.get_lines()[1], ax_b.get_lines()[1]
        assert a.get_label() == b.get_label() == "skyhook"
        assert np.array_equal(a.get_ydata(), b.get_ydata())
        lo, hi = ax_a.get_ylim()
        assert lo <= np.min(a.get_ydata()) and np.max(a.get_ydata()) <= hi  # rescaled
