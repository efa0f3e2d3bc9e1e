"""Sweeps: spaces, encoding, executors (processes, dask), checkpoints and SIGKILL resume."""

import concurrent.futures as cf
import json
import multiprocessing
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest
from reference import REFERENCE

import suspension_ctrl as sc
from suspension_ctrl import engine, roads, sweep
from suspension_ctrl.design import default_design
from suspension_ctrl.hardware import Hardware, first_order
from suspension_ctrl.studies import montecarlo, surface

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


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: sweep.grid(), "at least one axis"),
        (lambda: sweep.grid(speed=[1]), r"unknown space column\(s\) \['speed'\]"),
        (lambda: sweep.latin_hypercube(5, 0, S=(3, 1)), "finite low < high"),
        (lambda: sweep.random_space(5, 0, S=3), r"must be \(low, high\)"),
        (
            lambda: sweep.sweep(sweep.grid(family=["spline"]), ROADS, progress=False),
            "unknown surface family",
        ),
        (lambda: sweep.sweep(sweep.grid(S=[1.0]), ROADS, chunk_size=0), "chunk_size"),
    ],
)
def test_space_errors(call, match):
    with pytest.raises(sc.ParameterError, match=match):
        call()


def test_encoding_matches_design_objects():
    space = sweep.explicit(
        [
            {"family": "linear", "S": 8.0, "K": 20.0, "L": 80.0},
            {"family": "tanh", "S": 3.0, "S0": 12.0, "width": 0.02, "phi": 0.1},
            {"family": "cubic", "S": 4.0, "S3": 3e4, "ms_scale": 1.2, "controller": "smc"},
        ]
    )
    df = sweep.sweep(space, ROADS, T=1.0, progress=False)
    p = sc.lin_kanellakopoulos()
    d0 = default_design()
    designs = [
        d0.replace(surface=sc.LinearSurface(8.0), K=20.0, gain=sc.LinearGain(80.0)),
        d0.replace(surface=sc.TanhSurface(3.0, 12.0, 0.02), phi=0.1),
        d0.replace(surface=sc.CubicSurface(4.0, 3e4)),
    ]
    truths = [p, p, p.replace(ms=1.2 * p.ms)]
    tab = engine.design_table(
        [d for d in designs for _ in ROADS],
        params=[t for t in truths for _ in ROADS],
        belief=p,
        controller=["smc-dob"] * 4 + ["smc"] * 2,
        road=[0, 1] * 3,
    )
    ref = engine.simulate_batch(tab, ROADS, T=1.0).metrics
    np.testing.assert_allclose(df["peak_x1"], ref["peak_x1"], rtol=1e-12)
    assert list(df["road"]) == ["bump", "step"] * 3
    assert list(df["design_id"]) == [0, 0, 1, 1, 2, 2]


def test_mass_uncertainty_is_one_call():
    mc = sweep.random_space(40, seed=5, ms_scale=(0.8, 1.2))
    df = sweep.sweep(mc, [roads.two_bump()], T=1.5, progress=False)
    assert (df["status"] == "ok").all()
    passive = sweep.sweep(
        sweep.explicit([{"controller": "passive"}]), [roads.two_bump()], T=1.5, progress=False
    )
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
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        b = sweep.sweep(
            space, ROADS, T=0.5, progress=False, chunk_size=4, executor=client.get_executor()
        )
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
    assert 5 <= len(before) < n_chunks  # killed mid-run
    space = sweep.grid(S=[float(s) for s in range(1, 41)], phi=[0.02, 0.05, 0.1])
    rl = [roads.bump(), roads.step()]
    resumed = sweep.sweep(space, rl, T=2.0, chunk_size=4, checkpoint=ck, progress=False)
    done_before = sorted(int(n[5:10]) for n in before)
    assert resumed.attrs["resumed_chunks"] == done_before  # no finished chunk lost
    assert set(resumed.attrs["computed_chunks"]).isdisjoint(done_before)  # none twice
    assert sorted(resumed.attrs["computed_chunks"] + done_before) == list(range(n_chunks))
    for name, stamp in before.items():  # untouched on resume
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
    # before: the hardware was not part of the sweep's identity, so a checkpoint of the
    # ideal actuator resumed a sweep on another one with the ideal actuator's metrics
    hw = Hardware(first_order(60.0))
    with pytest.raises(sc.ParameterError, match="belongs to a different sweep"):
        sweep.sweep(
            sweep.grid(S=[2.0]), ROADS, T=0.2, checkpoint=tmp_path, progress=False, hardware=hw
        )


def test_pareto_front_brute_force(rng):
    df = pd.DataFrame(rng.normal(size=(300, 3)), columns=list("abc"))
    mask = sweep.pareto_front(df, list("abc"))
    v = df.to_numpy()
    for i in range(len(v)):
        dominated = any(np.all(v[j] <= v[i]) and np.any(v[j] < v[i]) for j in range(len(v)))
        assert mask[i] == (not dominated)


def test_surface_study_small():
    df = surface.surface_study(
        S_values=[3.0, 5.0], phi_values=[0.05], ms_scales=[1.0], T=1.0, progress=False
    )
    assert set(df["family"]) == {"linear", "tanh", "cubic"}
    assert set(df["road"]) == {"step", "two_bump", "isoC20"}
    default = df[(df.family == "linear") & (df.S == 5.0) & (df.phi == 0.05)]
    assert len(default) == 3 and (default["status"] == "ok").all()
    tanh = df[df.family == "tanh"]
    np.testing.assert_allclose(tanh["S0"], 3 * tanh["S"])


@pytest.mark.parametrize(
    "space, match",
    [
        (sweep.grid(family=["tanh"], S0=[-12.0]), r"column 'S0' row 0: S0 must be > 0 \(in 1/s\)"),
        (sweep.grid(family=["cubic"], S3=[-1.0]), r"column 'S3' row 0: S3 must be >= 0"),
        (
            sweep.grid(controller=["skyhook"], c_sky=[100.0, -5.0]),
            r"column 'c_sky' row 1: c_sky must be >= 0 \(in N s/m\); received -5",
        ),
        (
            sweep.grid(controller=["lqr"], r_force=[0.0]),
            r"column 'r_force' row 0: r_force must "
            r"be > 0",
        ),
        (sweep.grid(ms_scale=[-1.0]), r"column 'ms_scale' row 0: ms_scale must be > 0"),
        (sweep.grid(controller=["sky"]), r"unknown controller \['sky'\] in the space's controller"),
    ],
)
def test_invalid_component_parameters_are_refused_by_their_rule(space, match):
    # before: a tanh surface with S0 < 0 ran with status "ok", a cubic with S3 < 0 came
    # back "diverged"; now the same rule as the objects' refuses the column
    with pytest.raises(sc.ParameterError, match=match):
        sweep.sweep(space, [sc.roads.two_bump()], T=0.5, progress=False)


def test_lti_controllers_in_a_sweep_match_their_single_runs():
    space = sweep.grid(controller=["skyhook", "lqr", "groundhook"])
    df = sweep.sweep(space, [sc.roads.two_bump()], T=2.0, progress=False)
    for i, name in enumerate(["skyhook", "lqr", "groundhook"]):
        one = sc.engine.simulate_batch(
            sc.engine.controller_table(name), sc.roads.two_bump(), T=2.0
        ).metrics
        assert df.loc[i, "wk_rms_body_acc"] == pytest.approx(
            one["wk_rms_body_acc"].iloc[0], rel=1e-12
        )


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
    ref = sc.simulate(sc.passive_loop(truth), roads.two_bump(), 2.0, **REFERENCE)
    peak = float(np.max(np.abs(ref.outputs[0])))
    # 1e-6: the batch engine's accuracy bar against tight python-control runs
    assert df.loc[0, "peak_x1"] == pytest.approx(peak, rel=1e-6)


def test_collect_false_streams_to_parts_and_the_summary_reads_them(tmp_path):
    kept = montecarlo.robustness_mc(24, T=0.5, seed=4, progress=False)
    streamed = montecarlo.robustness_mc(
        24,
        T=0.5,
        seed=4,
        progress=False,
        collect=False,
        checkpoint=tmp_path / "parts",
        chunk_size=4,
    )
    assert len(streamed) == 0 and len(streamed.attrs["parts"]) > 1
    pd.testing.assert_frame_equal(montecarlo.mc_summary(kept), montecarlo.mc_summary(streamed))
    s = montecarlo.mc_summary(kept)
    assert set(s["controller"]) == {"smc-dob", "skyhook", "lqr"} and s["runs"].sum() == 24


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda: sweep.sweep(sweep.grid(S=[5.0]), [roads.bump()], collect=False, progress=False),
            "give checkpoint=FOLDER",
        ),
        (lambda: montecarlo.robustness_mc(3), "fewer than one per controller and road"),
        (lambda: montecarlo.robustness_mc(60, controllers=["sky"]), "unknown controller 'sky'"),
        (lambda: montecarlo.robustness_mc(1.5), "runs must be a whole number"),
    ],
)
def test_monte_carlo_errors(call, match):
    with pytest.raises(sc.ParameterError, match=match):
        call()


def test_montecarlo_command(tmp_path, capsys):
    from suspension_ctrl.cli import main

    pytest.importorskip("pyarrow")  # its parts are Parquet files: the parquet extra

    assert (
        main(["montecarlo", "--runs", "60", "--T", "0.5", "--out", str(tmp_path), "--quiet"]) == 0
    )
    out = capsys.readouterr().out
    assert "60 runs computed in" in out and "ms per run" in out and "peak RSS" in out
    first = pd.read_csv(tmp_path / "summary.csv")
    assert len(first) == 6
    # before: a rerun on finished parts reported "0.010 ms per run" for reading them back
    assert (
        main(["montecarlo", "--runs", "60", "--T", "0.5", "--out", str(tmp_path), "--quiet"]) == 0
    )
    out = capsys.readouterr().out
    assert f"all 60 runs were already in {tmp_path / 'parts'}; nothing computed" in out
    assert "ms per run" not in out
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "summary.csv"), first)
    assert (
        main(
            [
                "montecarlo",
                "--runs",
                "60",
                "--dask",
                "1",
                "--scheduler",
                "tcp://x:1",
                "--out",
                str(tmp_path / "b"),
            ]
        )
        == 2
    )
    assert "not both" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, match",
    [
        (
            ["--scheduler", "tcp://127.0.0.1:9", "--timeout", "0.5"],
            r"^suspension-ctrl: error: no dask scheduler answered at 'tcp://127.0.0.1:9' within "
            r"0.5 s; check the address .* --timeout S\.\n$",
        ),
        (["--scheduler", "nowhere"], r"--scheduler 'nowhere' is not a dask address"),
        (["--timeout", "0"], r"--timeout is how long to wait for --scheduler, in s \(> 0\)"),
        (["--chunk-size", "0"], r"--chunk-size is a number of simulations \(>= 1\)"),
    ],
)
def test_montecarlo_network_and_flag_errors(tmp_path, capsys, argv, match):
    # before: an unreachable scheduler gave a raw OSError traceback after 30 s
    from suspension_ctrl.cli import main

    if "--scheduler" in argv:
        pytest.importorskip("distributed")  # the dask extra

    t0 = time.perf_counter()
    assert (
        main(["montecarlo", "--runs", "60", "--T", "0.5", "--out", str(tmp_path), "--quiet", *argv])
        == 2
    )
    assert time.perf_counter() - t0 < 10.0  # the stated timeout, not distributed's 30 s
    err = capsys.readouterr().err
    assert re.search(match, err) and err.count("\n") == 1 and "Traceback" not in err


# ---- issue 18: checkpoints that serialise, unusable folders, Ctrl-C --------------------------
def test_checkpointed_table_writes_parquet_with_its_attrs(tmp_path):
    # before: a Path in attrs made df.to_parquet raise TypeError (not JSON serializable)
    df = sweep.sweep(
        sweep.grid(S=[2.0, 5.0]),
        ROADS,
        T=0.2,
        chunk_size=2,
        checkpoint=tmp_path / "ck",
        progress=False,
    )
    json.dumps(df.attrs)
    df.to_parquet(tmp_path / "t.parquet")
    back = pd.read_parquet(tmp_path / "t.parquet")
    pd.testing.assert_frame_equal(back, df)
    assert back.attrs["parts"] == [str(tmp_path / "ck" / f"part-{c:05d}.parquet") for c in range(2)]
    assert all(os.path.exists(p) for p in back.attrs["parts"])
    mc = montecarlo.robustness_mc(12, T=0.2, progress=False)  # its attrs held the space frame
    mc.to_parquet(tmp_path / "mc.parquet")
    assert pd.read_parquet(tmp_path / "mc.parquet").attrs["roads"] == ["two_bump", "isoC20"]


def test_unusable_checkpoint_folder_is_refused(tmp_path):
    # before: a raw FileNotFoundError from mkdir
    a_file = tmp_path / "f"
    a_file.write_text("x")
    for where in ("/proc/x", a_file, a_file / "sub"):
        with pytest.raises(
            sc.ParameterError,
            match=r"checkpoint '.*' cannot be used as a "
            r"folder .*pass a writable folder",
        ):
            sweep.sweep(sweep.grid(S=[2.0]), ROADS, T=0.2, checkpoint=where, progress=False)
    with pytest.raises(sc.ParameterTypeError, match="checkpoint must be a folder path"):
        sweep.sweep(sweep.grid(S=[2.0]), ROADS, T=0.2, checkpoint=3, progress=False)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "manifest.json").write_text("{not json")  # e.g. a folder of something else
    with pytest.raises(sc.ParameterError, match="belongs to a different sweep"):
        sweep.sweep(sweep.grid(S=[2.0]), ROADS, T=0.2, checkpoint=bad, progress=False)


def _interrupt_on_call(monkeypatch, k):
    """Ctrl-C during the k-th chunk's simulation (deterministic: no timing, no signal)."""
    real, calls = engine.simulate_batch, [0]

    def run(*args, **kwargs):
        calls[0] += 1
        if calls[0] == k:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(sweep, "simulate_batch", run)


def test_ctrl_c_keeps_finished_chunks_and_the_same_call_resumes(tmp_path, monkeypatch):
    space = sweep.grid(S=[2.0, 4.0, 6.0, 8.0, 10.0, 12.0])
    ck = tmp_path / "ck"
    _interrupt_on_call(monkeypatch, 3)
    with pytest.raises(
        sc.Interrupted,
        match=rf"^2 of 6 chunks are in {re.escape(str(ck))}, "
        r"run the same command to resume$",
    ):
        sweep.sweep(space, ROADS, T=0.3, chunk_size=2, checkpoint=ck, progress=False)
    monkeypatch.undo()
    stamps = {p.name: p.stat().st_mtime_ns for p in ck.glob("part-*.parquet")}
    assert sorted(stamps) == ["part-00000.parquet", "part-00001.parquet"]
    resumed = sweep.sweep(space, ROADS, T=0.3, chunk_size=2, checkpoint=ck, progress=False)
    assert resumed.attrs["resumed_chunks"] == [0, 1]
    assert resumed.attrs["computed_chunks"] == [2, 3, 4, 5]
    assert (resumed.attrs["resumed_runs"], resumed.attrs["computed_runs"]) == (4, 8)
    assert {p: (ck / p).stat().st_mtime_ns for p in stamps} == stamps  # not rewritten
    fresh = sweep.sweep(space, ROADS, T=0.3, chunk_size=2, progress=False)
    pd.testing.assert_frame_equal(resumed, fresh)


def test_ctrl_c_without_checkpoint_says_nothing_was_kept(monkeypatch):
    _interrupt_on_call(monkeypatch, 2)
    with pytest.raises(
        sc.Interrupted,
        match=r"^1 of 3 chunks were finished and none was "
        r"kept; give a checkpoint folder \(--checkpoint",
    ):
        sweep.sweep(sweep.grid(S=[2.0, 4.0, 6.0]), ROADS, T=0.2, chunk_size=2, progress=False)


class _StoppedExecutor(cf.Executor):
    """Runs nothing; its first future ends in Ctrl-C, as the waiting loop would see it."""

    def __init__(self):
        self.futures = []

    def submit(self, fn, *args, **kwargs):
        fut = cf.Future()
        if not self.futures:
            fut.set_exception(KeyboardInterrupt())
        self.futures.append(fut)
        return fut


def test_ctrl_c_with_an_executor_cancels_the_queued_chunks(tmp_path):
    ex = _StoppedExecutor()
    with pytest.raises(sc.Interrupted, match=r"^0 of 3 chunks are in "):
        sweep.sweep(
            sweep.grid(S=[2.0, 4.0, 6.0]),
            ROADS,
            T=0.2,
            chunk_size=2,
            executor=ex,
            checkpoint=tmp_path,
            progress=False,
        )
    assert len(ex.futures) == 3 and all(f.cancelled() for f in ex.futures[1:])


# ---- issue 18: what a sweep column means ----------------------------------------------------
def test_empty_cells_report_the_value_they_ran_with():
    # before: an empty cell ran with the default but the table showed NaN
    space = sweep.explicit(
        [
            {"S": 8.0},
            {"K": 20.0},
            {"controller": "skyhook", "c_sky": 900.0},
            {"controller": "skyhook"},
        ]
    )
    df = sweep.sweep(space, [roads.two_bump()], T=1.0, progress=False)
    d = default_design()
    sky = sc.controllers.REGISTRY["skyhook"].params["c_sky"].default
    np.testing.assert_array_equal(df["S"], [8.0, d.surface.code[1], np.nan, np.nan])
    np.testing.assert_array_equal(df["K"], [d.K, 20.0, np.nan, np.nan])  # S, K: not skyhook's
    np.testing.assert_array_equal(df["c_sky"], [np.nan, np.nan, 900.0, sky])
    # what the table reports is what ran: the same rows with every value written out
    full = sweep.sweep(
        sweep.explicit(
            [{"S": d.surface.code[1], "K": 20.0}, {"controller": "skyhook", "c_sky": sky}]
        ),
        [roads.two_bump()],
        T=1.0,
        progress=False,
    )
    for i, j in ((1, 0), (3, 1)):
        assert df.loc[i, "wk_rms_body_acc"] == full.loc[j, "wk_rms_body_acc"]
    assert sweep.resolve_space(space)["c_sky"].tolist()[2:] == [900.0, sky]


_LQR = re.escape(str(list(sc.controllers.REGISTRY["lqr"].params)))


@pytest.mark.parametrize(
    "space, match",
    [
        # before: "must be > 0" for an infinite slope
        (sweep.grid(S=[np.inf]), r"column 'S' row 0: S must be finite \(in 1/s\); received inf"),
        (sweep.explicit([{"K": 2.0}, {"K": -np.inf}]), r"column 'K' row 1: K must be finite"),
        # before: silently ignored
        (
            sweep.grid(controller=["lqr"], c_sky=[3000.0]),
            rf"column 'c_sky' row\(s\) \[0\]: controller 'lqr' has no parameter 'c_sky' \(its "
            rf"parameters: {_LQR}; u_max applies to every controller\)\. Leave those cells empty",
        ),
        (
            sweep.explicit([{"controller": "smc-dob", "L": 9.0}, {"controller": "smc", "L": 9.0}]),
            r"row\(s\) \[1\]: controller 'smc' has no parameter 'L'",
        ),
        (
            sweep.grid(controller=["passive"], phi=[0.1]),
            r"'passive' has no parameter 'phi' \(its "
            r"parameters: none",
        ),
        # before: the row number counted only the filled cells (row 0 here)
        (
            sweep.explicit([{"controller": "skyhook"}, {"controller": "skyhook", "c_sky": -5.0}]),
            r"column 'c_sky' row 1: c_sky must be >= 0",
        ),
        (
            sweep.explicit([{"S": 2.0}, {"S": "fast"}]),
            r"column 'S' row 1 must hold a number \(in "
            r"1/s\); received 'fast'",
        ),
    ],
)
def test_sweep_column_errors(space, match):
    with pytest.raises(sc.ParameterError, match=match):
        sweep.sweep(space, [roads.bump()], T=0.2, progress=False)


def test_u_max_applies_to_every_controller():
    # the force limit is the actuator's: the LTI laws are clipped too, so it is not refused
    df = sweep.sweep(
        sweep.grid(controller=["lqr", "skyhook"], u_max=[np.inf, 200.0]),
        [roads.two_bump()],
        T=1.5,
        progress=False,
    )
    assert (df["status"] == "ok").all()
    free, held = df[df["u_max"] == np.inf], df[df["u_max"] == 200.0]
    assert free["peak_u"].min() > 400.0  # the limit binds on both laws
    np.testing.assert_allclose(held["peak_u"], 200.0, rtol=1e-12)


@pytest.mark.parametrize(
    "rds, match",
    [
        # before: the string's letters were listed as "roads"
        ("two_bump", r"not the string 'two_bump'; pass roads\.two_bump\(\)"),
        ("cobbles", r"not the string 'cobbles'; pass Road objects, e\.g\."),
        ([roads.bump(), "step"], r"received 'step'\. Build them with suspension_ctrl\.roads"),
        (3, r"received 3\."),
    ],
)
def test_roads_must_be_road_objects(rds, match):
    with pytest.raises(sc.ParameterTypeError, match=match):
        sweep.sweep(sweep.grid(S=[2.0]), rds, progress=False)


# ---- issue 18: progress per block, not per chunk --------------------------------------------
class _Recorder:
    def __init__(self, total, desc, *, enabled=True, unit="it", **kwargs):
        self.total, self.unit, self.initial = total, unit, kwargs.get("initial", 0)
        self.updates = []
        _Recorder.last = self

    def update(self, k=1):
        self.updates.append(k)

    def close(self):
        pass


def test_progress_moves_per_block_within_one_chunk(monkeypatch, tmp_path):
    # before: one bar step per chunk, so a one-chunk sweep sat at 0 % until it ended
    # private: sweep looks the bar up as _progress.bar (the one bar factory), patched there
    from suspension_ctrl import _progress

    monkeypatch.setattr(_progress, "bar", _Recorder)
    space = sweep.grid(S=list(np.linspace(1.0, 20.0, 40)))  # 40 designs x 2 roads
    sweep.sweep(space, ROADS, T=0.2, chunk_size=4096, checkpoint=tmp_path, progress=False)
    bar = _Recorder.last
    assert (bar.total, bar.unit, sum(bar.updates)) == (80, "run", 80)
    # a block is LANES designs of one road: 40 designs need 2 blocks on each road
    assert len([k for k in bar.updates if k > 0]) >= 4
    sweep.sweep(space, ROADS, T=0.2, chunk_size=4096, checkpoint=tmp_path, progress=False)
    assert (_Recorder.last.initial, sum(_Recorder.last.updates)) == (80, 0)  # resumed


def test_progress_with_an_executor_moves_per_design_group(monkeypatch):
    # before: one step per chunk, so a one-chunk sweep on dask sat at 0 % on one worker;
    # now a sweep of few chunks goes out in groups of at least 4 blocks of lanes (128
    # designs), and the table is the same
    from suspension_ctrl import _progress  # private: as above, where sweep looks it up

    space = sweep.grid(S=list(np.linspace(1.0, 20.0, 300)))
    ref = sweep.sweep(space, [roads.bump()], T=0.2, progress=False)
    monkeypatch.setattr(_progress, "bar", _Recorder)
    with cf.ThreadPoolExecutor(2) as ex:
        df = sweep.sweep(space, [roads.bump()], T=0.2, executor=ex, progress=False)
    assert sorted(_Recorder.last.updates) == [0, 44, 128, 128]  # 3 groups of one chunk
    pd.testing.assert_frame_equal(df, ref)
