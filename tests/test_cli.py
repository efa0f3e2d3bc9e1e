import pandas as pd
import pytest

import suspension_ctrl as sc
from suspension_ctrl.cli import main, parse_assignments, parse_road


def test_reproduce_fast_writes_figures_and_table(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--fast", "--T", "1.5"]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    for n in ("fig2_passive_step.png", "fig5_smc_dob_two_bump.png", "fig7_force_two_bump.png",
              "observer_two_bump.png", "metrics.csv"):
        assert n in names
    table = pd.read_csv(tmp_path / "metrics.csv", index_col=[0, 1])
    assert table.shape == (6, len(sc.metrics.METRIC_UNITS))
    assert "peak_x1" in capsys.readouterr().out


def test_simulate_command(tmp_path, capsys):
    rc = main(["simulate", "--road", "bump:height=0.03", "--controller", "smc-dob", "--T", "1",
               "--param", "ms=320", "--gain", "K=20", "--out", str(tmp_path)])
    assert rc == 0
    df = pd.read_csv(tmp_path / "response.csv")
    assert {"time", "x1", "u"} <= set(df.columns)
    assert (tmp_path / "response.png").stat().st_size > 10_000
    assert "peak_x1" in capsys.readouterr().out


@pytest.mark.parametrize("argv, match", [
    (["simulate", "--road", "cobbles"], r"unknown road 'cobbles'; expected one of"),
    (["simulate", "--param", "ms=-3"], r"ms must be > 0"),
    (["simulate", "--param", "mass=3"], r"unknown QuarterCarParams field"),
    (["simulate", "--gain", "Q=3"], r"unknown gain\(s\) \['Q'\]"),
    (["simulate", "--gain", "K"], r"--gain expects key=value; received 'K'"),
    (["simulate", "--road", "step:height=0.1,color=red"], r"bad option for road 'step'"),
])
def test_cli_errors_are_messages_not_tracebacks(argv, match, capsys):
    assert main(argv + ["--T", "0.2"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("suspension-ctrl: error:")
    assert pytest.importorskip("re").search(match, err)


def test_parsers():
    assert parse_assignments(["a=1", "b=x"], "--x") == {"a": 1.0, "b": "x"}
    assert parse_road("iso8608:road_class=D,speed=15,seed=4").seed == 4
    assert parse_road("two_bump").starts == (0.5, 3.0)


def test_tune_command(tmp_path, capsys):
    rc = main(["tune", "--mu", "20", "--road", "sine", "--T", "1", "--out", str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "LMI ellipsoid" in out and "tuned for mu = 20" in out
    data = __import__("json").loads((tmp_path / "tuning.json").read_text())
    assert data["certificate"]["lmi"]["x1"] < data["certificate"]["bound37_switching"]["x1"]
    assert (tmp_path / "verification.png").stat().st_size > 10_000


def test_tune_command_infeasible_message(capsys):
    assert main(["tune", "--mu", "20", "--u-max", "300", "--T", "0.5"]) == 2
    assert "Raise u_max" in capsys.readouterr().err


def test_sweep_command(tmp_path, capsys):
    rc = main(["sweep", "--n-S", "2", "--n-phi", "1", "--masses", "1.0", "--T", "0.5",
               "--out", str(tmp_path), "--quiet"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "paper's design" in out
    for f in ("study.parquet", "study.csv", "wk_vs_S.png", "heatmap_S_phi.png",
              "pareto_two_bump.png"):
        assert (tmp_path / f).exists()


def test_sweep_command_bad_masses(capsys):
    assert main(["sweep", "--masses", "heavy", "--quiet"]) == 2
    assert "--masses must be numbers" in capsys.readouterr().err
