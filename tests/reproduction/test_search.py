"""The search for the paper's model (dsac.reproduction.search), its scoring rule and table, the
presets (dsac.reproduction.presets: the preset's mapping of the paper's values, --preset on the
command line, preset: in a config, the preset's claims pinned with the numbers
docs/REPRODUCTION.md §7 prints) and the Neimark-Sacker scan (dsac.reproduction.neimark)."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest
import yaml

from dsac import reproduction as R
from dsac.analysis import preferred_p1
from dsac.cli import main
from dsac.reproduction import claims
from dsac.reproduction import neimark as NS
from dsac.reproduction import presets as PR
from dsac.reproduction import search as S

ROOT = Path(__file__).resolve().parents[2]
FIT = PR.PRESETS["paper_fit"]


# --------------------------------------------------------------------------------------------
# setups with the mass layout
# --------------------------------------------------------------------------------------------
def test_setup_applies_and_describes_the_mass_layout():
    su = R.Setup("m", leg_com=0.7, J_Bs=0.02, ls_mode="l_fixed")
    m = su.model(l_s=0.73, ls_mode="l_fixed")
    assert (m.params.leg_com, m.params.J_Bs) == (0.7, 0.02)
    assert m.params.l_s * m.params.L_s == pytest.approx(0.8 * 5 / 3)
    d = su.describe()
    assert (d["leg_com"], d["J_Bs"], d["ls_mode"]) == (0.7, 0.02, "l_fixed")
    assert su.ls_modes == ("l_fixed",) and R.Setup("b").ls_modes == R.LS_MODES
    with pytest.raises(ValueError, match="ls_mode"):
        R.Setup("x", ls_mode="both")
    # the layout moves the gait (the kernels follow leg_com): Table I's is at the joint
    assert preferred_p1(su.model(), wide=True).max_modulus == pytest.approx(0.94508, abs=1e-4)
    assert preferred_p1(R.Setup("n", leg_com=0.7).model(), wide=True).max_modulus == pytest.approx(
        0.95326, abs=1e-4)


# --------------------------------------------------------------------------------------------
# the search grid and the scoring rule
# --------------------------------------------------------------------------------------------
def test_search_grid():
    sus = S.search_setups()
    n = (len(S.SEARCH_LEG_COM) * len(S.SEARCH_J_BS) * len(S.SEARCH_OMEGA_SCALES)
         * len(S.SEARCH_RELEASES))
    assert len(sus) == n == 280
    assert len({s.name for s in sus}) == n and all(S.is_search(s.name) for s in sus)
    assert {s.reading.release for s in sus} == {"paper", "contact"}
    assert all(s.ls_mode is None for s in sus)  # both modes scored from one check


def _rows(name, verdicts, ls=None, pd=(25.0, 0.8), mode=None):
    su = R.Setup(name, leg_com=0.7, J_Bs=0.02, ls_mode=mode)
    out = []
    for rid in claims.CLAIM_ROWS:
        if mode is not None and rid.endswith("]") and f"[{mode}]" not in rid:
            continue
        ours = "period doubling at x" if rid in ("pd_omega", "pd_A") else "x"
        value = {"pd_omega": pd[0], "pd_A": pd[1]}.get(rid)
        if rid.startswith("ls_cascade"):
            value = (ls or {}).get(rid, 0)
        out.append(claims.row(su, rid, ours, verdicts.get(rid, "differ"), value))
    return out


def test_scoring_rule_agree_then_partial_then_doubling_error():
    rows = (_rows("search a", {"table1_p1": "agree", "pd_A": "agree"})
            + _rows("search b", {"table1_p1": "agree", "pd_A": "agree"},
                    ls={"ls_cascade[l_fixed]": 3})
            + _rows("search c", {"table1_p1": "agree", "pd_A": "agree"}, pd=(30.0, 0.8))
            + _rows("search d", {"table1_p1": "agree", "pd_A": "agree", "ls_pd[L_s_fixed]":
                                 "agree"})
            + _rows("not a search row", {"table1_p1": "agree"}))
    t = S.search_table(rows)
    assert len(t) == 8  # a row per scored setup: 4 grid points x 2 l_s modes
    top = [(r["setup"], r["ls_mode"]) for r in t[:3]]
    assert top == [("search d", "L_s_fixed"), ("search b", "l_fixed"), ("search a", "L_s_fixed")]
    assert [r["rank"] for r in t] == list(range(1, 9))
    assert t[0]["agree"] == 3 and t[0]["claims"] == 13 and t[1]["partial"] == 3
    c = next(r for r in t if r["setup"] == "search c")
    assert c["pd_error"] == pytest.approx(0.2) and c["rank"] > 4
    # a missing doubling is an infinite error; a setup with its own l_s mode is scored once
    one = S.search_table(_rows("search e", {}, pd=(math.nan, 0.8), mode="l_fixed"))
    assert len(one) == 1 and one[0]["ls_mode"] == "l_fixed" and math.isinf(one[0]["pd_error"])
    assert "| 1 | paper | 0.7 | 0.02 |" in S.search_markdown(t)


def test_search_table_reads_back_from_csv(tmp_path):
    rows = _rows("search a", {"pd_A": "agree"})
    R.write_csv(rows, tmp_path / "r.csv")
    back = S.search_table(R.read_csv(tmp_path / "r.csv"))
    assert [(r["ls_mode"], r["agree"]) for r in back] == [("L_s_fixed", 1), ("l_fixed", 1)]
    S.write_table(back, tmp_path / "s.csv")
    assert len((tmp_path / "s.csv").read_text().splitlines()) == 3


# --------------------------------------------------------------------------------------------
# presets: the mapping, the command line, the config
# --------------------------------------------------------------------------------------------
def test_unknown_preset_is_one_line():
    with pytest.raises(ValueError, match=r"^preset = 'nope': unknown preset; allowed: paper_fit$"):
        PR.get_preset("nope")


def test_preset_maps_the_paper_values():
    k = FIT.k
    p = FIT.params({})
    assert p.gamma == pytest.approx(0.03486 / k**2)
    assert (p.leg_com, p.J_Bs) == (FIT.setup.leg_com, FIT.setup.J_Bs)
    assert FIT.physical().g == pytest.approx(0.98 / k**2)
    m = FIT.model(omega=55.0, l_s=0.73)
    q = FIT.params({"gamma": 0.98 / (0.045 * 55.0**2), "l_s": 0.73})
    assert m.params.replace(gamma=q.gamma) == q and m.params.gamma == pytest.approx(q.gamma)
    if FIT.setup.ls_mode == "l_fixed":
        assert q.L_s == pytest.approx((4 / 3) / 0.73)
    assert FIT.params({"l_s": 0.73, "L_s": 2.0}).L_s == 2.0  # given L_s wins


def test_cli_preset_is_the_preset_model(capsys):
    assert main(["fixed-point", "--preset", "paper_fit", "--omega", "19", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    fp = preferred_p1(FIT.model(omega=19.0), wide=True)
    assert (out["theta"], out["tau"]) == pytest.approx((float(fp.z[0]), float(fp.z[2])), abs=1e-8)
    assert main(["continue", "--preset", "paper_fit", "--param", "omega", "--from", "15",
                 "--to", "30", "--steps", "10", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["request"]["preset"] == "paper_fit" and out["request"]["release"] == "contact"
    b = out["boundaries"][0]
    assert b["kind"] == "period_doubling" and b["value"] == pytest.approx(25.0, abs=0.01)
    assert main(["fixed-point", "--preset", "nope"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "invalid choice: 'nope'" in err and "paper_fit" in err


def test_config_preset_resolves_the_sweeps():
    from dsac.study import ConfigError, check_config, resolve_sweep
    from dsac.study.grid import base_model, cell_model

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["preset"] = "paper_fit"
    schema = ROOT / "workflow" / "schemas" / "config.schema.yaml"
    check_config(cfg, schema)
    sw = resolve_sweep(cfg, "ls_cases")
    m = cell_model(base_model(sw), {"l_s": 0.73}, sw.get("l_body"))
    assert m.params == FIT.model(l_s=0.73).params and m.reading == FIT.setup.reading
    sw = resolve_sweep(cfg, "omega_cases")
    m = cell_model(base_model(sw), {"omega": 55.0}, sw.get("l_body"))
    assert m.params.gamma == pytest.approx(FIT.model(omega=55.0).params.gamma, rel=1e-14)
    bad = copy.deepcopy(cfg)
    bad["preset"] = "nope"
    with pytest.raises(ConfigError, match="preset = 'nope': unknown preset; allowed: paper_fit"):
        check_config(bad, schema)
    bad = copy.deepcopy(cfg)
    bad["sweeps"]["pd_boundary"]["analysis"]["continuation"]["param"] = "gamma"
    with pytest.raises(ConfigError, match="pd_boundary.analysis.continuation.param = 'gamma'"):
        check_config(bad, schema)


def test_figure_captions_name_the_claims():
    cap = PR.figure_caption("paper_fit", "fig6_omega_55_60")
    assert "quasi-periodic" in cap and "not reproduced" in cap
    assert set(PR.FIGURE_CLAIMS) >= {"fig2_cycle", "fig4_bifurcation_omega", "fig9_ls_cases"}
    for ids in PR.FIGURE_CLAIMS.values():
        assert set(ids) <= set(claims.CLAIMS)


def test_figure_captions_are_clean_restructuredtext():
    """The report renders each caption: no docutils message (a bare |lambda| would be one)."""
    import io

    import docutils.core

    for fid in PR.FIGURE_CLAIMS:
        err = io.StringIO()
        docutils.core.publish_string(PR.figure_caption("paper_fit", fid), writer_name="null",
                                     settings_overrides={"warning_stream": err, "report_level": 1})
        assert err.getvalue() == "", (fid, err.getvalue())


# --------------------------------------------------------------------------------------------
# Neimark-Sacker
# --------------------------------------------------------------------------------------------
def test_scan_list_covers_every_parameter():
    scans = NS.ns_scans()
    assert {s["param"] for s in scans} == {"A", "omega", "l_s", "leg_com", "J_Bs"}
    assert all(s["param"] not in s["fixed"] for s in scans)


def test_neimark_sacker_of_p1_along_omega_with_the_mass_at_mid_leg():
    """leg_com = 0.5 (the independent probe: |lambda| 0.977 -> 1.005 between 15 and 20 rad/s): the
    complex pair of the first P1 branch leaves the unit circle at omega = 18.6 rad/s at 119.2 deg,
    next to the 1:3 resonance: its criticality is not determined; an orbit next to the unstable
    P1 just past it does not settle on a torus, the gait fails."""
    scan = {"param": "omega", "start": 10.0, "stop": 40.0, "ls_mode": "L_s_fixed",
            "fixed": {"A": 0.8, "l_s": 0.8, "leg_com": 0.5, "J_Bs": 0.0}}
    row = next(r for r in NS.run_scan(scan, n_steps=15) if r["orbit"] == "P1")
    assert row["branch"] == 0
    assert row["ns_direction"] == "loses_stability"
    assert row["ns_value"] == pytest.approx(18.62, abs=0.01)
    assert row["ns_angle_deg"] == pytest.approx(119.2, abs=0.1)
    assert row["criticality"].startswith("not determined") and "1:3" in row["criticality"]
    assert row["torus"].startswith("escapes")
    fp = preferred_p1(NS.family("omega", scan["fixed"])(15.0), wide=True)
    assert fp.max_modulus == pytest.approx(0.97704, abs=1e-4)  # the probe's 0.977


def test_paper_fit_claims_are_the_documented_ones():
    """The preset's claims with the numbers docs/REPRODUCTION.md §7 and its captions print."""
    rows = {r["claim"]: r for r in R.check_setup(FIT.setup)}
    assert len(rows) == 13  # one l_s mode
    declared = {c: v for c, v, _o in FIT.claims}
    assert {claims.claim_of(k): r["verdict"] for k, r in rows.items()} == declared
    assert sum(v == "agree" for v in declared.values()) == 7
    assert rows["pd_omega"]["value"] == pytest.approx(25.0, abs=0.005)
    assert rows["pd_A"]["value"] == pytest.approx(0.800, abs=5e-4)
    assert rows["ls_pd[L_s_fixed]"]["value"] == pytest.approx(0.800, abs=5e-4)
    assert rows["table1_p1"]["value"] == pytest.approx(0.9996, abs=1e-4)
    d = rows["table1_p1"]["data"]
    assert d["z"] == pytest.approx([-0.2575, 0.1301, 0.2316], abs=1e-4)
    assert d["climb"] == pytest.approx(0.4989, abs=1e-4)
    j = rows["climb_jump"]["data"]
    assert (j["climb_below"], j["climb_above"]) == pytest.approx((0.4986, 0.6952), abs=1e-4)
    assert j["relative_jump"] == pytest.approx(0.394, abs=1e-3)
    assert rows["qp_55"]["ours"] == rows["p10_60"]["ours"] == "no gait (blocked)"
    assert rows["feigenbaum"]["data"]["A_pd"] == pytest.approx([0.80004], abs=1e-4)


def test_make_paper_scores_every_search_setup_and_the_preset():
    """config/config.yaml turns the search, the scan and the preset figures on: the claim
    shards get every grid point (readings.csv: a row per claim of each), then the preset."""
    section = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["reproduction"]
    cfg = R.workflow_config(section)
    assert cfg["search"] and cfg["neimark_sacker"] and cfg["preset_figures"]
    names = [s.name for s in R.setups_from_config(section)]
    assert sum(S.is_search(n) for n in names) == 280 and names[-1] == "paper_fit"
    assert "results/reproduction/neimark_sacker.csv" in R.workflow_targets(cfg)
    assert not R.workflow_config(None)["search"]  # off by default (the CI config stays small)
