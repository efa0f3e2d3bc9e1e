"""The controller comparison and the trade-off study."""

import numpy as np
import pandas as pd
import pytest
from recording_bar import recording_bar

import suspension_ctrl as sc
from suspension_ctrl import controllers
from suspension_ctrl.cli import main
from suspension_ctrl.studies import compare

P = sc.lin_kanellakopoulos()
STATIC = (P.ms + P.mu) * P.g


SMALL = {
    "hinf": {"w_acc": [0.25, 1.0], "w_travel": [6.3, 25.0]},
    "lqr": {"q_acc": [0.1, 1.0, 10.0], "q_tyre": [0.0, 4e3, 4e4]},
}
BARS = []  # the progress bars the fixture's compare() opened


_RecordingBar = recording_bar(BARS)


@pytest.fixture(scope="module")
def result():
    # smaller grids for H-infinity (60 ms a synthesis) and LQR; the rule is the same
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(compare, "bar", _RecordingBar)
        return compare.compare(P, T=4.0, grids=SMALL, progress=True)


def test_every_registered_controller_on_every_road(result):
    t = result.table
    assert set(t["controller"]) == set(controllers.REGISTRY)
    assert set(t["road"]) == {"step", "two_bump", "isoC20", "isoD20"}
    assert (t["status"] == "ok").all()
    assert t["rule"].str.len().gt(5).all()  # every row says how it was tuned


@pytest.mark.parametrize("name", list(compare.TUNING_GRIDS))
def test_the_rule_holds_for_every_tuned_controller(result, name):
    # the limits are met, recomputed from the python-control linear loop
    values = result.values[name]
    sysl = controllers.controller(name).linear(values, P)
    rms = sc.frequency.iso8608_rms(sysl, "C", 20.0, static_load=STATIC)
    assert rms["rms_u"] <= result.reference_rms_u * (1 + 1e-9)
    assert rms["rms_tyre_load_ratio"] <= 1 / 3 and rms["rms_susp_travel"] <= 0.025
    assert np.max(sysl.poles().real) <= -0.5


def test_compare_shows_the_parameter_choice_and_the_runs_step_by_step(result):
    # before: compare() was silent for its whole run (no progress argument)
    by = {b.desc: b for b in BARS}
    assert set(by) == {"compare: parameters", "compare: runs"}
    grids = {n: SMALL.get(n, g) for n, g in compare.TUNING_GRIDS.items()}
    want = 1 + sum(int(np.prod([len(v) for v in g.values()])) for g in grids.values())
    assert by["compare: parameters"].total == want == by["compare: parameters"].n
    runs = 4 * len(controllers.REGISTRY)  # every controller on 4 roads
    assert by["compare: runs"].total == runs == by["compare: runs"].n
    assert all(b.enabled for b in BARS)


@pytest.mark.slow  # 32 more runs of 4 s: an equivalence guard, not a default-pass check
def test_runs_road_by_road_equal_one_batch(result):
    # the runs go road by road (a bar that moves); one batch of every row gives the same
    from suspension_ctrl.engine import controller_table, simulate_batch

    rds = compare.compare_roads(4.0)
    names = list(controllers.REGISTRY)
    tab = pd.concat(
        [controller_table(n, result.values[n], P, road=r) for r in range(4) for n in names],
        ignore_index=True,
    )
    whole = simulate_batch(tab, rds, T=4.0).metrics
    for col in ("wk_rms_body_acc", "rms_u", "peak_susp_travel"):
        np.testing.assert_array_equal(result.table[col].to_numpy(), whole[col].to_numpy())


def test_best_under_limits_calls_on_point_once_per_grid_point():
    seen = []
    grid = {"c_sky": [500.0, 2000.0, 8000.0]}
    compare.best_under_limits("skyhook", P, 1e4, grid, on_point=lambda: seen.append(1))
    assert len(seen) == compare.grid_size(grid) == 3


def test_best_under_limits_is_the_grid_optimum():
    # against every grid point by brute force
    grid = {"c_sky": list(np.geomspace(500.0, 1.5e4, 12))}
    values, rms = compare.best_under_limits("skyhook", P, 250.0, grid)
    ok = []
    for c in grid["c_sky"]:
        r = sc.frequency.iso8608_rms(
            controllers.controller("skyhook").linear({"c_sky": c}, P), "C", 20.0, static_load=STATIC
        )
        if r["rms_u"] <= 250.0 and r["rms_tyre_load_ratio"] <= 1 / 3:
            ok.append(r["wk_rms_body_acc"])
    assert rms["wk_rms_body_acc"] == pytest.approx(min(ok), rel=1e-12)


def test_pareto_fronts_are_not_dominated():
    # the swept families and one designed (every family: test_fronts, slow)
    df = compare.pareto_study(P, T=3.0, n=3, families=["LQR", "SMC + DOB", "SMC state, placed"])
    for (road, fam), sub in df[df["status"] == "ok"].groupby(["road", "family_name"]):
        for obj, col in compare.FRONT_OBJECTIVES.items():  # tyre load, travel, mean power
            front = sub[sub[col]]
            assert len(front), (road, fam, obj)
            for _, p in front.iterrows():
                dominated = (
                    (sub["wk_rms_body_acc"] < p["wk_rms_body_acc"]) & (sub[obj] < p[obj])
                ).any()
                assert not dominated, (road, fam, obj)
        # the least-power and the least-Wk designs are on the power front by definition
        assert sub.loc[sub["wk_rms_body_acc"].idxmin(), "front_power"]
        assert sub.loc[sub["mean_positive_power"].idxmin(), "front_power"]
    gap = compare.front_gap(df, "isoC20")
    assert {"ratio", "LQR_wk_rms_body_acc"} <= set(gap.columns)


@pytest.mark.slow  # the whole command with its study: the functions are tested above
def test_compare_command_writes_the_table_and_figures(tmp_path, capsys):
    # two swept families keep the fronts to a minute: every family is test_fronts' work
    argv = ["compare", "--T", "3", "--families", "SMC + DOB, SMC travel", "--out", str(tmp_path)]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "compare: parameters" in err and "compare: runs" in err  # bars unless --quiet
    assert "how each controller's parameters were chosen" in out
    assert "Each family's front against the LQ front" in out
    for fam in ("SMC + DOB", "SMC travel"):  # one line per family, road and abscissa
        assert sum(line.strip().startswith(fam + " ") for line in out.splitlines()) == 4
    for f in (
        "compare.csv",
        "compare_bars.png",
        "compare_two_bump.png",
        "fronts_isoC20.png",
        "fronts_two_bump.png",
    ):
        assert (tmp_path / f).stat().st_size > 1000
    fams = set(pd.read_csv(tmp_path / "pareto.csv")["family_name"])
    assert fams == {"LQR", "SMC + DOB", "SMC travel"}  # LQR joins as the reference


def test_compare_command_refuses_an_unknown_family_before_it_compares(monkeypatch, capsys):
    def no_comparison(*a, **k):
        raise AssertionError("compare ran before the families were checked")

    monkeypatch.setattr(compare, "compare", no_comparison)
    assert main(["compare", "--families", "SMC travel,SMC sideways", "--out", "x"]) == 2
    assert "unknown front families ['SMC sideways']; expected some of" in capsys.readouterr().err


@pytest.mark.parametrize(
    "hardware, longest",
    [
        (None, "10000 s"),
        # the 3 ms spool (333 1/s) sets the step to 0.03/333 s, rounded down to divide 1 ms:
        # 1e-3/12 s, so 2e7 steps are 1666.67 s
        (sc.hardware.Hardware(sc.hardware.hydraulic()), "1666.67 s"),
    ],
)
def test_a_horizon_the_engine_refuses_is_refused_before_the_tuning(hardware, longest, monkeypatch):
    # the tuning and the grids take minutes; a horizon longer than MAX_STEPS steps is
    # refused first, at the length the actuator's step allows
    def no_tuning(*a, **k):
        raise AssertionError("tune ran before the horizon was checked")

    monkeypatch.setattr(compare, "tune", no_tuning)
    with pytest.raises(sc.ParameterError, match=f"longer than a run.*pass at most {longest}"):
        compare.compare(P, T=5000.0 if hardware else 1e7, hardware=hardware)


def test_comfort_measures_and_power_in_the_table(result):
    # ISO 2631-1's shock measures and the actuator's power per controller and road; the
    # power-mean inequality bounds them independently of the reducer: RMS <= (mean a^4)^1/4
    # <= peak, i.e. 1 <= VDV / (a_w T^1/4) <= crest factor
    t = result.table.set_index(["controller", "road"])
    for c in ("vdv_body_acc", "mtvv_body_acc", "crest_factor", "vdv_ratio"):
        assert t[c].notna().all() and (t[c] > 0).all(), c
    assert (t["vdv_ratio"] >= 1.0).all()
    assert (t["vdv_ratio"] <= t["crest_factor"]).all()
    bumps = t.xs("two_bump", level="road")
    assert set(bumps.index) == set(controllers.REGISTRY)
    # passive applies no force: no power; energy per km only where the road has a speed
    assert t.loc[("passive", "isoC20"), "mean_positive_power"] == 0.0
    assert t.xs("step", level="road")["energy_per_km"].isna().all()
    iso = t.xs("isoC20", level="road")
    np.testing.assert_allclose(iso["energy_per_km"], 1000.0 * iso["mean_positive_power"] / 20.0)


# ---- the semi-active rows on the command line (issue 22) ------------------------------------
@pytest.mark.parametrize(
    "flags, message",
    [
        (
            ["--semi-active", "hydraulic"],
            "--semi-active takes a semi-active damper, one of ['variable-damper', 'mr-damper']; "
            "received 'hydraulic'. E.g. --semi-active variable-damper:tau_c=0.005",
        ),
        (
            ["--semi-active", "variable-damper:tau_c=0"],
            "--semi-active: actuator variable-damper tau_c must be > 0",
        ),
        (
            ["--semi-active", "variable-damper:c_min=5000"],
            "--semi-active: actuator variable-damper c_min must be <= c_max",
        ),
        (
            ["--semi-active", "--sample-time", "0.001"],
            "received --actuator ideal --sample-time 0.001. Drop --actuator and --sample-time",
        ),
        (
            ["--semi-active", "mr-damper", "--actuator", "first-order"],
            "received --actuator first-order. Drop --actuator and --sample-time",
        ),
    ],
)
def test_compare_command_refuses_a_bad_semi_active_damper_before_it_compares(
    flags, message, monkeypatch, capsys
):
    def no_comparison(*a, **k):
        raise AssertionError("compare ran before --semi-active was checked")

    monkeypatch.setattr(compare, "compare", no_comparison)
    assert main(["compare", *flags, "--out", "x"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


@pytest.mark.slow  # the damper rows of every controller on four roads (and its fixture)
def test_compare_command_writes_the_semi_active_rows(result, tmp_path, monkeypatch, capsys):
    # the module's comparison (T = 4 s) stands in for the command's own (minutes of
    # tuning); the damper rows are run by the command, on a 5 ms damper
    with_margins = compare.CompareResult(
        result.table.assign(rs_margin=1.0, rs_margin_at_most=1.0),
        result.values,
        result.rules,
        result.reference_rms_u,
        result.responses,
    )
    monkeypatch.setattr(compare, "compare", lambda *a, **k: with_margins)
    # the command's figures are test_compare_command_writes_the_table_and_figures' work
    from suspension_ctrl import plots

    for fn in ("plot_bars", "plot_margins", "plot_responses", "save_figure"):
        monkeypatch.setattr(plots, fn, lambda *a, **k: None)
    argv = ["compare", "--T", "4", "--no-pareto", "--quiet", "--out", str(tmp_path)]
    assert main([*argv, "--semi-active", "variable-damper:tau_c=0.005"]) == 0
    out = capsys.readouterr().out
    assert "on the variable damper 300-4000 N s/m, 5 ms, clipped:" in out
    sa = pd.read_csv(tmp_path / "compare_semiactive.csv")
    assert set(sa["device"]) == {"active", "semi-active", "passive"}
    assert (sa["status"] == "ok").all()
    semi = sa[sa["device"] == "semi-active"].set_index(["controller", "road"])
    assert set(semi.index.get_level_values(0)) == set(controllers.REGISTRY) - {"passive"}
    # the active rows are the comparison's own, unchanged
    act = sa[sa["device"] == "active"].set_index(["controller", "road"])
    ref = result.table.set_index(["controller", "road"])
    assert np.allclose(act["wk_rms_body_acc"], ref.loc[act.index, "wk_rms_body_acc"], rtol=0)
    # the printed line of a road names passive and each controller active -> semi-active
    line = next(s for s in out.splitlines() if s.strip().startswith("isoC20:"))
    p = float(sa.query("road == 'isoC20' and device == 'passive'")["wk_rms_body_acc"].iloc[0])
    assert f"passive {p:.3f}" in line
    sky = semi.loc[("skyhook", "isoC20"), "wk_rms_body_acc"]
    assert f"skyhook {ref.loc[('skyhook', 'isoC20'), 'wk_rms_body_acc']:.3f} -> {sky:.3f}" in line
