"""The batch engine's layout pins the design table's columns and the lanes' rows by name:
the column order is the declaration's, every named position is its column's, a swapped
declaration moves the positions with it, a renamed column fails by its name, and the
kernels read a table by its columns' names (a reordered table runs the same, a swapped
hardware declaration runs the same, a missing column is refused by name)."""

import os
import subprocess
import sys

import numpy as np
import pytest

from suspension_ctrl import ParameterError, engine, roads
from suspension_ctrl.components import LTI_MAX_STATES, LTI_SIZE, encode_lti
from suspension_ctrl.design import default_design
from suspension_ctrl.engine import layout
from suspension_ctrl.hardware import ACTUATORS, HW_COLUMNS, Hardware, first_order
from suspension_ctrl.surfaces import CubicSurface, SurfaceCode, TanhSurface

# the declaration, written out here independently of the module (a change to the layout
# must be made twice: here on purpose)
HEAD = [
    "ms",
    "mu",
    "k1s",
    "k2s",
    "kt",
    "ct",
    "g",
    "c0",
    "amp",
    "freq",
    "phase",
    "gm",
    "gmu",
    "kind",
    "S",
    "b",
    "c",
    "m3",
    "c4",
    "K",
    "kst",
    "phi",
    "u_max",
    "l1",
    "l3",
    "use_ctrl",
    "use_obs",
    "road",
    "lti_nc",
]


def test_columns_are_the_declaration():
    lti = [f"lti{j}" for j in range(LTI_SIZE)]
    assert layout.COLUMNS == [*HEAD, *lti, *HW_COLUMNS, *layout.CONTACT_COLUMNS]
    assert len(set(layout.COLUMNS)) == len(layout.COLUMNS)
    assert layout.COL == {k: i for i, k in enumerate(layout.COLUMNS)}
    assert engine.COLUMNS is layout.COLUMNS


def test_every_named_position_is_its_columns():
    for name in layout.TableColumns._fields:
        assert getattr(layout.C, name) == layout.COLUMNS.index(name), name
    # the lanes gathered from the table: row name = column name, gathered from it
    assert list(layout.LANE_IDX) == [layout.COLUMNS.index(k) for k in layout.LANE_COLUMNS]
    for name in layout.LANE_ROWS:
        assert layout.LANE_ROWS[getattr(layout.ROW, name)] == name
    assert layout.LANE_ROWS[len(layout.LANE_COLUMNS) :] == ("delta0", "xur", "static")
    # the SMC workspace follows the parameters, then the sums and the Wk state
    assert layout.SMC.x1 == len(layout.LANE_ROWS)
    assert layout.SMC_SUMS == layout.SMC.stop_force + 1
    assert list(layout.HW_IDX) == [layout.COLUMNS.index(k) for k in layout.ACT_PARAMS]


def test_a_swapped_declaration_moves_the_positions():
    cols = list(layout.COLUMNS)
    i, j = cols.index("K"), cols.index("phi")
    cols[i], cols[j] = cols[j], cols[i]
    swapped = layout.table_index(cols)
    assert (swapped.K, swapped.phi) == (layout.C.phi, layout.C.K)
    others = [f for f in layout.TableColumns._fields if f not in ("K", "phi")]
    assert [getattr(swapped, f) for f in others] == [getattr(layout.C, f) for f in others]


def test_a_renamed_column_fails_by_name():
    cols = ["gain" if k == "K" else k for k in layout.COLUMNS]
    with pytest.raises(KeyError, match="'K'"):
        layout.table_index(cols)


def test_a_table_without_a_column_is_refused_by_name():
    tab = engine.design_table().rename(columns={"K": "gain"})
    with pytest.raises(ParameterError, match="K"):
        engine.simulate_batch(tab, roads.two_bump(), T=0.1)


def test_codes_come_from_their_registries():
    assert {k: getattr(layout, f"ACT_{k.upper().replace('-', '_')}") for k in ACTUATORS} == {
        k: a.code for k, a in ACTUATORS.items()
    }
    assert (layout.CTRL_PASSIVE, layout.CTRL_SMC, layout.CTRL_LTI) == tuple(
        layout.CTRL_CODE[k] for k in ("passive", "smc", "lti")
    )


def test_lti_offsets_are_where_encode_lti_writes():
    rng = np.random.default_rng(7)
    nc = 3
    A, B, C, D = (rng.normal(size=s) for s in ((nc, nc), (nc, 4), (1, nc), (1, 4)))
    blk = encode_lti(A, B, C, D)[1:]  # after lti_nc: the lti0.. columns
    m = LTI_MAX_STATES
    np.testing.assert_array_equal(blk[layout.LTI_A : layout.LTI_B].reshape(m, m)[:nc, :nc], A)
    np.testing.assert_array_equal(blk[layout.LTI_B : layout.LTI_C].reshape(m, 4)[:nc], B)
    np.testing.assert_array_equal(blk[layout.LTI_C : layout.LTI_D][:nc], C.ravel())
    np.testing.assert_array_equal(blk[layout.LTI_D :], D.ravel())


def test_surface_code_fields_name_the_slope_S():  # noqa: N802  (S is the name)
    # one name from the surface to the kernel: the code's field, the column, the lane row
    assert layout.SURFACE_COLUMNS == SurfaceCode._fields
    assert layout.COLUMNS[layout.C.S] == layout.LANE_ROWS[layout.ROW.S] == "S"
    for s in (TanhSurface(4.0, 16.0, 0.01), CubicSurface(4.0, 4e4)):
        assert isinstance(s.code, SurfaceCode) and s.code.S == s.S == 4.0
    # the table's surface columns hold the code, field by field
    d = default_design().replace(surface=TanhSurface(4.0, 16.0, 0.01))
    row = engine.design_table(d).iloc[0]
    cols = layout.COLUMNS[layout.C.kind : layout.C.c4 + 1]
    assert [float(row[k]) for k in cols] == [float(v) for v in d.surface.code]


def test_a_reordered_table_runs_the_same():
    # the kernels read a table by its columns' names, not by its order
    tab = engine.design_table(
        [default_design(), default_design().replace(K=30.0)], controller=["smc-dob", "passive"]
    )
    ref = engine.simulate_batch(tab, roads.two_bump(), T=0.3).metrics
    shuffled = tab[list(np.random.default_rng(3).permutation(tab.columns))]
    got = engine.simulate_batch(shuffled, roads.two_bump(), T=0.3).metrics
    assert got.equals(ref)  # the same arithmetic: bit for bit


_SWAP_SCRIPT = """
import sys
from suspension_ctrl import hardware
cols = hardware.HW_COLUMNS
if sys.argv[1] == "swap":   # before the engine is imported: its layout follows
    i, j = cols.index("w"), cols.index("f_max")
    cols[i], cols[j] = cols[j], cols[i]
from suspension_ctrl import engine, roads
from suspension_ctrl.design import default_design
from suspension_ctrl.hardware import Hardware, first_order
assert (engine.COLUMNS.index("w") < engine.COLUMNS.index("f_max")) == (sys.argv[1] != "swap")
tab = engine.design_table(default_design(), hardware=Hardware(first_order(60.0, f_max=900.0)))
print(repr(float(engine.simulate_batch(tab, roads.two_bump(), T=0.5).metrics["peak_u"][0])))
"""


@pytest.mark.slow
def test_a_swapped_hardware_declaration_runs_the_same(tmp_path):
    # two processes, one with two hardware columns swapped; a kernel freezes the layout's
    # positions when it compiles, so the swapped one compiles into a numba cache of its
    # own (the plain one loads the checkout's: compiling it again would add about a
    # minute of CI for nothing the test checks)
    out = []
    for mode in ("plain", "swap"):
        env = dict(os.environ)
        if mode == "swap":
            env["NUMBA_CACHE_DIR"] = str(tmp_path / mode)
        res = subprocess.run(
            [sys.executable, "-c", _SWAP_SCRIPT, mode],
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
            check=True,
        )
        out.append(float(res.stdout.strip().splitlines()[-1]))
    assert out[0] == out[1] and 0 < out[0] <= 900.0


def test_the_first_order_limit_is_read_by_name():
    # f_max bounds the applied force: read from its own column whatever its position
    tab = engine.design_table(default_design(), hardware=Hardware(first_order(60.0, f_max=300.0)))
    # T = 1 s: the first bump starts at 0.5 s (before it the force is 0, or rounding)
    res = engine.simulate_batch(tab, roads.two_bump(), T=1.0)
    assert 0 < res.metrics["peak_u"][0] <= 300.0 * (1 + 1e-12)
