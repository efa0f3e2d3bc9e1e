"""Sweeps: spaces, encoding, executors (processes, dask), checkpoints and SIGKILL resume."""

import concurrent.futures as cf
import multiprocessing
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

import suspension_ctrl as sc
from suspension_ctrl import batch, roads, sweep
from suspension_ctrl.design import default_design

ROADS = [roads.bump(), roads.step()]


def test_spaces():
    g = sweep.grid(S=[2.0, 5.0], phi=[0.02, 0.05, 0.1])
    assert g.shape == (6, 2) and set(g["S"]) == {2.0, 5.0}
    a = sweep.latin_hypercube(50, seed=3, S=(1, 20), ms_scale=(0.8, 1.2))
    b = sweep.latin_hypercube(50, seed=3, S=(1, 20), ms_scale=(0.8, 1.2))
    pd.testing.assert_frame_equal(a, b)
    # Latin hypercube: exactly one sample per stratum in every dimension
    for col, (lo, hi) in {"S": (1, 20), "ms_scale": (0.8, 1.2)}.items():
        strata = np.floor((a[col] - lo) / (hi - lo) * 50).astype(int)
        assert sorted(strata) == list(range(50))
    r = sweep.random_space(1000, seed=1, K=(5, 40))
    assert r["K"].between(5, 40).all() and abs(r["K"].mean() - 22.5) < 1.0
    assert sweep.cross(g, r.head(4)).shape == (24, 3)
    assert sweep.explicit([{"S": 3.0}, {"K": 9.0}]).shape == (2, 2)


@pytest.mark.parametrize("call, match", [
    (lambda: sweep.grid(), "at least one axis"),
    (lambda: sweep.grid(speed=[1]), r"unknown space column\(s\) \['speed'\]"),
    (lambda: sweep.latin_hypercube(5, 0, S=(3, 1)), "finite low < high"),
    (lambda: sweep.random_space(5, 0, S=3), r"must be \(low, high\)"),
    (lambda: sweep.sweep(sweep.grid(family=["spline"]), ROADS, progress=False),
     "unknown surface family"),
    (lambda: sweep.sweep(sweep.grid(S=[1.0]), ROADS, chunk_size=0), "chunk_size"),
])
def test_space_errors(call, match):
    with pytest.raises(sc.ParameterError, match=match):
        call()


def test_encoding_matches_design_objects():
    space = sweep.explicit([
        {"family": "linear", "S": 8.0, "K": 20.0, "L": 80.0},
        {"family": "tanh", "S": 3.0, "S0": 12.0, "width": 0.02, "phi": 0.1},
        {"family": "cubic", "S": 4.0, "S3": 3e4, "ms_scale": 1.2, "controller": "smc"},
    ])
    df = sweep.sweep(space, ROADS, T=1.0, progress=False)
    p = sc.lin_kanellakopoulos()
    d0 = default_design()
    designs = [d0.replace(surface=sc.LinearSurface(8.0), K=20.0, gain=sc.LinearGain(80.0)),
               d0.replace(surface=sc.TanhSurface(3.0, 12.0, 0.02), phi=0.1),
               d0.replace(surface=sc.CubicSurface(4.0, 3e4))]
    truths = [p, p, p.replace(ms=1.2 * p.ms)]
    tab = batch.design_table([d for d in designs for _ in ROADS],
                             params=[t for t in truths for _ in ROADS],
                             nominal=p, controller=["smc-dob"] * 4 + ["smc"] * 2,
                             road=[0, 1] * 3)
    ref = batch.simulate_batch(tab, ROADS, T=1.0).metrics
    np.testing.assert_allclose(df["peak_x1"], ref["peak_x1"], rtol=1e-12)
    assert list(df["road"]) == ["bump", "step"] * 3
    assert list(df["design_id"]) == [0, 0, 1, 1, 2, 2]


def test_mass_uncertainty_is_one_call():
    mc = sweep.random_space(40, seed=5, ms_scale=(0.8, 1.2))
    df = sweep.sweep(mc, [roads.two_bump()], T=1.5, progress=False)
    assert (df["status"] == "ok").all()
    passive = sweep.sweep(sweep.explicit([{"controller": "passive"}]), [roads.two_bump()],
                          T=1.5, progress=False)
    cut = 1 - df["peak_x1"] / passive["peak_x1"].iloc[0]
    assert cut.min() > 0.8  # SMC + DOB keeps > 80 % cut over +-20 % sprung mass


@pytest.mark.slow  # a second process or cluster: part of .ci/run's slow pass
def test_process_executor_same_table():
    space = sweep.grid(S=[2.0, 6.0, 12.0], phi=[0.02, 0.1])
    a = sweep.sweep(space, ROADS, T=0.5, progress=False, chunk_size=3)
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
        b = sweep.sweep(space, ROADS, T=0.5, progress=False, chunk_size=3, executor=ex)
    pd.testing.assert_frame_equal(a, b)
    with cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as ex:
        with pytest.raises(sc.ParameterError, match="get_context\\('spawn'\\)"):
            sweep.sweep(space, ROADS, T=0.5, progress=False, executor=ex)


@pytest.mark.slow  # a second process or cluster: part of .ci/run's slow pass
def test_dask_local_cluster_executor():
    distributed = pytest.importorskip("distributed")
    space = sweep.grid(S=[2.0, 6.0, 12.0], phi=[0.02, 0.1])
    a = sweep.sweep(space, ROADS, T=0.5, progress=False, chunk_size=4)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        b = sweep.sweep(space, ROADS, T=0.5, progress=False, chunk_size=4,
                        executor=client.get_executor())
    pd.testing.assert_frame_equal(a, b)


def test_progress_bar_and_quiet(capsys):
    sweep.sweep(sweep.grid(S=[2.0]), ROADS, T=0.2, progress=False)
    assert capsys.readouterr().err == ""
    sweep.sweep(sweep.grid(S=[2.0]), ROADS, T=0.2, progress=True)
    assert "sweep" in capsys.readouterr().err


SCRIPT = textwrap.dedent("""
    import sys
    from suspension_ctrl import roads, sweep
    space = sweep.grid(S=[float(s) for s in range(1, 41)], phi=[0.02, 0.05, 0.1])
    sweep.sweep(space, [roads.bump(), roads.step()], T=2.0, chunk_size=4,
                checkpoint=sys.argv[1], progress=False)
""")


@pytest.mark.slow  # a second process or cluster: part of .ci/run's slow pass
def test_checkpoint_resume_after_sigkill(tmp_path):
    ck = tmp_path / "ck"
    script = tmp_path / "run.py"
    script.write_text(SCRIPT)
    proc = subprocess.Popen([sys.executable, str(script), str(ck)])
    n_chunks = 40 * 3 * 2 // 4
    try:
        deadline = time.time() + 240
        while time.time() < deadline:
            parts = list(ck.glob("part-*.parquet")) if ck.exists() else []
            if len(parts) >= 5:
                break
            if proc.poll() is not None:
                pytest.fail("the sweep finished before it could be killed; enlarge it")
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    before = {p.name: (p.stat().st_mtime_ns, p.stat().st_size) for p in ck.glob("part-*")}
    assert 5 <= len(before) < n_chunks                 # killed mid-run
    space = sweep.grid(S=[float(s) for s in range(1, 41)], phi=[0.02, 0.05, 0.1])
    rl = [roads.bump(), roads.step()]
    resumed = sweep.sweep(space, rl, T=2.0, chunk_size=4, checkpoint=ck, progress=False)
    done_before = sorted(int(n[5:10]) for n in before)
    assert resumed.attrs["resumed_chunks"] == done_before          # no finished chunk lost
    assert set(resumed.attrs["computed_chunks"]).isdisjoint(done_before)  # none twice
    assert sorted(resumed.attrs["computed_chunks"] + done_before) == list(range(n_chunks))
    for name, stamp in before.items():                              # untouched on resume
        p = ck / name
        assert (p.stat().st_mtime_ns, p.stat().st_size) == stamp
    fresh = sweep.sweep(space, rl, T=2.0, chunk_size=4, progress=False)
    pd.testing.assert_frame_equal(resumed, fresh)
    again = sweep.sweep(space, rl, T=2.0, chunk_size=4, checkpoint=ck, progress=False)
    assert again.attrs["computed_chunks"] == []


def test_checkpoint_of_another_sweep_is_refused(tmp_path):
    sweep.sweep(sweep.grid(S=[2.0]), ROADS, T=0.2, checkpoint=tmp_path, progress=False)
    with pytest.raises(sc.ParameterError, match="belongs to a different sweep"):
        sweep.sweep(sweep.grid(S=[3.0]), ROADS, T=0.2, checkpoint=tmp_path, progress=False)


def test_pareto_front_brute_force(rng):
    df = pd.DataFrame(rng.normal(size=(300, 3)), columns=list("abc"))
    mask = sweep.pareto_front(df, list("abc"))
    v = df.to_numpy()
    for i in range(len(v)):
        dominated = any(np.all(v[j] <= v[i]) and np.any(v[j] < v[i]) for j in range(len(v)))
        assert mask[i] == (not dominated)


def test_surface_study_small():
    df = sweep.surface_study(S_values=[3.0, 5.0], phi_values=[0.05], ms_scales=[1.0], T=1.0,
                             progress=False)
    assert set(df["family"]) == {"linear", "tanh", "cubic"}
    assert set(df["road"]) == {"step", "two_bump", "isoC20"}
    default = df[(df.family == "linear") & (df.S == 5.0) & (df.phi == 0.05)]
    assert len(default) == 3 and (default["status"] == "ok").all()
    tanh = df[df.family == "tanh"]
    np.testing.assert_allclose(tanh["S0"], 3 * tanh["S"])


@pytest.mark.parametrize("space, match", [
    (sweep.grid(family=["tanh"], S0=[-12.0]), r"column 'S0' row 0: S0 must be > 0 \(in 1/s\)"),
    (sweep.grid(family=["cubic"], S3=[-1.0]), r"column 'S3' row 0: S3 must be >= 0"),
    (sweep.grid(controller=["skyhook"], c_sky=[100.0, -5.0]),
     r"column 'c_sky' row 1: c_sky must be >= 0 \(in N s/m\); received -5"),
    (sweep.grid(controller=["lqr"], r_force=[0.0]), r"column 'r_force' row 0: r_force must "
                                                    r"be > 0"),
    (sweep.grid(ms_scale=[-1.0]), r"column 'ms_scale' row 0: ms_scale must be > 0"),
    (sweep.grid(controller=["sky"]), r"unknown controller \['sky'\] in the space's controller"),
])
def test_invalid_component_parameters_are_refused_by_their_rule(space, match):
    # before: a tanh surface with S0 < 0 ran with status "ok", a cubic with S3 < 0 came
    # back "diverged"; now the same rule as the objects' refuses the column
    with pytest.raises(sc.ParameterError, match=match):
        sweep.sweep(space, [sc.roads.two_bump()], T=0.5, progress=False)


def test_lti_controllers_in_a_sweep_match_their_single_runs():
    space = sweep.grid(controller=["skyhook", "lqr", "groundhook"])
    df = sweep.sweep(space, [sc.roads.two_bump()], T=2.0, progress=False)
    for i, name in enumerate(["skyhook", "lqr", "groundhook"]):
        one = sc.batch.simulate_batch(sc.batch.controller_table(name), sc.roads.two_bump(),
                                      T=2.0).metrics
        assert df.loc[i, "wk_rms_body_acc"] == pytest.approx(one["wk_rms_body_acc"].iloc[0],
                                                             rel=1e-12)


# ---- bounded-memory sweeps and the robustness Monte Carlo ---------------------------------
def test_chunking_does_not_change_results():
    space = sweep.latin_hypercube(9, seed=2, S=(2.0, 12.0), cs_scale=(0.7, 1.3))
    rd = [roads.bump(), roads.two_bump()]
    a = sweep.sweep(space, rd, T=1.0, chunk_size=2, progress=False)
    b = sweep.sweep(space, rd, T=1.0, chunk_size=4096, progress=False)
    pd.testing.assert_frame_equal(a, b)


def test_scaled_damper_matches_python_control():
    # the kernel scales the damper's unit table by the row's c0: check it independently
    space = sweep.explicit([{"controller": "passive", "cs_scale": 1.27}])
    df = sweep.sweep(space, [roads.two_bump()], T=2.0, progress=False)
    p = sc.lin_kanellakopoulos()
    d = p.damper
    truth = p.replace(cs=sc.params.DamperVariation(1.27 * d.c0, d.amplitude, d.freq, d.phase))
    ref = sc.simulate(sc.passive_loop(truth), roads.two_bump(), 2.0, rtol=1e-10, atol=1e-13)
    peak = float(np.max(np.abs(ref.outputs[0])))
    # 1e-6: the batch engine's accuracy bar against tight python-control runs
    assert df.loc[0, "peak_x1"] == pytest.approx(peak, rel=1e-6)


def test_collect_false_streams_to_parts_and_the_summary_reads_them(tmp_path):
    kept = sweep.robustness_mc(24, T=0.5, seed=4, progress=False)
    streamed = sweep.robustness_mc(24, T=0.5, seed=4, progress=False, collect=False,
                                       checkpoint=tmp_path / "parts", chunk_size=4)
    assert len(streamed) == 0 and len(streamed.attrs["parts"]) > 1
    pd.testing.assert_frame_equal(sweep.mc_summary(kept), sweep.mc_summary(streamed))
    s = sweep.mc_summary(kept)
    assert set(s["controller"]) == {"smc-dob", "skyhook", "lqr"} and s["runs"].sum() == 24


@pytest.mark.parametrize("call, match", [
    (lambda: sweep.sweep(sweep.grid(S=[5.0]), [roads.bump()], collect=False,
                             progress=False), "give checkpoint=FOLDER"),
    (lambda: sweep.robustness_mc(3), "fewer than one per controller and road"),
    (lambda: sweep.robustness_mc(60, controllers=["sky"]), "unknown controller 'sky'"),
    (lambda: sweep.robustness_mc(1.5), "runs must be a whole number"),
])
def test_monte_carlo_errors(call, match):
    with pytest.raises(sc.ParameterError, match=match):
        call()


def test_montecarlo_command(tmp_path, capsys):
    from suspension_ctrl.cli import main

    assert main(["montecarlo", "--runs", "60", "--T", "0.5", "--out", str(tmp_path),
                 "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "60 runs in" in out and "peak RSS" in out
    assert len(pd.read_csv(tmp_path / "summary.csv")) == 6
    assert main(["montecarlo", "--runs", "60", "--dask", "1", "--scheduler", "tcp://x:1",
                 "--out", str(tmp_path / "b")]) == 2
    assert "not both" in capsys.readouterr().err
