"""The ``dsac curve`` command: bad input is one line on stderr and exit 2 before any work; a
short ``--json`` run prints Curve.to_dict() (NaN as null) with the request; the text table."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from dsac.analysis.dsac_curves import CURVE_PARAMS
from dsac.cli import main
from dsac.cli.curve import CURVE_PARAM_NAMES

BASE = ["curve", "--kind", "pd", "--params", "A,omega", "--from", "A=0.8,omega=65"]


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else 2
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("argv, names", [
    (["curve", "--kind", "hopf", "--params", "A,omega", "--from", "A=0.8,omega=65"], "--kind"),
    (["curve", "--kind", "pd", "--params", "A,wind", "--from", "A=0.8,omega=65"], "--params"),
    (["curve", "--kind", "pd", "--params", "gamma,omega", "--from", "gamma=0.03,omega=65"],
     "--params"),
    (["curve", "--kind", "pd", "--params", "A,omega", "--from", "A=0.8"], "--from"),
    (["curve", "--kind", "pd", "--params", "A,omega", "--from", "A=4,omega=65"], "--from A"),
    (["curve", "--kind", "pd", "--params", "A,omega", "--from", "A=x,omega=65"], "--from"),
    ([*BASE, "--bounds", "A=0.9:1.0"], "--bounds"),
    ([*BASE, "--bounds", "A=0.9"], "--bounds"),
    ([*BASE, "--step", "-1"], "--step"),
    ([*BASE, "--tol", "nan"], "--tol"),
    ([*BASE, "--max-points", "1"], "--max-points"),
    ([*BASE, "--direction", "up"], "--direction"),
    ([*BASE, "--period", "0"], "--period"),
    ([*BASE, "--preset", "paper_fit"], "--preset"),
])
def test_bad_input_is_one_line_and_exit_2(argv, names):
    code, out, err = _run(argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert names in err


def test_json_run_has_the_curve_fields():
    code, out, err = _run([*BASE, "--max-points", "4", "--json"])
    assert code == 0, err
    d = json.loads(out)
    for key in ("kind", "period", "params", "units", "values", "z", "multipliers", "ns_angle",
                "climb", "point_flags", "admissible", "status", "status_first", "special",
                "request"):
        assert key in d
    assert d["kind"] == "pd" and d["params"] == ["A", "omega"] and d["status"] == "max_points"
    assert d["units"] == ["rad", "rad s-1"] and len(d["values"]) == 4
    assert d["values"][0][1] == 65.0 and 0.79 < d["values"][0][0] < 0.81
    assert d["ns_angle"] == [None] * 4  # NaN off an NS curve, spelled null
    for mult in d["multipliers"]:  # [re, im] pairs; one of them is -1
        assert min(abs(re + 1) + abs(im) for re, im in mult) < 1e-8
    assert d["request"]["command"] == "curve"


def test_text_table():
    code, out, _err = _run([*BASE, "--max-points", "3"])
    assert code == 0
    lines = out.splitlines()
    assert lines[0].startswith("# pd curve of period 1 in (A, omega): 3 points")
    rows = [ln.split("\t") for ln in lines if not ln.startswith("#")]
    assert len(rows) == 3 and float(rows[0][2]) == 65.0


def test_the_cli_names_the_librarys_parameters():
    assert CURVE_PARAM_NAMES == tuple(CURVE_PARAMS)
