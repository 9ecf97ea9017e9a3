"""Exit codes and outputs that say failure: a failed orbit, classification, spectrum or fixed
point exits 1; a failed fixed point prints null / "-", not 0.0; the codes are documented in
``--help`` and the README.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from support import cli_capsys as _cli

ROOT = Path(__file__).resolve().parents[2]


def _json(capsys, *argv: str) -> tuple[int, dict]:
    import json

    code, out, _ = _cli(capsys, *argv, "--json")
    return code, json.loads(out)


def test_failed_orbit_exits_1_like_climb(capsys):
    """`dsac orbit` exited 0 on a failed orbit while `dsac climb` exited 1."""
    code, d = _json(capsys, "orbit", "--flight-limit", "1", "--maps", "3", "--transient", "0")
    assert code == 1 and d["status"] == "no_wall" and d["n_kept"] == 0
    assert d["climb_per_leap"] is None
    code, d = _json(capsys, "climb", "--flight-limit", "1", "--n", "3", "--transient", "0")
    assert code == 1 and d["status"] == "no_wall"
    code, d = _json(capsys, "orbit", "--maps", "3", "--transient", "0")
    assert code == 0 and d["status"] == "ok"


def test_failed_spectrum_exits_1(capsys):
    code, d = _json(capsys, "spectrum", "--flight-limit", "1", "--leaps", "2", "--transient",
                    "0", "--samples", "8")
    assert code == 1 and d["status"] == "no_wall" and d["freq"] == []


def test_failed_fixed_point_prints_null_not_zero(capsys):
    """A failed fixed-point prints null in JSON and "-" in text, never theta 0.0, theta_dot
    0.0; exit 1 (no start converges at A = 0.02: every leap is blocked)."""
    code, d = _json(capsys, "fixed-point", "--A", "0.02")
    assert code == 1 and d["status"] == "no_convergence"
    assert d["theta"] is None and d["theta_dot"] is None and d["tau"] is None
    assert d["orbit"] == [] and d["residual"] is None
    code, d = _json(capsys, "fixed-point", "--A", "0.02", "--guess=-0.39,0.37")
    assert code == 1 and d["status"] == "leap_failed" and d["leap_status"] == "blocked"
    assert d["theta"] is None and d["theta_dot"] is None
    code, out, _ = _cli(capsys, "fixed-point", "--A", "0.02")
    rows = dict(line.split(None, 1) for line in out.splitlines())
    assert code == 1 and rows["theta"] == "-" and rows["theta_dot"] == "-"
    assert rows["orbit"] == "-" and "0.0" not in (rows["theta"], rows["theta_dot"])


def test_ok_fixed_point_output_is_unchanged(gait, capsys):
    code, d = _json(capsys, "fixed-point")
    assert code == 0 and d["theta"] == pytest.approx(gait[0], abs=1e-6) and d["tau"] == 0.0
    assert d["leap_status"] == "ok" and len(d["orbit"]) == 1


def test_continue_without_a_fixed_point_at_from_exits_1(capsys):
    code, d = _json(capsys, "continue", "--param", "A", "--from", "0.02", "--to", "0.03",
                    "--steps", "1")
    assert code == 1 and d["points"][0]["status"] != "ok"
    assert all(p["theta"] is None for p in d["points"])


def test_exit_codes_are_documented_in_help_and_readme(capsys):
    from dsac.cli import COMMANDS, EXIT_CODES, build_parser

    assert len(COMMANDS) == 11
    # study: its own exit codes
    for argv in ([], ["leap"], ["orbit"], ["fixed-point"], ["spectrum"], ["curve"]):
        with pytest.raises(SystemExit) as e:
            build_parser().parse_args([*argv, "--help"])
        assert e.value.code == 0
        out = capsys.readouterr().out
        assert EXIT_CODES in out, argv
    readme = (ROOT / "README.md").read_text()
    for row in ("| 0 | the computation succeeded", "| 1 | the computation failed physically or "
                "numerically", "| 2 | usage error"):
        assert row in readme
