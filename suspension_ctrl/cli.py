"""Command line: ``suspension-ctrl reproduce|simulate ...``."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

import pandas as pd

from . import roads
from ._validation import ParameterError, SuspensionCtrlError
from .params import PRESETS, QuarterCarParams, preset

__all__ = ["main", "build_parser", "parse_road", "parse_assignments"]

_ROADS = {"step": roads.step, "bump": roads.bump, "two_bump": roads.two_bump,
          "sine": roads.sine, "iso8608": roads.iso8608}


def parse_assignments(items: list[str] | None, what: str) -> dict[str, Any]:
    """Parse ``["k=v", ...]`` into a dict of floats (strings where not numeric).

    Parameters
    ----------
    items : list of str or None
        The ``key=value`` strings.
    what : str
        The option's name, for error messages.

    Examples
    --------
    >>> parse_assignments(["ms=300", "name=x"], "--param")
    {'ms': 300.0, 'name': 'x'}
    """
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, val = item.partition("=")
        if not sep or not key:
            raise ParameterError(f"{what} expects key=value; received {item!r}.")
        try:
            out[key.strip()] = float(val)
        except ValueError:
            out[key.strip()] = val.strip()
    return out


def parse_road(spec: str) -> roads.Road:
    """Road from ``name[:k=v,k=v]`` (names: step, bump, two_bump, sine, iso8608) or a CSV path.

    Parameters
    ----------
    spec : str
        Road name with factory keyword arguments in SI units, or a CSV file (t, z).

    Examples
    --------
    >>> parse_road("step:height=0.1").height
    0.1
    >>> parse_road("iso8608:road_class=D,speed=15").road_class
    'D'
    """
    name, _, rest = spec.partition(":")
    if name not in _ROADS:
        if Path(spec).suffix.lower() == ".csv":
            return roads.from_samples(spec)
        raise ParameterError(
            f"unknown road {spec!r}; expected one of {sorted(_ROADS)} (optionally "
            "name:k=v,...) or a CSV file with columns t,z."
        )
    kwargs = parse_assignments([s for s in rest.split(",") if s], "--road")
    for k in ("seed", "n_waves"):
        if k in kwargs:
            kwargs[k] = int(kwargs[k])
    try:
        return _ROADS[name](**kwargs)
    except TypeError as exc:
        raise ParameterError(f"bad option for road {name!r}: {exc}.") from None


def _params(args: argparse.Namespace) -> QuarterCarParams:
    base = preset(args.preset)
    changes = parse_assignments(args.param, "--param")
    return base.replace(**changes) if changes else base


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .experiments import reproduce

    res = reproduce(args.out, params=_params(args),
                    gains=parse_assignments(args.gain, "--gain"), T=args.T, fast=args.fast)
    with pd.option_context("display.width", 200, "display.max_columns", 20,
                           "display.float_format", "{:.4g}".format):
        print(res.table)
    print(f"\nwrote {len(res.figures)} figures and {res.table_path} in {args.out}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .experiments import run_case
    from .metrics import evaluate
    from .plots import plot_responses, save_figure

    road = parse_road(args.road)
    params = _params(args)
    resp = run_case(args.controller, road, params=params,
                    gains=parse_assignments(args.gain, "--gain"), u_max=args.u_max, T=args.T)
    m = evaluate(resp, params)
    print(m.to_string(float_format="{:.5g}".format))
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        resp.to_pandas().to_csv(out / "response.csv", index=False)
        m.to_csv(out / "metrics.csv", header=["value"])
        sigs = ["x1", "body_acc", "susp_travel", "u"]
        fig = plot_responses({args.controller: resp}, sigs, road=True,
                             title=f"{args.controller} on {road.label}")
        save_figure(fig, out / "response.png")
        print(f"wrote response.csv, metrics.csv, response.png in {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests).

    Examples
    --------
    >>> build_parser().parse_args(["reproduce"]).out
    'results'
    """
    p = argparse.ArgumentParser(prog="suspension-ctrl", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp: argparse.ArgumentParser) -> None:
        sp.add_argument("--preset", default="lin-kanellakopoulos", choices=sorted(PRESETS),
                        help="plant parameter preset")
        sp.add_argument("--param", action="append", metavar="K=V",
                        help="plant parameter override in SI units, e.g. ms=320")
        sp.add_argument("--gain", action="append", metavar="K=V",
                        help="controller gain override: S, K, L (1/s), kst (m/s^2), phi (m/s)")
        sp.add_argument("--T", type=float, default=5.0, help="horizon, s")

    r = sub.add_parser("reproduce", help="run the paper's experiments, write figures and table")
    common(r)
    r.add_argument("--out", default="results", help="output folder")
    r.add_argument("--fast", action="store_true", help="looser tolerances (demo/CI)")
    r.set_defaults(func=_cmd_reproduce)

    s = sub.add_parser("simulate", help="simulate one controller on one road")
    common(s)
    s.add_argument("--road", default="two_bump",
                   help="road: step|bump|two_bump|sine|iso8608[:k=v,...] or a CSV file (t,z)")
    s.add_argument("--controller", default="smc-dob", choices=["passive", "smc", "smc-dob"])
    s.add_argument("--u-max", type=float, default=math.inf, help="actuator force limit, N")
    s.add_argument("--out", default=None, help="output folder for CSV and PNG")
    s.set_defaults(func=_cmd_simulate)
    t = sub.add_parser("tune", help="convex tuning with a certificate (cvxpy)")
    common(t)
    t.add_argument("--mu", type=float, default=None,
                   help="bound on |de/dt|, m/s^3 (default: estimated on --road)")
    t.add_argument("--road", default="sine", help="road for the estimate and the verification")
    t.add_argument("--u-max", type=float, default=3000.0, help="actuator force limit, N")
    t.add_argument("--phi", type=float, default=0.05, help="boundary layer, m/s")
    t.add_argument("--K-max", type=float, default=50.0, help="upper limit of K, 1/s")
    t.add_argument("--S-max", type=float, default=20.0, help="upper limit of S, 1/s")
    t.add_argument("--p-max", type=float, default=200.0, help="upper limit of p', 1/s")
    t.add_argument("--margin", type=float, default=0.5, help="margin on the (37) conditions")
    t.add_argument("--effort-weight", type=float, default=0.0, help="weight on force")
    t.add_argument("--out", default="tuning", help="output folder (JSON, PNG)")
    t.set_defaults(func=_cmd_tune)

    w = sub.add_parser("sweep", help="sliding-surface study on the batch engine")
    w.add_argument("--n-S", type=int, default=12, help="number of surface slopes (1..20 1/s)")
    w.add_argument("--n-phi", type=int, default=5, help="number of boundary layers")
    w.add_argument("--masses", default="0.8,1.0,1.2", help="true ms / nominal, comma list")
    w.add_argument("--T", type=float, default=5.0, help="horizon, s")
    w.add_argument("--out", default="study", help="output folder (table and figures)")
    w.add_argument("--checkpoint", default=None, help="resume folder for Parquet parts")
    w.add_argument("--dask", type=int, default=0, metavar="N",
                   help="run on a dask LocalCluster with N workers")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    w.set_defaults(func=_cmd_sweep)
    return p


def _cmd_sweep(args: argparse.Namespace) -> int:
    import numpy as np

    from .plots import plot_heatmap, plot_metric_vs_S, plot_pareto, save_figure
    from .sweep import study_findings, surface_study

    if args.n_S < 2 or args.n_phi < 1:
        raise ParameterError(f"--n-S must be >= 2 and --n-phi >= 1; received {args.n_S}, "
                             f"{args.n_phi}.")
    S = None if args.n_S == 12 else sorted(
        set(np.round(np.linspace(1.0, 20.0, args.n_S) * 2) / 2) | {5.0})
    phi = None if args.n_phi == 5 else sorted(
        set(float(f"{v:.2g}") for v in np.geomspace(0.01, 0.2, args.n_phi)) | {0.05})
    try:
        masses = [float(m) for m in args.masses.split(",")]
    except ValueError:
        raise ParameterError(f"--masses must be numbers separated by commas; received "
                             f"{args.masses!r}.") from None
    kw = {"S_values": S, "phi_values": phi, "ms_scales": masses, "T": args.T,
          "checkpoint": args.checkpoint, "progress": not args.quiet}
    if args.dask:
        from distributed import Client, LocalCluster

        with LocalCluster(n_workers=args.dask, threads_per_worker=1,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            df = surface_study(executor=client.get_executor(), **kw)
    else:
        df = surface_study(**kw)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    df.to_parquet(out / "study.parquet")
    df.to_csv(out / "study.csv", index=False)
    save_figure(plot_metric_vs_S(df, "wk_rms_body_acc"), out / "wk_vs_S.png")
    save_figure(plot_metric_vs_S(df, "peak_susp_travel"), out / "travel_vs_S.png")
    save_figure(plot_heatmap(df, "wk_rms_body_acc"), out / "heatmap_S_phi.png")
    save_figure(plot_pareto(df), out / "pareto_two_bump.png")
    print(study_findings(df))
    print(f"{len(df)} rows in {df.attrs['wall_time']:.1f} s; wrote study.parquet, study.csv "
          f"and 4 figures in {out}")
    return 0


def _cmd_tune(args: argparse.Namespace) -> int:
    from .metrics import evaluate
    from .plots import plot_certificate, save_figure
    from .simulate import simulate
    from .tuning import tune, tune_for_road

    params = _params(args)
    road = parse_road(args.road)
    kw = {"u_max": args.u_max, "phi": args.phi, "K_max": args.K_max, "S_max": args.S_max,
          "p_max": args.p_max, "margin": args.margin, "effort_weight": args.effort_weight}
    res = tune(params, args.mu, **kw) if args.mu is not None else tune_for_road(
        params, road, T=args.T, **kw)
    d = res.design
    print(f"tuned for mu = {res.settings['mu']:.4g} m/s^3 ({res.status}, solve "
          f"{res.solve_time * 1e3:.1f} ms; LMI bound {res.certificate.solve_time:.2f} s)")
    print(f"  S = {d.surface.S:.4g} 1/s, K = {d.K:.4g} 1/s, kst = {d.kst:.4g} m/s^2, "
          f"phi = {d.phi:.4g} m/s, p(sigma) = {d.gain.l1:.4g} sigma + {d.gain.l3:.4g} sigma^3")
    print(f"  worst-case force over the box: {res.force_bound:.0f} N")
    print(res.certificate.table().to_string(float_format="{:.4g}".format))
    resp = simulate(res.closed_loop(params), road, args.T)
    m = evaluate(resp, params)
    print(f"verification on {road.label}: peak |u| = {m.peak_u:.0f} N, peak |x1| = "
          f"{m.peak_x1:.3g} m")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res.to_json(out / "tuning.json")
    save_figure(plot_certificate(resp, res.certificate,
                                 title=f"tuned loop on {road.label} against its bounds"),
                out / "verification.png")
    print(f"wrote tuning.json and verification.png in {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``suspension-ctrl`` console script; returns the exit code.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: ``sys.argv[1:]``).

    Examples
    --------
    >>> main(["simulate", "--road", "nowhere"])
    2
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except SuspensionCtrlError as exc:
        print(f"suspension-ctrl: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
