"""Command line of suspension_ctrl: reproduce, simulate, tune and sweep.

Run ``suspension-ctrl COMMAND --help`` for the options of a command.
"""

from __future__ import annotations

import argparse
import inspect
import math
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ._validation import Interrupted, ParameterError, SuspensionCtrlError, interrupted_by

if TYPE_CHECKING:
    from .params import QuarterCarParams
    from .roads import Road

# Only the standard library and _validation load with this module: a command's options
# (choices from the registry, defaults from tuning) load when that command is used, and
# its work imports what it needs, so ``suspension-ctrl --help`` starts in a fraction of a
# second (tests/test_package.py checks no heavy module is imported).

__all__ = ["main", "build_parser", "parse_road", "parse_assignments"]

#: Names of :func:`parse_road`'s road factories (functions of :mod:`suspension_ctrl.roads`).
_ROAD_NAMES = ("step", "bump", "two_bump", "sine", "iso8608")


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


def parse_road(spec: str) -> Road:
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
    from . import roads

    name, _, rest = spec.partition(":")
    if name not in _ROAD_NAMES:
        # a .csv path (missing or not) or any existing file is read as road samples
        if Path(spec).suffix.lower() == ".csv" or Path(spec).is_file():
            return roads.from_samples(spec)
        raise ParameterError(
            f"unknown road {spec!r}; expected one of {sorted(_ROAD_NAMES)} (optionally "
            "name:k=v,...) or a CSV file with columns t,z."
        )
    kwargs = parse_assignments([s for s in rest.split(",") if s], "--road")
    factory: Callable[..., Road] = getattr(roads, name)
    sig = inspect.signature(factory).parameters
    unknown = sorted(set(kwargs) - set(sig))
    if unknown:
        raise ParameterError(
            f"--road {name}: unknown option(s) {', '.join(unknown)}; valid options are "
            f"{', '.join(sig)}."
        )
    for key, par in sig.items():
        if key in kwargs and par.annotation in (int, "int"):
            kwargs[key] = _integer(f"--road {name}: {key}", kwargs[key])
    return factory(**kwargs)


def _integer(what: str, value: Any) -> int:
    # "1.5" or "abc" is an error, not a silently truncated or crashing integer
    if isinstance(value, float) and value.is_integer():
        return int(value)
    raise ParameterError(f"{what} must be a whole number; received {value!r}.")


#: Number flags that must be > 0 (finite unless marked), checked before any work so the
#: message names the flag the user typed.
_POSITIVE_FLAGS = {
    "T": False,
    "u_max": True,
    "speed": False,
    "rms_travel_max": False,
    "rms_tyre_load_max": False,
    "compare_T": False,
    "sample_time": False,
}
_NONNEGATIVE_FLAGS = ("alpha",)


def _check_number_flags(args: argparse.Namespace) -> None:
    for name, inf_ok in _POSITIVE_FLAGS.items():
        v = getattr(args, name, None)
        if v is None or (inf_ok and v == math.inf):
            continue
        if not (math.isfinite(v) and v > 0):
            flag = "--" + name.replace("_", "-") if name != "T" else "--T"
            raise ParameterError(
                f"{flag} must be a positive number"
                f"{' (or inf for none)' if inf_ok else ''}; received {v:g}."
            )
    for name in _NONNEGATIVE_FLAGS:
        v = getattr(args, name, None)
        if v is not None and not (math.isfinite(v) and v >= 0):
            raise ParameterError(
                f"--{name.replace('_', '-')} must be a number >= 0; received {v:g}."
            )


def _params(args: argparse.Namespace) -> QuarterCarParams:
    from .params import preset

    base = preset(args.preset)
    changes = parse_assignments(args.param, "--param")
    try:
        return base.replace(**changes) if changes else base
    except SuspensionCtrlError as exc:  # name the flag the user typed
        raise type(exc)(str(exc).replace("QuarterCarParams.", "--param ")) from None


def _with_units(name: Any) -> Any:
    """``"peak_x1"`` -> ``"peak_x1 [m]"`` for printed tables (units from the metrics' table).

    A ``_batch`` column (the batch engine's value of a metric) has its metric's unit; a
    ``_ratio`` of two metrics (``wk_ratio``) is dimensionless.
    """
    from .metrics import METRIC_UNITS

    if not isinstance(name, str):
        return name
    base = name.removesuffix("_batch")
    unit = METRIC_UNITS.get(base, "1" if name.endswith("_ratio") else None)
    return name if unit is None else f"{name} [{unit}]"


def _families_help() -> str:
    """The surface families with a slope ``S`` for a help text, from the one map
    (:data:`~suspension_ctrl.surfaces.SURFACE_FAMILIES`), grouped by what they read."""
    from .surfaces import SURFACE_FAMILIES, family_params

    groups: dict[str, list[str]] = {}
    for fam, cls in SURFACE_FAMILIES.items():
        if "S" not in family_params()[fam]:
            continue  # the state family takes c1, c3, c4
        on = {
            ("x1", "x2"): "the paper's, on x1",
            ("susp_travel", "x2", "travel_rate"): "on the suspension travel",
            ("susp_travel", "travel_rate"): "on the travel and its rate",
        }.get(cls().signals, "on " + ", ".join(cls().signals))
        groups.setdefault(on, []).append(fam)
    return "; ".join(f"{', '.join(fams)} ({on})" for on, fams in groups.items())


def _add_hardware_flags(sp: argparse.ArgumentParser) -> None:
    from .hardware import ACTUATORS, ESTIMATORS

    sp.add_argument(
        "--actuator",
        default="ideal",
        metavar="SPEC",
        help=f"actuator: one of {list(ACTUATORS)} with options, e.g. "
        "first-order:w=60 or hydraulic:tau=0.0333,k_p=6e-5",
    )
    sp.add_argument(
        "--sample-time",
        type=float,
        default=None,
        metavar="S",
        help="run the controller digitally every S seconds (ZOH); default continuous",
    )
    sp.add_argument(
        "--delay", action="store_true", help="one sample of computation delay (with --sample-time)"
    )
    sp.add_argument(
        "--noise",
        action="append",
        metavar="SIGNAL=SD",
        help="sensor white noise per sample, e.g. body_acc=0.05 (m/s^2); needs --sample-time",
    )
    sp.add_argument(
        "--estimator",
        default="states",
        choices=list(ESTIMATORS),
        help="what the controller reads: the states, or accelerometers "
        "integrated through a high-pass (+travel: and a travel sensor)",
    )
    sp.add_argument(
        "--allow-drift",
        action="store_true",
        help="run a sliding surface on signals the estimator only integrates "
        "(the paper's x1 from accelerometers: it drifts); refused otherwise",
    )


def _hardware(args: argparse.Namespace) -> Any:
    """The Hardware of the --actuator/--sample-time/--delay/--noise/--estimator flags."""
    from .hardware import Hardware, Sampling, Sensors, parse_actuator

    act = parse_actuator(args.actuator)
    if args.sample_time is None:
        if args.delay or args.noise or args.estimator != "states" or args.allow_drift:
            raise ParameterError(
                "--delay, --noise, --estimator and --allow-drift need a digital controller; "
                "give --sample-time too (e.g. --sample-time 0.001)."
            )
        return Hardware(act)
    if not (args.sample_time > 0 and math.isfinite(args.sample_time)):
        raise ParameterError(f"--sample-time must be > 0 s; received {args.sample_time:g}.")
    noise = parse_assignments(args.noise, "--noise")
    try:
        sensors = Sensors(args.estimator, noise=noise, allow_drift=args.allow_drift)
    except SuspensionCtrlError as exc:
        raise type(exc)(str(exc).replace("Sensors noise_", "--noise ")) from None
    except TypeError:  # pragma: no cover  (argparse gives a bool)
        raise
    return Hardware(act, Sampling(args.sample_time, delay=args.delay), sensors)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import pandas as pd

    from .studies.experiments import reproduce

    _out_dir(args.out)

    res = reproduce(
        args.out,
        params=_params(args),
        values=parse_assignments(args.value, "--value"),
        T=args.T,
        fast=args.fast,
        progress=not args.quiet,
    )
    with pd.option_context(
        "display.width", 200, "display.max_columns", 20, "display.float_format", "{:.4g}".format
    ):
        print(res.table.rename(columns=_with_units))
    if (res.table["settling_time_x1"] == math.inf).any():
        print(_NOT_SETTLED)
    print(f"\nwrote {len(res.figures)} figures and {res.table_path} in {args.out}")
    return 0


#: Footnote of a printed table with an infinite settling time (the CSV keeps ``inf``).
_NOT_SETTLED = (
    "settling_time_x1 = inf: x1 had not settled (still outside its band, "
    "metrics.SETTLE_BAND of its largest excursion) at the end of the horizon; a "
    "longer --T may settle it."
)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .controllers import REGISTRY
    from .metrics import evaluate
    from .plots import plot_responses, save_figure
    from .studies.experiments import run_case

    road = parse_road(args.road)
    params = _params(args)
    out = _out_dir(args.out) if args.out else None
    hw = _hardware(args)
    # the compiled engine where it runs the loop (tested equal to python-control to 1e-6
    # of the peak), python-control otherwise; resp.params["engine"] says which ran
    values: dict[str, Any] = dict(parse_assignments(args.value, "--value"))
    if args.surface is not None:
        if REGISTRY[args.controller].kind != "smc":
            raise ParameterError(
                f"--surface picks the sliding surface of an SMC controller (smc, smc-dob); "
                f"--controller {args.controller} has none. Drop --surface."
            )
        values["family"] = args.surface  # the registry refuses an unknown family
    resp = run_case(
        args.controller,
        road,
        params=params,
        values=values,
        u_max=args.u_max,
        T=args.T,
        hardware=hw,
        engine="auto",
        progress=not args.quiet,
    )
    m = evaluate(resp, params)
    print(m.rename(index=_with_units).to_string(float_format="{:.5g}".format))
    if m["settling_time_x1"] == math.inf:
        print(_NOT_SETTLED)
    if out is None:
        print("no files written: pass --out DIR to save response.csv, metrics.csv and response.png")
    else:
        resp.to_pandas().to_csv(out / "response.csv", index=False)
        m.to_csv(out / "metrics.csv", header=["value"])
        sigs = ["x1", "body_acc", "susp_travel", "u"]
        fig = plot_responses(
            {args.controller: resp},
            sigs,
            road=True,
            title=f"{REGISTRY[args.controller].label} on {road.description}"
            + ("" if hw.is_ideal else f" ({hw.label})"),
        )
        save_figure(fig, out / "response.png")
        print(f"wrote response.csv, metrics.csv, response.png in {out}")
    return 0


class _RenamedFlag(argparse.Action):
    """A renamed flag's old spelling: does what the new flag does, and records its use.

    Hidden from ``--help``; :func:`main` warns once per old spelling used (a
    ``FutureWarning``: the command line's user is the one to change, so it is shown by
    default, where a ``DeprecationWarning`` is not).
    """

    def __init__(self, option_strings: list[str], dest: str, *, new: argparse.Action) -> None:
        super().__init__(
            option_strings,
            dest,
            nargs=new.nargs,
            choices=new.choices,
            type=new.type,  # type: ignore[arg-type]  # (typeshed: str for a registered type)
            metavar=new.metavar,
            help=argparse.SUPPRESS,
        )
        self.new = new

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        used = dict(getattr(namespace, "renamed_flags", {}))
        used[option_string or self.option_strings[0]] = self.new.option_strings[0]
        namespace.renamed_flags = used
        self.new(parser, namespace, values, self.new.option_strings[0])


def _renamed_flag(sp: argparse.ArgumentParser, old: str, new: argparse.Action) -> None:
    """Keep ``old`` (one release) as a hidden spelling of the flag ``new``."""
    sp.add_argument(old, dest=new.dest, action=_RenamedFlag, new=new)


def _warn_renamed_flags(args: argparse.Namespace) -> None:
    for old, new in getattr(args, "renamed_flags", {}).items():
        warnings.warn(
            f"{old} is deprecated and will be removed in 0.2; use {new} (the same meaning).",
            FutureWarning,
            stacklevel=2,
        )


class _Command(argparse.ArgumentParser):
    """A command's parser whose options are added when the command is first used.

    ``options(parser)`` runs before the command's first parse, usage or help, so building
    the whole parser (``suspension-ctrl --help``) imports none of the modules a command's
    choices and defaults come from (the registry, python-control, numba). Every command
    gets ``--quiet`` (progress bars on stderr unless given) if its options do not add it.
    """

    def __init__(
        self,
        *args: Any,
        options: Callable[[argparse.ArgumentParser], None] | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(*args, **kwargs)
        self._options = options
        self._loaded = False

    def load(self) -> _Command:
        """Add the command's options now (once); returns the parser."""
        if not self._loaded:
            self._loaded = True
            if self._options is not None:
                self._options(self)
            if not any(a.dest == "quiet" for a in self._actions):
                self.add_argument("--quiet", action="store_true", help="no progress bars")
        return self

    def parse_known_args(self, args: Any = None, namespace: Any = None) -> Any:
        self.load()
        return super().parse_known_args(args, namespace)

    def format_usage(self) -> str:
        return super(_Command, self.load()).format_usage()

    def format_help(self) -> str:
        return super(_Command, self.load()).format_help()


def build_parser(*, lazy: bool = True) -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests).

    Parameters
    ----------
    lazy : bool, optional
        Add a command's options when it is first parsed or its help shown (default), so
        building the parser imports no heavy module; ``False`` adds every command's options
        now (for tools that read the parser's actions, e.g. documentation generators).

    Examples
    --------
    >>> build_parser().parse_args(["reproduce"]).out
    'results'
    >>> sim = build_parser(lazy=False)._subparsers._group_actions[0].choices["simulate"]
    >>> any(a.dest == "controller" for a in sim._actions)
    True
    """
    from . import __version__

    p = argparse.ArgumentParser(
        prog="suspension-ctrl",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        description="Active-suspension control with python-control: reproduce the paper, "
        "simulate one controller, tune for comfort, sweep sliding surfaces.",
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(
        dest="command",
        required=True,
        metavar="COMMAND",
        title="commands (suspension-ctrl COMMAND --help for options)",
        parser_class=_Command,
    )
    fmt: dict[str, Any] = {"formatter_class": argparse.ArgumentDefaultsHelpFormatter}

    def plant(sp: argparse.ArgumentParser) -> None:
        from .params import PRESETS

        sp.add_argument(
            "--preset",
            default="lin-kanellakopoulos",
            choices=sorted(PRESETS),
            help="plant parameter preset",
        )
        sp.add_argument(
            "--param",
            action="append",
            metavar="K=V",
            help="plant parameter override in SI units, e.g. ms=320",
        )

    def values(sp: argparse.ArgumentParser, text: str) -> None:
        # the controller's values (the vocabulary's word); --gain is the old spelling
        new = sp.add_argument("--value", action="append", metavar="K=V", help=text)
        _renamed_flag(sp, "--gain", new)

    def common(sp: argparse.ArgumentParser, values_help: str) -> None:
        plant(sp)
        values(sp, values_help)
        sp.add_argument("--T", type=float, default=5.0, help="horizon, s")

    def reproduce(r: argparse.ArgumentParser) -> None:
        common(
            r,
            "value of the SMC controllers (smc, smc-dob) of the reproduction, SI units: "
            "S, K, L (1/s), kst (m/s^2), phi (m/s); each takes the names it declares",
        )
        r.add_argument("--out", default="results", help="output folder")
        r.add_argument("--fast", action="store_true", help="looser tolerances (demo/CI)")

    r = sub.add_parser(
        "reproduce",
        **fmt,
        options=reproduce,
        help="run the paper's experiments, write figures and table",
    )
    r.set_defaults(func=_cmd_reproduce)

    def simulate(s: argparse.ArgumentParser) -> None:
        from .controllers import REGISTRY

        common(
            s,
            "controller parameter, SI units: S, K, L (1/s), kst (m/s^2), phi (m/s) for "
            "SMC; c_sky (N s/m) for skyhook; see --controller",
        )
        s.add_argument(
            "--road",
            default="two_bump",
            help="road: step|bump|two_bump|sine|iso8608[:k=v,...] or a CSV file (t,z)",
        )
        s.add_argument(
            "--controller",
            default="smc-dob",
            choices=list(REGISTRY),
            help="; ".join(f"{k}: {c.summary}" for k, c in REGISTRY.items())
            + ". Its values go in --value (e.g. c_sky=3000 for skyhook)",
        )
        s.add_argument("--u-max", type=float, default=math.inf, help="actuator force limit, N")
        s.add_argument(
            "--surface",
            default=None,
            metavar="FAMILY",
            help="sliding-surface family of an SMC controller: "
            + _families_help()
            + "; or state (c1, c3, c4 in --value)",
        )
        s.add_argument("--out", default=None, help="output folder for CSV and PNG")
        _add_hardware_flags(s)

    s = sub.add_parser(
        "simulate", **fmt, options=simulate, help="simulate one controller on one road"
    )
    s.set_defaults(func=_cmd_simulate)

    def tune(t: argparse.ArgumentParser) -> None:
        from .tuning import COMFORT_LIMITS as _LIM
        from .tuning import ON_INFEASIBLE as _ONI

        common(t, "not taken: tune chooses the values (simulate takes --value)")
        t.add_argument(
            "--road-class", default="C", help="ISO 8608 class A..H of the comfort target"
        )
        t.add_argument("--speed", type=float, default=20.0, help="speed of the comfort target, m/s")
        t.add_argument(
            "--u-max",
            type=float,
            default=3000.0,
            help="actuator force limit, N: a verification over it is an error",
        )
        t.add_argument(
            "--alpha",
            type=float,
            default=_LIM["alpha"],
            help="required decay rate of every mode of the whole loop, 1/s",
        )
        t.add_argument(
            "--rms-travel-max",
            type=float,
            default=_LIM["rms_travel_max"],
            help="RMS travel limit, m",
        )
        t.add_argument(
            "--rms-tyre-load-max",
            type=float,
            default=_LIM["rms_tyre_load_max"],
            help="RMS dynamic tyre load limit, fraction of the static load",
        )
        t.add_argument("--seed", type=int, default=0, help="seed of the gain search (>= 0)")
        t.add_argument(
            "--on-infeasible",
            default="raise",
            choices=list(_ONI),
            help="when the limits conflict: raise (name the conflict) or relax "
            "them as little as needed and tune under the relaxed limits",
        )
        t.add_argument("--out", default="tuning", help="output folder (JSON, PNG)")
        t.set_defaults(T=30.0)  # after --T is added: the verification horizon

    t = sub.add_parser(
        "tune", **fmt, options=tune, help="comfort tuning on an ISO 8608 road, whole loop certified"
    )
    t.set_defaults(func=_cmd_tune)

    def compare(c: argparse.ArgumentParser) -> None:
        plant(c)
        c.add_argument("--T", type=float, default=10.0, help="horizon of every run, s")
        c.add_argument("--no-pareto", action="store_true", help="skip the trade-off study")
        c.add_argument(
            "--families",
            default=None,
            help="trade-off families, comma list of studies.compare.FRONT_FAMILIES names "
            "(default: all; LQR, the reference, is always run)",
        )
        c.add_argument(
            "--semi-active",
            nargs="?",
            const="variable-damper",
            default=None,
            metavar="SPEC",
            help="also run every controller clipped on a semi-active damper, beside its "
            "active row and passive (compare_semiactive.csv): variable-damper (the "
            "default) or mr-damper, options as --actuator's, e.g. "
            "variable-damper:tau_c=0.005",
        )
        c.add_argument("--out", default="compare", help="output folder (CSV, PNG)")
        _add_hardware_flags(c)

    c = sub.add_parser(
        "compare",
        **fmt,
        options=compare,
        help="every controller, force limits matched, and the trade-off fronts",
    )
    c.set_defaults(func=_cmd_compare, value=None)

    def frequency(fq: argparse.ArgumentParser) -> None:
        from .controllers import REGISTRY
        from .studies.amplitude import BAND, N_FREQ_RANGE

        plant(fq)
        fq.add_argument(
            "--controller",
            default="smc-dob",
            choices=list(REGISTRY),
            help="controller whose nonlinear response is measured by amplitude",
        )
        values(fq, "value of that controller's parameters (SI units)")
        fq.add_argument(
            "--amplitudes",
            default="0.001,0.005,0.01,0.05",
            help="road sine amplitudes, m (each > 0), comma list",
        )
        fq.add_argument(
            "--n-freq",
            type=int,
            default=100,
            help=f"frequencies from {BAND[0]:g} to {BAND[1]:g} Hz "
            f"({N_FREQ_RANGE[0]} to {N_FREQ_RANGE[1]})",
        )
        fq.add_argument("--out", default="frequency", help="output folder (CSV, PNG)")

    fq = sub.add_parser(
        "frequency",
        **fmt,
        options=frequency,
        help="transmissibility of every controller; amplitude family of one",
    )
    fq.set_defaults(func=_cmd_frequency)

    dm = sub.add_parser("demo", **fmt, help="open the classroom notebook (or say how)")
    dm.add_argument(
        "--print-only",
        action="store_true",
        help="only print how to open it, do not start JupyterLab",
    )
    dm.set_defaults(func=_cmd_demo)

    def sweep(w: argparse.ArgumentParser) -> None:
        w.add_argument("--n-S", type=int, default=12, help="number of surface slopes (1..20 1/s)")
        w.add_argument("--n-phi", type=int, default=5, help="number of boundary layers")
        w.add_argument(
            "--families",
            default="linear,tanh,cubic",
            help="surface families, comma list: " + _families_help(),
        )
        w.add_argument("--masses", default="0.8,1.0,1.2", help="true ms / nominal, comma list")
        w.add_argument("--T", type=float, default=5.0, help="horizon, s")
        w.add_argument("--out", default="study", help="output folder (table and figures)")
        w.add_argument(
            "--checkpoint",
            default=None,
            help="folder of Parquet parts, one per finished chunk: the same "
            "command again resumes (also after Ctrl-C or a kill)",
        )
        w.add_argument(
            "--chunk-size",
            type=int,
            default=2048,
            help="simulations per chunk, the unit of checkpointing",
        )
        w.add_argument(
            "--dask",
            type=int,
            default=0,
            metavar="N",
            help="run on a dask LocalCluster with N workers",
        )
        w.add_argument("--quiet", action="store_true", help="no progress bar")
        _add_hardware_flags(w)

    w = sub.add_parser(
        "sweep", **fmt, options=sweep, help="sliding-surface study on the batch engine"
    )
    w.set_defaults(func=_cmd_sweep)
    mc = sub.add_parser(
        "montecarlo", **fmt, help="robustness Monte Carlo: plant uncertainty x controllers x roads"
    )
    mc.add_argument("--runs", type=int, default=100_000, help="number of simulations")
    mc.add_argument("--T", type=float, default=5.0, help="horizon of every run, s")
    mc.add_argument("--seed", type=int, default=0, help="seed of the plant sample")
    mc.add_argument(
        "--dask",
        type=int,
        default=0,
        metavar="N",
        help="run on a dask LocalCluster of N single-thread workers",
    )
    mc.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing dask cluster, e.g. tcp://10.0.0.5:8786",
    )
    mc.add_argument(
        "--timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds to wait for --scheduler to answer",
    )
    mc.add_argument(
        "--chunk-size",
        type=int,
        default=4096,
        help="simulations per chunk, the unit of checkpointing",
    )
    mc.add_argument(
        "--out", default="montecarlo", help="output folder (Parquet parts, summary CSV)"
    )
    mc.add_argument("--quiet", action="store_true", help="no progress bar")
    mc.set_defaults(func=_cmd_montecarlo)
    rp = sub.add_parser(
        "report", **fmt, help="one self-contained HTML page: reproduction, comparison, tuning"
    )
    rp.add_argument("--out", default="report", help="output folder (report.html)")
    rp.add_argument("--T", type=float, default=5.0, help="horizon of the reproduction, s")
    rp.add_argument(
        "--compare-T", type=float, default=10.0, help="horizon of the comparison's runs, s"
    )
    rp.add_argument("--fast", action="store_true", help="looser tolerances (demo/CI)")
    rp.set_defaults(func=_cmd_report)
    hs = sub.add_parser(
        "hardware", **fmt, help="actuator bandwidth, sample rate and sensor noise studies"
    )
    hs.add_argument("--T", type=float, default=30.0, help="horizon of every run, s")
    hs.add_argument("--u-max", type=float, default=3000.0, help="force limit, N")
    hs.add_argument("--out", default="hardware", help="output folder (CSV, PNG)")
    hs.set_defaults(func=_cmd_hardware)
    rb = sub.add_parser(
        "robust",
        **fmt,
        help="H-infinity gammas, mu margins, D-K and sampled actuators",
        description="Robust control study: H-infinity gammas of MathWorks' "
        "designs, mu robust-stability margins of the registry controllers "
        "(actuator, ms, ks), D-K iteration and sampled actuator errors; "
        "writes CSV tables and PNG figures.",
    )
    rb.add_argument("--out", default="robust", help="output folder (CSV, PNG)")
    rb.add_argument("--samples", type=int, default=100, help="sampled actuators")
    rb.add_argument("--seed", type=int, default=19, help="seed of the sampled actuators")
    norm = rb.add_argument(
        "--error-norm",
        choices=("uniform", "bound"),
        default="uniform",
        help="H-infinity norm of each sampled actuator error: uniform in [0, 1], or 1",
    )
    _renamed_flag(rb, "--gain", norm)  # its old, misleading name
    rb.add_argument(
        "--controllers",
        default=None,
        # %(default).0s prints nothing: it stops the formatter's "(default: None)"
        help="comma-separated registry controllers of the margin table "
        "(default: every registered controller)%(default).0s",
    )
    rb.add_argument(
        "--fast",
        action="store_true",
        help="coarse grids, few searches, and no D-G scaling of the mu upper "
        "bound (D scaling only: looser; the margin table's g_scaling column "
        "says which) - a check that it runs",
    )
    rb.set_defaults(func=_cmd_robust)
    # a command added eagerly (no options=) gets its --quiet when first used, as the others
    if not lazy:
        for cmd in sub.choices.values():
            cmd.load()
    return p


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .plots import plot_heatmap, plot_metric_vs_S, plot_pareto, save_figure
    from .report import study_findings
    from .studies.surface import study_grid, surface_study
    from .sweep import _dask_executor

    try:
        S, phi = study_grid(args.n_S, args.n_phi)
    except SuspensionCtrlError as exc:
        raise _as_flags(exc, n_S="--n-S", n_phi="--n-phi") from None
    if args.dask < 0:
        raise ParameterError(
            f"--dask is a number of workers (>= 1, or 0 for none); received {args.dask}."
        )
    if args.chunk_size < 1:
        raise ParameterError(
            f"--chunk-size is a number of simulations (>= 1); received {args.chunk_size}."
        )
    out = _out_dir(args.out)
    if args.checkpoint is not None:
        _out_dir(args.checkpoint, flag="--checkpoint")
    if len(S) != args.n_S:
        print(
            f"note: {len(S)} slopes, not {args.n_S}: the paper's S = 5 1/s is always "
            "included and slopes are rounded to 0.5 1/s"
        )
    try:
        masses = [float(m) for m in args.masses.split(",")]
    except ValueError:
        raise ParameterError(
            f"--masses must be numbers separated by commas; received {args.masses!r}."
        ) from None
    if not all(m > 0 and math.isfinite(m) for m in masses):
        raise ParameterError(
            f"--masses are ratios of the true sprung mass to the controller's "
            f"belief and must be > 0; received {args.masses!r}."
        )
    if 1.0 not in masses:  # the figures and the findings are at the nominal mass
        masses = sorted({*masses, 1.0})
        print(
            f"note: masses {', '.join(f'{m:g}' for m in masses)}: the nominal 1.0 is always "
            "included (the figures and findings are drawn at it)"
        )
    kw = {
        "S_values": S,
        "phi_values": phi,
        "ms_scales": masses,
        "T": args.T,
        "checkpoint": args.checkpoint,
        "progress": not args.quiet,
        "hardware": _hardware(args),
        "chunk_size": args.chunk_size,
        "families": [f.strip() for f in args.families.split(",") if f.strip()],
    }
    if args.dask:
        with _dask_executor(args.dask) as executor:
            df = surface_study(executor=executor, **kw)
    else:
        df = surface_study(**kw)
    from ._optional import OptionalDependencyError, require

    wrote = "study.parquet, study.csv"
    try:  # the same table as study.csv; Parquet needs the parquet extra
        require("pyarrow")
        df.to_parquet(out / "study.parquet")
    except OptionalDependencyError as exc:
        wrote = "study.csv"
        print(f"note: study.parquet not written: {exc}")
    df.to_csv(out / "study.csv", index=False)
    save_figure(plot_metric_vs_S(df, "wk_rms_body_acc"), out / "wk_vs_S.png")
    save_figure(plot_metric_vs_S(df, "peak_susp_travel"), out / "travel_vs_S.png")
    save_figure(plot_heatmap(df, "wk_rms_body_acc"), out / "heatmap_S_phi.png")
    save_figure(plot_pareto(df), out / "pareto_two_bump.png")
    print(study_findings(df))
    a = df.attrs
    chunks = len(a["computed_chunks"]) + len(a["resumed_chunks"])
    kept = (
        f"; {len(a['resumed_chunks'])} of {chunks} chunks resumed from {args.checkpoint}"
        if args.checkpoint is not None
        else ""
    )
    print(
        f"{len(df)} rows ({a['computed_runs']} simulated in {a['wall_time']:.1f} s{kept}); "
        f"wrote {wrote} and 4 figures in {out}"
    )
    return 0


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    import time

    import pandas as pd

    from ._resources import peak_rss_sampler
    from .studies.montecarlo import mc_summary, robustness_mc
    from .sweep import _dask_executor

    if args.runs < 6:
        raise ParameterError(
            f"--runs must be >= 6 (3 controllers x 2 roads); received {args.runs}."
        )
    if args.dask < 0:
        raise ParameterError(
            f"--dask is a number of workers (>= 1, or 0 for none); received {args.dask}."
        )
    if args.dask and args.scheduler:
        raise ParameterError(
            "give --dask N (a local cluster) or --scheduler ADDRESS (an existing one), not both."
        )
    if not (math.isfinite(args.timeout) and args.timeout > 0):
        raise ParameterError(
            f"--timeout is how long to wait for --scheduler, in s (> 0); received {args.timeout:g}."
        )
    if args.chunk_size < 1:
        raise ParameterError(
            f"--chunk-size is a number of simulations (>= 1); received {args.chunk_size}."
        )
    out = _out_dir(args.out)
    parts = out / "parts"
    stop = peak_rss_sampler()
    t0 = time.perf_counter()
    kw = {
        "T": args.T,
        "seed": args.seed,
        "checkpoint": parts,
        "progress": not args.quiet,
        "collect": False,
        "chunk_size": args.chunk_size,
    }
    if args.dask or args.scheduler:
        with _dask_executor(args.dask, args.scheduler, args.timeout) as executor:
            df = robustness_mc(args.runs, executor=executor, **kw)
    else:
        df = robustness_mc(args.runs, **kw)
    wall = time.perf_counter() - t0
    summary = mc_summary(df)
    summary.to_csv(out / "summary.csv", index=False)
    peak = stop()
    with pd.option_context(
        "display.width", 200, "display.max_columns", 30, "display.float_format", "{:.4g}".format
    ):
        print(summary.to_string(index=False))
    n = int(summary["runs"].sum())
    done, resumed = df.attrs["computed_runs"], df.attrs["resumed_runs"]
    if done == 0:  # a rate over no work would be meaningless
        work = f"all {n} runs were already in {parts}; nothing computed"
    else:  # the rate of what this call computed (reading resumed parts back is small)
        work = f"{done} runs computed in {wall:.1f} s ({1e3 * wall / done:.3f} ms per run)" + (
            f", {resumed} resumed from {parts}" if resumed else ""
        )
    print(
        f"{work}; peak RSS of this process and its workers {peak / 2**20:.0f} MB; metrics "
        f"in {parts}/part-*.parquet, summary.csv in {out}"
    )
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from .report import build_report, check_horizons

    check_horizons(args.T, args.compare_T, names=("--T", "--compare-T"))  # before any work
    out = _out_dir(args.out)
    path = build_report(
        out, T=args.T, compare_T=args.compare_T, fast=args.fast, progress=not args.quiet
    )
    print(
        f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB, figures embedded); open it in a browser"
    )
    return 0


def _cmd_hardware(args: argparse.Namespace) -> int:
    import pandas as pd

    from .plots import plot_hardware_study, plot_responses, save_figure
    from .studies.hardware import STUDIES, failure_points, hardware_study, limit_cycle

    check = [("--T", args.T), ("--u-max", args.u_max)]
    for flag, v in check:
        if not (v > 0 and math.isfinite(v)):
            raise ParameterError(f"{flag} must be a positive number; received {v:g}.")
    out = _out_dir(args.out)
    for st in STUDIES:
        df = hardware_study(st, T=args.T, u_max=args.u_max, progress=not args.quiet)
        df.to_csv(out / f"hardware_{st}.csv", index=False)
        save_figure(plot_hardware_study(df), out / f"hardware_{st}.png")
        print(f"\n{st} ({df.attrs['road']}, {args.T:g} s, u_max {args.u_max:g} N):")
        cols = [
            "controller",
            "label",
            "wk_rms_body_acc",
            "rms_susp_travel",
            "rms_tyre_load_ratio",
            "rms_u",
            "growth",
            "chatter",
            "saturated",
            "fails",
        ]
        with pd.option_context("display.width", 200, "display.float_format", "{:.4g}".format):
            print(df[cols].rename(columns=_with_units).to_string(index=False))
            print("first failing setting per controller:")
            print(failure_points(df).to_string(index=False))
    resp = limit_cycle(T=args.T, u_max=args.u_max, progress=not args.quiet)
    slow = next(iter(resp)).split(", ")[-1]  # the study's rate, e.g. "10 Hz"
    save_figure(
        plot_responses(
            resp, ["x1", "susp_travel", "u"], title=f"SMC + DOB at {slow}: the limit cycle"
        ),
        out / "hardware_limit_cycle.png",
    )
    print(f"wrote hardware_*.csv and 4 figures in {out}")
    return 0


def _cmd_robust(args: argparse.Namespace) -> int:
    import pandas as pd

    from .controllers import REGISTRY
    from .plots import save_figure
    from .studies.robust import robust_study

    if args.samples < 1:
        raise ParameterError(f"--samples must be a positive integer; received {args.samples}.")
    names = None
    if args.controllers:
        names = [n.strip() for n in args.controllers.split(",") if n.strip()]
        bad = [n for n in names if n not in REGISTRY]
        if bad:
            raise ParameterError(
                f"--controllers: unknown {bad}; expected names of "
                f"{list(REGISTRY)}, comma-separated."
            )
    out = _out_dir(args.out)
    study = robust_study(
        fast=args.fast,
        samples=args.samples,
        seed=args.seed,
        error_norm=args.error_norm,
        names=names,
        progress=not args.quiet,
    )
    with pd.option_context(
        "display.width", 200, "display.max_colwidth", 40, "display.float_format", "{:.4g}".format
    ):
        for stem, table in study.tables.items():
            table.to_csv(out / f"{stem}.csv", index=False)
            if stem != "sampled_actuators":
                print(f"\n{stem}:")
                print(table.to_string(index=False))
    for stem, fig in study.figures.items():
        save_figure(fig, out / f"{stem}.png")
    print(f"wrote {len(study.tables)} CSV tables and {len(study.figures)} figures in {out}")
    return 0


def _cmd_tune(args: argparse.Namespace) -> int:
    from .plots import plot_poles, plot_responses, save_figure
    from .studies.comfort import RESPONSE_SIGNALS, tuned_comparison
    from .tuning import tune

    if args.value:
        raise ParameterError(
            f"tune chooses the values itself; --value {' '.join(args.value)} cannot be "
            "honoured. Drop --value, or simulate a design of your own with "
            "'suspension-ctrl simulate --value ...'."
        )
    if args.T < 30.0:
        raise ParameterError(
            f"--T is the verification horizon and must be >= 30 s; received {args.T:g}."
        )
    params = _params(args)
    out = _out_dir(args.out)
    res = tune(
        args.road_class,
        args.speed,
        params=params,
        u_max=args.u_max,
        alpha=args.alpha,
        rms_travel_max=args.rms_travel_max,
        rms_tyre_load_max=args.rms_tyre_load_max,
        seed=args.seed,
        verify_T=args.T,
        on_infeasible=args.on_infeasible,
        progress=not args.quiet,
    )
    d = res.design
    print(f"tuned for ISO 8608 {args.road_class} at {args.speed:g} m/s in {res.wall_time:.2f} s:")
    for key, value in res.relaxed_limits.items():  # the limits relax had to raise
        print(
            f"  RELAXED limit {key}: {res.settings[key]:.4g} -> {value:.4g} "
            f"(+{100 * (value / res.settings[key] - 1):.0f} %; the requested limits conflict)"
        )
    print(
        f"  S = {d.values()['S']:.4g} 1/s, K = {d.K:.4g} 1/s, kst = {d.kst:.4g} m/s^2, "
        f"phi = {d.phi:.4g} m/s, L = {d.gain.l1:.4g} 1/s, u_max = {d.u_max:.0f} N"
    )
    lc = res.loop
    print(
        f"  whole loop: every pole at Re <= {lc.margin:.3g} 1/s over the box (required "
        f"-{lc.alpha:g}; binding: {lc.mode})"
    )
    v = res.verification
    print(
        f"  verified on the nonlinear loop for {args.T:g} s on {sorted(set(v['road']))}: "
        f"peak force {v['peak_u'].max():.0f} N <= {args.u_max:.0f} N, largest growth "
        f"{v['growth'].max():.2f}"
    )
    cmp = tuned_comparison(
        d, args.road_class, args.speed, params=params, u_max=args.u_max, T=args.T, table_T=60.0
    )
    shown = cmp.table.rename(columns=_with_units)
    print("\nISO road: spectral (linear loop) and batch engine (nonlinear loop, 60 s):")
    print(shown.to_string(float_format="{:.4g}".format))
    res.to_json(out / "tuning.json")
    cmp.table.to_csv(out / "iso_comparison.csv")
    save_figure(
        plot_poles(cmp.loops, alpha=args.alpha, title="whole-loop poles (nominal)"),
        out / "poles.png",
    )
    save_figure(
        plot_responses(
            cmp.responses,
            list(RESPONSE_SIGNALS),
            road=False,
            title=f"ISO 8608 {args.road_class} at {args.speed:g} m/s, {args.T:g} s",
        ),
        out / "response.png",
    )
    print(f"wrote tuning.json, iso_comparison.csv, poles.png and response.png in {out}")
    return 0


def _semi_active(args: argparse.Namespace) -> Any:
    """The damper of ``compare --semi-active`` (None without the flag), checked before
    the comparison's minutes."""
    from .hardware import SEMI_ACTIVE, parse_actuator

    spec = args.semi_active
    if spec is None:
        return None
    name = spec.partition(":")[0].strip()
    if name not in SEMI_ACTIVE:
        raise ParameterError(
            f"--semi-active takes a semi-active damper, one of {list(SEMI_ACTIVE)}; received "
            f"{spec!r}. E.g. --semi-active variable-damper:tau_c=0.005 (or the flag alone)."
        )
    if args.sample_time is not None or args.actuator.partition(":")[0].strip() != "ideal":
        raise ParameterError(
            "--semi-active compares each controller's active row (the ideal actuator, "
            "continuous) with its row on the damper; received "
            f"--actuator {args.actuator}"
            + (f" --sample-time {args.sample_time:g}" if args.sample_time is not None else "")
            + ". Drop --actuator and --sample-time, or run the two comparisons apart."
        )
    try:
        return parse_actuator(spec)
    except SuspensionCtrlError as exc:
        raise type(exc)(f"--semi-active: {exc}") from None


def _cmd_compare(args: argparse.Namespace) -> int:
    from .controllers import REGISTRY
    from .metrics import METRIC_UNITS
    from .plots import (
        controller_color,
        plot_bars,
        plot_fronts,
        plot_margins,
        plot_responses,
        save_figure,
    )
    from .studies.compare import (
        COMPARE_METRICS,
        compare,
        front_families,
        front_summary,
        pareto_study,
        semi_active_rows,
    )

    params = _params(args)
    semi = _semi_active(args)  # checked before the comparison's minutes, as the families
    fams = None  # checked before the comparison's minutes; LQR is the fronts' reference
    if args.families is not None:
        fams = front_families([f.strip() for f in args.families.split(",") if f.strip()])
        fams = ["LQR", *(f for f in fams if f != "LQR")]
    out = _out_dir(args.out)
    res = compare(
        params, T=args.T, hardware=_hardware(args), progress=not args.quiet, margins_too=True
    )
    table = res.table
    table.to_csv(out / "compare.csv", index=False)
    shown = table.pivot(index="controller", columns="road", values="wk_rms_body_acc")
    print(f"Wk RMS body acceleration [m/s^2], {args.T:g} s per road (batch engine):")
    print(
        shown.loc[list(dict.fromkeys(table["controller"]))].to_string(float_format="{:.3f}".format)
    )
    print("\nhow each controller's parameters were chosen:")
    for name, rule in res.rules.items():
        vals = table.loc[table["controller"] == name, "values"].iloc[0]
        print(f"  {name:10s} {vals}: {rule}")
    save_figure(
        plot_bars(table, COMPARE_METRICS, title=f"controllers compared ({args.T:g} s per road)"),
        out / "compare_bars.png",
    )
    save_figure(
        plot_margins(table, title="robust stability (actuator, ms, ks)"),
        out / "compare_margins.png",
    )
    for road in ("two_bump", "isoC20"):
        resp = {REGISTRY[n].label: r for (n, rl), r in res.responses.items() if rl == road}
        colors = {REGISTRY[n].label: controller_color(n) for n in REGISTRY}
        save_figure(
            plot_responses(
                resp,
                ["x1", "susp_travel", "tyre_force", "u"],
                title=f"every controller on {road}",
                colors=colors,
            ),
            out / f"compare_{road}.png",
        )
    wrote = [
        "compare.csv",
        "compare_bars.png",
        "compare_margins.png",
        "compare_two_bump.png",
        "compare_isoC20.png",
    ]
    if semi is not None:
        sa = semi_active_rows(res, semi, params=params, T=args.T)
        sa.to_csv(out / "compare_semiactive.csv", index=False)
        wk = sa.pivot_table(
            index="controller", columns=["road", "device"], values="wk_rms_body_acc"
        )
        print(f"\nWk RMS body acceleration [m/s^2] on the {semi.label}, clipped:")
        for road in dict.fromkeys(sa["road"]):
            print(
                f"  {road}: passive {wk.loc['passive', (road, 'passive')]:.3f}; "
                + "; ".join(
                    f"{n} {wk.loc[n, (road, 'active')]:.3f} -> "
                    f"{wk.loc[n, (road, 'semi-active')]:.3f}"
                    for n in dict.fromkeys(sa["controller"])
                    if n != "passive"
                )
            )
        wrote.append("compare_semiactive.csv")
    if not args.no_pareto:
        df = pareto_study(params, T=max(args.T, 20.0), families=fams, progress=not args.quiet)
        df.to_csv(out / "pareto.csv", index=False)
        print("\nEach family's front against the LQ front (Wk RMS ratio at equal abscissa):")
        gaps = front_summary(df)
        for road in gaps["road"].unique():
            save_figure(plot_fronts(df, road), out / f"fronts_{road}.png")
            wrote.append(f"fronts_{road}.png")
        for g in gaps.to_dict("records"):
            ratio = (
                f"median {g['median']:.3f}, range {g['min']:.3f} .. {g['max']:.3f} "
                f"({g['points']} front points)"
                if g["points"]
                else "no front point in the LQ front's range"
            )
            print(
                f"  {g['family']:20s} {g['road']:9s} vs {g['objective']} "
                f"[{METRIC_UNITS[g['objective']]}]: {ratio}; lowest Wk {g['lowest_wk']:.3f} "
                f"(LQ {g['against_lowest_wk']:.3f})"
            )
        wrote.append("pareto.csv")
    print(f"wrote {', '.join(wrote)} in {out}")
    return 0


def _cmd_frequency(args: argparse.Namespace) -> int:
    from .controllers import REGISTRY
    from .plots import controller_color, plot_road_response, save_figure
    from .studies.amplitude import DEPARTURE, amplitude_study

    try:
        amps = [float(a) for a in args.amplitudes.split(",") if a.strip()]
    except ValueError:
        amps = []
    if not amps:
        raise ParameterError(
            f"--amplitudes must be numbers in m separated by commas; received {args.amplitudes!r}."
        )
    _out_dir(args.out, create=False)  # a file there is refused before any work
    params = _params(args)
    try:  # the study checks its settings before any computation
        st = amplitude_study(
            args.controller,
            amps,
            n_freq=args.n_freq,
            params=params,
            values=parse_assignments(args.value, "--value"),
            progress=not args.quiet,
        )
    except SuspensionCtrlError as exc:
        raise _as_flags(exc, amplitudes="--amplitudes", n_freq="--n-freq") from None
    # figures and table only once every response is computed (a divergence writes nothing)
    out = _out_dir(args.out)
    label = st.label
    colors = {c.label: controller_color(n) for n, c in REGISTRY.items()}
    save_figure(
        plot_road_response(
            st.linear,
            params=params,
            colors=colors,
            wk=True,
            title="road transmissibility, linear(ised) loops, registry defaults",
        ),
        out / "linear_all.png",
    )
    curves = {
        f"{label}, linear": st.linear[label],
        **{f"{label}, {a * 1e3:g} mm": r for a, r in st.family.items()},
    }
    save_figure(
        plot_road_response(
            curves, params=params, wk=True, title=f"{label}: response by road amplitude"
        ),
        out / f"amplitude_{args.controller}.png",
    )
    st.magnitudes.to_csv(out / "magnitudes.csv", index=False)
    print(f"{label}: largest departure of the body-acceleration response from the linear one")
    over = 100 * DEPARTURE
    for d in st.departures.to_dict("records"):
        first = float(d["first_over_Hz"])
        where = (
            f"; > {over:g} % from {first:.2f} Hz"
            if math.isfinite(first)
            else f"; within {over:g} % everywhere"
        )
        print(
            f"  {float(d['amplitude']) * 1e3:6g} mm: {100 * float(d['departure']):6.1f} % "
            f"at {float(d['at_Hz']):.2f} Hz{where} (harmonic distortion up to "
            f"{100 * float(d['distortion']):.1f} %)"
        )
    print(f"wrote linear_all.png, amplitude_{args.controller}.png and magnitudes.csv in {out}")
    return 0


def _as_flags(exc: SuspensionCtrlError, **flags: str) -> SuspensionCtrlError:
    """The library's error with its argument names replaced by the flags the user typed.

    A keyword as the API spells it becomes the flag with its value: ``name=value`` (a
    quoted string unquoted), ``flag`` alone for ``name=True``, and a call that passes
    only that keyword (``Sensors(..., allow_drift=True)``) the flag alone. Otherwise a
    name is replaced where it starts the message, and anywhere as a whole word if it is
    an identifier with an underscore (a plain word such as "amplitudes" is also prose).

    Examples
    --------
    >>> from suspension_ctrl._validation import ParameterError
    >>> exc = ParameterError("use estimator='x+y', or Sensors(..., allow_drift=True).")
    >>> print(_as_flags(exc, estimator="--estimator", allow_drift="--allow-drift"))
    use --estimator x+y, or --allow-drift.
    """
    return type(exc)(_flag_text(str(exc), flags))


def _flag_text(msg: str, flags: dict[str, str]) -> str:
    """:func:`_as_flags`'s rewriting of one message."""
    import re

    value = r"('[^']*'|\"[^\"]*\"|[^\s,;()]+)"
    for name, flag in flags.items():
        key = re.escape(name)

        def kw(m: re.Match[str], flag: str = flag) -> str:
            v, end = m.group(1), ""
            if v[0] not in "'\"" and v.endswith("."):  # the sentence's full stop
                v, end = v[:-1], "."
            v = v.strip("'\"")
            return (flag if v == "True" else f"{flag} {v}") + end

        # a call with only this keyword (and "..."): the flag stands for the whole call
        msg = re.sub(rf"\b[A-Za-z_][\w.]*\((?:\.\.\., )?{key}={value}(?:, \.\.\.)?\)", kw, msg)
        msg = re.sub(rf"(?<![\w-]){key}={value}", kw, msg)
        if msg.startswith(f"{name} "):
            msg = flag + msg[len(name) :]
        if "_" in name:
            msg = re.sub(rf"(?<![\w-]){key}\b", flag, msg)
    return msg


#: The library's keywords the hardware flags stand for (:func:`_add_hardware_flags`):
#: every command with those flags shows its errors in them.
_HARDWARE_KEYWORDS = {"allow_drift": "--allow-drift", "estimator": "--estimator"}


def _error_text(exc: SuspensionCtrlError, args: argparse.Namespace) -> str:
    """A command's error as the CLI user reads it: keywords as that command's flags."""
    flags = dict(_HARDWARE_KEYWORDS) if hasattr(args, "allow_drift") else {}
    if hasattr(args, "surface"):  # simulate: the registry's family is --surface
        flags["family"] = "--surface"
    elif hasattr(args, "families"):  # sweep
        flags["family"] = "--families"
    return _flag_text(str(exc), flags) if flags else str(exc)


def _cmd_demo(args: argparse.Namespace) -> int:
    import shutil
    import subprocess

    nb = Path(__file__).resolve().parent.parent / "notebooks" / "00_classroom.ipynb"
    lab = shutil.which("jupyter-lab")
    # the notebook is in the source repository (notebooks/), not in an installed wheel
    where = (
        f'the classroom notebook is {nb}; open it with: pip install -e ".[notebooks]" '
        f"&& jupyter lab {nb}."
        if nb.exists()
        else "the classroom notebook, notebooks/00_classroom.ipynb, comes with the source "
        "repository, not with the installed package; in a checkout: pip install -e "
        '".[notebooks]" && jupyter lab notebooks/00_classroom.ipynb.'
    )
    how = (
        f'{where} Without Jupyter: python -c "from suspension_ctrl.studies import '
        "classroom; classroom.demo_figure('smc-dob').savefig('demo.png')\""
    )
    if args.print_only or lab is None or not nb.exists():
        print(how)
        return 0
    print(f"starting JupyterLab on {nb} (Ctrl-C to stop)")
    return subprocess.call([lab, str(nb)])


def _out_dir(path: str, *, flag: str = "--out", create: bool = True) -> Path:
    """Create an output folder before any work, or fail with a one-line message.

    ``create=False`` only refuses a path that is a file (for a command that writes
    nothing unless its work succeeds).
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"{flag} {path!r} is a file, not a folder; pass a folder name.")
    if not create:
        return out
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(
            f"{flag} {path!r} cannot be created ({exc.strerror}); pass a writable folder."
        ) from None
    return out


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
    try:  # a command's options import the registry (seconds): Ctrl-C there is one line too
        args = build_parser().parse_args(argv)
    except Exception as exc:  # Ctrl-C inside an import arrives wrapped (interrupted_by)
        if interrupted_by(exc) is None:
            raise
        print("suspension-ctrl: interrupted", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("suspension-ctrl: interrupted", file=sys.stderr)
        return 130
    try:
        _check_number_flags(args)
    except SuspensionCtrlError as exc:
        print(f"suspension-ctrl: error: {exc}", file=sys.stderr)
        return 2
    # the library's warnings are messages to the user here, not source locations
    warnings.formatwarning = lambda msg, cat, *a, **k: f"suspension-ctrl: warning: {msg}\n"
    _warn_renamed_flags(args)
    try:
        return int(args.func(args))
    except SuspensionCtrlError as exc:
        print(f"suspension-ctrl: error: {_error_text(exc, args)}", file=sys.stderr)
        return 2
    except Interrupted as exc:  # a long run that says what it kept and how to resume
        print(f"suspension-ctrl: interrupted; {exc}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:  # Ctrl-C: one line and the shell's code, no traceback
        print("suspension-ctrl: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # the command's lazy imports: Ctrl-C there arrives wrapped
        if interrupted_by(exc) is None:
            raise
        print("suspension-ctrl: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
