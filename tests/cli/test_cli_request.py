"""``--json``'s ``request.physical`` echoes the model the command ran, not Table I's SI set."""

from __future__ import annotations

import json

import pytest
from conftest import GAIT_4

from dsac.cli import main
from dsac.params import Params, Physical

_Z = (f"--theta={GAIT_4[0]}", "--theta-dot", str(GAIT_4[1]))


def _request(capsys, *argv) -> dict:
    assert main(["leap", *_Z, *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)["request"]


def _nondim(phys: dict, A: float) -> Params:
    return Physical(**phys).to_params(A)


def test_physical_block_carries_the_mass_layout_given(capsys):
    req = _request(capsys, "--omega", "47", "--leg-com", "0.55", "--J-Bs", "0.02")
    phys, par = req["physical"], req["params"]
    assert par["leg_com"] == 0.55 and par["J_Bs"] == 0.02
    assert phys["leg_com"] == 0.55
    mass = phys["M"] + phys["m"]
    assert phys["J_B"] == pytest.approx(0.02 * phys["L"] ** 2 * mass, rel=1e-12)
    assert phys["J_B"] > 0 and phys["omega"] == 47.0
    # the SI set maps back to the parameters the model ran with
    back = _nondim(phys, par["A"])
    for k in ("l_s", "m_s", "L_s", "J_Ls", "leg_com", "J_Bs", "gamma"):
        assert getattr(back, k) == pytest.approx(par[k], rel=1e-12), k


def test_physical_block_follows_lengths_and_masses(capsys):
    """--l-s, --m-s, --L-s and --J-Ls change l, m and M, L, J_L of the echoed set (g, d_wall,
    omega and the total mass stay footnote 1's)."""
    req = _request(capsys, "--omega", "30", "--l-s", "0.7", "--m-s", "0.6", "--L-s", "2",
                   "--J-Ls", "0.004")
    phys = req["physical"]
    assert phys["L"] == pytest.approx(2 * 0.045, rel=1e-15)
    assert phys["l"] == pytest.approx(0.7 * 2 * 0.045, rel=1e-15)
    assert phys["m"] == pytest.approx(0.6, rel=1e-15) and phys["M"] == pytest.approx(0.4)
    assert phys["J_L"] == pytest.approx(0.004 * (2 * 0.045) ** 2 * 1.0, rel=1e-12)
    assert (phys["g"], phys["d_wall"], phys["omega"]) == (0.98, 0.045, 30.0)


def test_physical_block_under_a_preset(capsys):
    """Under --preset paper_fit the echoed set carries the preset's mass layout and the g that
    maps the paper's omega; --leg-com given wins over the preset's."""
    req = _request(capsys, "--preset", "paper_fit", "--omega", "25", "--leg-com", "0.55")
    phys, par = req["physical"], req["params"]
    assert phys["leg_com"] == 0.55 == par["leg_com"]
    assert par["J_Bs"] == 0.1
    assert phys["J_B"] == pytest.approx(0.1 * phys["L"] ** 2 * (phys["M"] + phys["m"]))
    assert _nondim(phys, par["A"]).gamma == pytest.approx(par["gamma"], rel=1e-12)


def test_no_omega_no_physical_block(capsys):
    assert _request(capsys, "--leg-com", "0.55")["physical"] is None
