"""The reproduction study's library (dsac.reproduction) on tiny grids: numbers of the default
reading (docs/MODEL.md §10 and the analysis engineer's measurements), the two ways to vary l_s,
the scales, the basin and the wall forces it uses from dsac.analysis, the friction and release
maps, the table I/O and the figures (dsac.plots.reproduction)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import GAIT

from dsac import analysis as AN
from dsac import reproduction as R
from dsac.model import Model
from dsac.params import Params, Reading
from dsac.plots import reproduction as P
from dsac.reproduction import checks as C
from dsac.reproduction import claims


@pytest.fixture(scope="module")
def default():
    return R.Setup(Reading().label(), Reading())


@pytest.fixture(scope="module")
def ctx(default):
    """The Table I check run once; later checks read its period-1 point from ``ctx``."""
    c: dict = {}
    row = C.check_table1(default, c)
    return c, row


# --------------------------------------------------------------------------------------------
# setups, l_s modes, scales
# --------------------------------------------------------------------------------------------
def test_ls_modes_change_the_documented_parameters():
    p = Params()
    a = R.ls_params(p, 0.69, "L_s_fixed")
    assert (a.l_s, a.L_s, a.J_Ls, a.m_s, a.gamma) == (0.69, p.L_s, p.J_Ls, p.m_s, p.gamma)
    b = R.ls_params(p, 0.69, "l_fixed")
    assert b.l_s == 0.69
    assert b.L_s == pytest.approx(0.8 * (5 / 3) / 0.69)       # body length l fixed
    assert b.l_s * b.L_s == pytest.approx(p.l_s * p.L_s)      # l / d_wall = 4/3 kept
    assert (b.J_Ls, b.m_s, b.gamma) == (p.J_Ls, p.m_s, p.gamma)
    c = R.ls_params(p, 0.69, "l_fixed_JL")                    # physical J_L fixed instead
    assert c.J_Ls * c.L_s**2 == pytest.approx(p.J_Ls * p.L_s**2)
    assert R.ls_params(p, 0.8, "l_fixed") == p.replace(l_s=0.8)  # Table I is on both paths
    with pytest.raises(ValueError):
        R.ls_params(p, 0.8, "both")


def test_ls_mode_sensitivity_to_the_leg_inertia():
    """J_Ls kept (leg inertia ~ M L^2) or J_L kept: the gait moves by < 1e-3 in |lambda|."""
    su = R.Setup("d")
    for ls in (1.0, 0.69):
        mods = []
        for mode in ("l_fixed", "l_fixed_JL"):
            fp = AN.preferred_p1(su.model(l_s=ls, ls_mode=mode), [GAIT])
            mods.append(fp.max_modulus)
        assert abs(mods[0] - mods[1]) < 1e-3


def test_setup_scales_map_paper_values_onto_the_model():
    su = R.Setup("s", A_scale=1.25, omega_scale=2.0)
    m = su.model()
    assert m.params.A == pytest.approx(1.0)
    assert m.params.gamma == pytest.approx(0.03486 / 4)
    m = su.model(A=0.4, omega=25.0)
    assert m.params.A == pytest.approx(0.5)
    assert m.params.gamma == pytest.approx(0.98 / (0.045 * 50.0**2))
    with pytest.raises(ValueError):
        R.Setup("f", A_scale="fit").model()


def test_setup_lists():
    rs = R.reading_setups()
    assert len(rs) == 16 + 1
    assert rs[0].reading == Reading()
    assert sum(s.reading.release == "contact" for s in rs) == 1
    lifted = R.reading_setups(lifted=True)
    assert len(lifted) == 19 and all(math.isinf(s.blocked_depth) for s in lifted[-2:])
    labels = {s.reading.label() for s in rs if s.reading.release == "paper"}
    assert len(labels) == 16
    assert len(R.default_setups()) == len(rs) + len(R.SCALES)
    one = R.setups_from_config({"readings": "default", "scales": False})
    assert [s.name for s in one] == [Reading().label()]
    assert P.short_setup("below/folded/s=+1/D=1/paper") == "below folded +1 D1"
    assert (P.short_setup("below/folded/s=+1/D=1/contact bd=inf")
            == "below folded +1 D1 contact bd=inf")


# --------------------------------------------------------------------------------------------
# claim checks of the default reading (docs/MODEL.md §10 and the analysis engineer's numbers)
# --------------------------------------------------------------------------------------------
def test_table1_gait(ctx):
    c, row = ctx
    p1 = c["p1"]
    assert row["verdict"] == "agree"
    assert p1.z == pytest.approx(GAIT, abs=2e-6)
    assert p1.max_modulus == pytest.approx(0.92993, abs=2e-5)
    assert p1.climb_per_leap == pytest.approx(0.7731, abs=2e-4)


def test_pd_along_omega_and_A(default, ctx):
    c, _row = ctx
    r = C.check_pd_omega(default, c)
    assert r["verdict"] == "differ"
    assert r["value"] == pytest.approx(65.125, abs=0.05)     # paper: ~25
    r = C.check_pd_A(default, c)
    assert r["value"] == pytest.approx(1.00527, abs=2e-4)   # docs/MODEL.md §10: 1.0053
    assert r["data"]["kind"] == "period_doubling"


def test_eq3_release_check(default, ctx):
    c, _row = ctx
    r = C.check_eq3(default, c)
    d = r["data"]
    assert r["verdict"] == "differ"
    assert d["lambda_n_2pi"] == pytest.approx(-0.390, abs=2e-3)     # docs/MODEL.md §6: -0.40
    assert d["release_delay"] == pytest.approx(0.356, abs=3e-3)     # "about 0.35 rad later"
    assert d["contact_stable"] is False
    assert d["contact_moduli"][0] == pytest.approx(1.467, abs=2e-3)
    assert d["contact_climb"] == pytest.approx(0.2766, abs=5e-4)


def test_omega_fit_scale_puts_the_doubling_at_25():
    su = R.Setup("w", omega_scale="fit").resolved()
    assert su.omega_scale == pytest.approx(65.125 / 25.0, abs=3e-3)
    su = R.Setup("a", A_scale="fit").resolved()
    assert su.A_scale == pytest.approx(1.00527 / 0.8, abs=3e-4)


def test_no_gait_reading_is_not_reproducible():
    """Phase sign -1 with the hanging folded leg: no period-1 point at all."""
    su = R.Setup("s-1", Reading(phase_sign=-1))
    c: dict = {}
    assert C.check_table1(su, c)["verdict"] == "not reproducible"
    assert C.check_eq3(su, c)["verdict"] == "not reproducible"


def test_cascade_along_A_with_blocked_depth_lifted(default):
    pts = R.cascade_along_A(default, n_max=3, guess=GAIT)
    assert pts[0] == pytest.approx(1.0053, abs=3e-4)
    assert pts[1] == pytest.approx(1.2417, abs=1e-3)   # P2 -> P4 (analysis: P4 at 1.25)
    assert pts[2] == pytest.approx(1.2778, abs=1e-3)   # P4 -> P8 (P8 at 1.28)


# --------------------------------------------------------------------------------------------
# forces, basin, maps
# --------------------------------------------------------------------------------------------
def test_friction_demand_and_stance_profile_at_the_gait():
    m = Model()
    lr = m.leap(*GAIT)
    pr = m.stance_profile(GAIT, n=60)
    assert pr.status == "ok"
    # landing phase in the flipped frame: tau = flight time + pi (docs/MODEL.md §5)
    assert pr.tau[0] == pytest.approx((lr.flight_time + math.pi) % (2 * math.pi), abs=1e-9)
    assert pr.tau[-1] == pytest.approx(2 * math.pi, abs=1e-12)
    assert np.max(pr.lambda_n) == pytest.approx(lr.max_lambda_n, abs=1e-9)  # at landing
    need = AN.friction_demand(m, np.array([GAIT])).friction_demand
    assert need == pytest.approx(3.955, abs=2e-3)
    assert need >= lr.friction_demand - 1e-9          # dense >= the kernel's step points
    rel = AN.release_force(m, GAIT)
    assert rel.lambda_n == pytest.approx(pr.lambda_n[-1], abs=1e-6)
    assert rel.lambda_t == pytest.approx(-0.941, abs=2e-3)


def test_basin_tiny_grid(gait):
    m = Model()
    fp = AN.preferred_p1(m, [GAIT])
    ds = AN.basin(m, fp, theta=[-0.45, gait[0], -0.3, 0.2], theta_dot=[gait[1], 1.0],
                 n_max=120)
    names = list(AN.BASIN_OUTCOMES)
    out = ds.outcome.values
    assert out.shape == (2, 4)
    assert [names[v] for v in out[0, :3]] == ["gait"] * 3
    assert out[0, 1] == names.index("gait") and ds.n_leaps.values[0, 1] == 0  # at the gait
    assert names[out[1, 3]] == "blocked"      # far off the admissible strip
    assert ds.attrs["gait_max_modulus"] == pytest.approx(0.92993, abs=2e-5)


def test_stability_maps_two_cells():
    ds = R.stability_maps([0.8, 1.05], [25.0])
    reg = [AN.CELL_REGIMES[v] for v in ds.regime.values[:, 0]]
    assert reg == ["stable_p1", "p2"]                  # doubling at A = 1.005
    assert ds.friction_demand.values[0, 0] == pytest.approx(3.95, abs=0.02)
    cv = [R.CONTACT_VERDICTS[v] for v in ds.contact_vs_paper.values[:, 0]]
    assert cv == ["paper_only_stable", "same_unstable"]
    assert ds.max_modulus_contact.values[0, 0] == pytest.approx(1.467, abs=0.01)


# --------------------------------------------------------------------------------------------
# tables and figures
# --------------------------------------------------------------------------------------------
def _rows():
    su = R.Setup("s-1", Reading(phase_sign=-1))
    rows = [claims.row(su, rid, "x", "not reproducible") for rid in R.CLAIM_ROWS]
    rows[0]["verdict"], rows[0]["value"] = "agree", 0.93
    for r in rows:
        r["seconds"] = 0.1
    return rows


def test_workflow_config_and_targets():
    cfg = R.workflow_config({"shards": 3, "basin": {"n_theta": 10}, "maps": {"A": {"num": 4}}})
    assert cfg["shards"] == 3
    assert cfg["basin"]["n_theta"] == 10 and cfg["basin"]["n_theta_dot"] == 120  # merged
    assert cfg["maps"]["A"] == {"start": 0.05, "stop": 1.25, "num": 4}
    for bad in ({"grid": 1}, {"basin": {"n": 3}}, {"readings": "some"}, {"maps": 3}):
        with pytest.raises(ValueError):
            R.workflow_config(bad)
    assert R.workflow_config(None) == R.WORKFLOW_DEFAULTS
    t = R.workflow_targets(R.workflow_config(None))
    assert "results/reproduction/readings.csv" in t and "results/reproduction/search.csv" in t
    assert "results/figures/reproduction_basin.pdf" in t and len(t) == 4 + 2 * 4
    t = R.workflow_targets(R.workflow_config({"neimark_sacker": True}))
    assert "results/reproduction/neimark_sacker.csv" in t and len(t) == 4 + 2 * 4 + 3 + 3
    assert "results/reproduction/resonance_1to2.csv" in t
    assert "results/reproduction/resonance_curves.csv" in t  # the 1:2 point from the curves
    assert "results/figures/reproduction_torus_analogue.png" in t  # the scan's torus, drawn


def test_tables_roundtrip(tmp_path):
    rows = _rows()
    path = tmp_path / "r.csv"
    R.write_csv(rows, path)
    back = R.read_csv(path)
    assert [r["claim"] for r in back] == list(R.CLAIM_ROWS)
    assert back[0]["verdict"] == "agree" and float(back[0]["value"]) == 0.93
    assert back[1]["value"] == ""
    sc = R.scores(rows)["s-1"]
    assert sc == {"agree": 1, "differ": 0, "not reproducible": len(R.CLAIM_ROWS) - 1,
                  "reproduced only by an inadmissible gait": 0}
    md = R.markdown(rows, {"s-1": 0.1})
    assert "| s-1 | ✔ |" in md and "## Every check" in md
    assert R.best_setups(rows) == [("s-1", 1, 0)]


def test_figures_draw(tmp_path):
    import xarray as xr

    with P.paper_style():
        P.save(P.fig_readings(_rows()), tmp_path / "r.png")
    assert (tmp_path / "r.png").stat().st_size > 1000
    th = np.linspace(-0.5, -0.3, 3)
    td = np.array([0.35, 0.4])
    b = xr.Dataset({"outcome": (("blocked_depth", "theta_dot", "theta"),
                                np.zeros((1, 2, 3), dtype=np.int8))},
                   coords={"theta": th, "theta_dot": td, "blocked_depth": [0.1]},
                   attrs={"gait_theta": -0.387, "gait_theta_dot": 0.371})
    maps = R.stability_maps([0.8, 0.9], [20.0, 25.0])
    with P.paper_style():
        P.save(P.fig_basin(b), tmp_path / "b.png")
        P.save(P.fig_friction(maps), tmp_path / "f.png")
        P.save(P.fig_contact(maps), tmp_path / "c.png", tmp_path / "c.pdf")
    assert (tmp_path / "c.pdf").stat().st_size > 1000
