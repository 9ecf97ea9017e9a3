"""A software fault inside a sweep cell is a failure, not a result.

Reproduces: an emptied kernel cache file makes every cell's analysis raise (``EOFError: Ran out
of input``); recorded as a result, each cell would be status ``analysis_error`` with NaN values,
the study would say "done" with exit 0, and a rerun would keep the broken dataset. Here the
fault is injected by replacing a library function the cell calls with one that raises:

* by default (``on_cell_error: fail``) :func:`dsac.study.run_shard` raises
  :class:`dsac.study.CellFault`, one line naming the cell, the analysis and the exception;
* ``on_cell_error: record`` (explicit) gives those cells status ``exception`` and fill values,
  and the shard and merged files say how many cells raised and why (``cell_faults``,
  ``cell_fault_reasons``);
* the library's ``classify`` raises on a bug instead of calling it the regime "failed";
* end to end, ``dsac study`` on a 2 x 2 grid with a fault injected into its jobs (a
  ``sitecustomize`` on ``PYTHONPATH``) exits 1, writes no shard and no merged file, and, once
  the fault is gone, the rerun computes them (nothing is "up to date").
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dsac import io as dio
from dsac import study as S

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def _sweep(on_cell_error: str | None = None, shards: int = 1) -> dict:
    sw = {"grid": {"A": {"values": [0.7, 0.8]}, "omega": {"values": [20.0, 40.0]}},
          "analysis": {"climb": {"n": 3, "n_transient": 3}}, "shards": shards}
    if on_cell_error is not None:
        sw["on_cell_error"] = on_cell_error
    cfg = S.check_config({"sweeps": {"m": sw}, "figures": {}, "animation": {"enabled": False}},
                         SCHEMA)
    return S.resolve_sweep(cfg, "m")


def _eof_at(a: float):
    """A ``climb_rate`` that raises the fault's EOFError at A = ``a``, else the real one."""
    from dsac.study import cells

    real = cells.climb.climb_rate

    def climb_rate(model, *args, **kw):
        if abs(model.params.A - a) < 1e-12:
            raise EOFError("Ran out of input")
        return real(model, *args, **kw)

    return climb_rate


def test_the_default_is_fail_in_the_schema_and_the_resolved_sweep():
    assert _sweep()["on_cell_error"] == "fail"
    assert S.ON_CELL_ERROR == ("fail", "record")
    with pytest.raises(S.ConfigError, match=r"on_cell_error.*'fail', 'record'|fail.*record"):
        _sweep("ignore")
    # a different mode is a different sweep: its shards are not merged into the other's
    assert S.sweep_fingerprint(_sweep("record")) != S.sweep_fingerprint(_sweep("fail"))
    with pytest.raises(ValueError, match=r"^on_cell_error = 'skip'; allowed: fail, record$"):
        S.run_shard({**_sweep(), "on_cell_error": "skip"}, 0, 1)


def test_an_exception_in_a_cell_fails_the_shard_with_one_line(monkeypatch):
    from dsac.study import cells

    monkeypatch.setattr(cells.climb, "climb_rate", _eof_at(0.8))
    lines: list[str] = []
    with pytest.raises(S.CellFault) as e:
        S.run_shard(_sweep(), 0, 1, log=lines.append)
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("cell A = 0.8, omega = 20: climb: EOFError: Ran out of input (at ")
    assert msg.endswith("; the shard is not written (on_cell_error: fail)")
    assert e.value.cell == {"A": 0.8, "omega": 20.0}
    assert e.value.reason == "climb: EOFError: Ran out of input"
    assert isinstance(e.value.__cause__, EOFError)
    assert not any("analysis_error" in ln for ln in lines)


def test_a_model_that_cannot_be_built_is_a_fault_too(monkeypatch):
    from dsac.study import shard

    def cell_model(base, cell, l_body=None):
        raise ZeroDivisionError("synthetic")

    monkeypatch.setattr(shard, "cell_model", cell_model)
    with pytest.raises(S.CellFault, match=r"^cell A = 0\.7, omega = 20: parameters: "
                                          r"ZeroDivisionError: synthetic \(at "):
        S.run_shard(_sweep(), 0, 1)


def test_recorded_faults_are_a_status_and_the_merged_file_says_how_many_and_why(
        monkeypatch, tmp_path):
    from dsac.study import cells

    monkeypatch.setattr(cells.climb, "climb_rate", _eof_at(0.8))
    sw = _sweep("record", shards=2)
    lines: list[str] = []
    paths = [dio.write_dataset(S.run_shard(sw, i, log=lines.append), tmp_path / f"shard~{i}.nc")
             for i in range(2)]
    one = dio.read_dataset(paths[1])
    assert one.attrs["cell_faults"] == 2 and one.attrs["cells_failed"] == 2
    assert json.loads(one.attrs["cell_fault_reasons"]) == {
        "climb: EOFError: Ran out of input": 2}
    assert dio.read_dataset(paths[0]).attrs["cell_faults"] == 0
    merged = S.merge_shards(paths, sw)
    exc = S.CELL_STATUSES.index("exception")
    assert merged.status.values.tolist() == [[0, 0], [exc, exc]]
    assert np.isnan(merged.climb_per_leap.values[1]).all()
    assert np.isfinite(merged.climb_per_leap.values[0]).all()
    assert merged.attrs["cell_faults"] == 2
    assert merged.attrs["cell_fault_reasons"] == "climb: EOFError: Ran out of input (2 cells)"
    assert merged.status.attrs["flag_meanings"].split()[exc] == "exception"
    assert sum("EOFError" in ln for ln in lines) == 2
    # the merged file keeps them where a user reads them
    out = dio.write_dataset(merged, tmp_path / "m.nc")
    ds = dio.open_results(out)
    assert ds.attrs["cell_faults"] == 2 and set(ds.status_name.values[1]) == {"exception"}
    # under fail, nothing records them: the shard fails
    with pytest.raises(S.CellFault):
        S.run_shard(_sweep("fail", shards=2), 1)


def test_dsac_study_prints_the_recorded_faults(monkeypatch, tmp_path, capsys):
    """The study's summary says how many cells raised and why (Snakemake replaced by one that
    has nothing to do: the merged file is already there)."""

    from dsac.cli import main
    from dsac.cli import study as cli_study
    from dsac.study import cells

    monkeypatch.setattr(cells.climb, "climb_rate", _eof_at(0.8))
    sw = _sweep("record", shards=1)
    out = tmp_path / "run"
    study = tmp_path / "s.yaml"
    study.write_text("sweeps:\n  m:\n    grid:\n      A: {values: [0.7, 0.8]}\n"
                     "      omega: {values: [20.0, 40.0]}\n    analysis:\n"
                     "      climb: {n: 3, n_transient: 3}\n    on_cell_error: record\n"
                     "figures: {}\n")
    monkeypatch.setattr(cli_study, "_run", lambda cmd, cwd, *k: 0)
    monkeypatch.setattr(cli_study, "summary", lambda out, cfg: {"folder": str(out), "datasets": [],
                                                                 "figures": [], "stale": []})
    assert main(["study", str(study), "--out", str(out)]) == 0  # the folder becomes a study's
    monkeypatch.undo()
    monkeypatch.setattr(cells.climb, "climb_rate", _eof_at(0.8))
    dio.write_dataset(S.merge_shards([dio.write_dataset(S.run_shard(sw, 0), tmp_path / "s.nc")],
                                     sw), out / "results" / "sweeps" / "m.nc")
    monkeypatch.setattr(cli_study, "_run", lambda cmd, cwd, *k: 0)  # Snakemake: nothing to do
    capsys.readouterr()
    assert main(["study", str(study), "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("dsac study: done in ")
    assert lines[1:] == ["  results/sweeps/m.nc: A 2 x omega 2",
                         "    2 cells raised an exception (status exception, fill values): "
                         "climb: EOFError: Ran out of input (2 cells)"]


def test_fault_text_lists_the_most_common_reasons_first():
    from dsac.study.merge import fault_text

    assert fault_text({}) == "none"
    assert fault_text({"b: E": 1, "a: E": 3}) == "a: E (3 cells); b: E (1 cell)"
    text = fault_text({f"r{i}": 1 for i in range(25)}, most=20)
    assert text.endswith("; and 5 more reasons") and text.count("(1 cell)") == 20


def test_classify_raises_on_a_bug_instead_of_calling_it_failed(monkeypatch):
    from dsac import Model
    from dsac.analysis import classification, classify

    def broken(*a, **k):
        raise RuntimeError("a bug in the search")

    monkeypatch.setattr(classification, "first_orbit", broken)
    with pytest.raises(RuntimeError, match="a bug in the search"):
        classify(Model())


def test_a_signal_inside_a_cell_is_not_recorded_as_a_fault(monkeypatch):
    """A SystemError that wraps a job's Stopped (a signal inside a compiled call): the job
    stops, even under on_cell_error: record."""
    from dsac.study import cells
    from dsac.study.jobs import Stopped

    def climb_rate(model, *args, **kw):
        try:
            raise Stopped(15)
        except Stopped as stop:
            raise SystemError("numba wrapped it") from stop

    monkeypatch.setattr(cells.climb, "climb_rate", climb_rate)
    with pytest.raises(SystemError):
        S.run_shard(_sweep("record"), 0, 1)


# ============================================================================================
# end to end: dsac study with a fault in its jobs
# ============================================================================================
#: loaded by every Python process of the study (PYTHONPATH): with DSAC_TEST_FAULT set, the
#: climb analysis of every cell raises the reproduced fault's EOFError
SITECUSTOMIZE = '''
import os
if os.environ.get("DSAC_TEST_FAULT"):
    import dsac.study.cells.climb as _cells

    def _fault(*args, **kw):
        raise EOFError("Ran out of input")

    _cells.climb_rate = _fault
'''

STUDY = """sweeps:
  m:
    grid:
      A: {values: [0.7, 0.8]}
      omega: {values: [20.0, 40.0]}
    analysis:
      climb: {n: 3, n_transient: 3}
    shards: 2
figures: {}
"""


@pytest.mark.slow
def test_dsac_study_with_a_faulting_cell_exits_1_and_a_rerun_recomputes(tmp_path):
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(SITECUSTOMIZE)
    study = tmp_path / "s.yaml"
    study.write_text(STUDY)
    out = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(hook), str(ROOT)]),
           "DSAC_TEST_FAULT": "1"}
    cmd = [sys.executable, "-m", "dsac", "study", str(study), "--out", str(out), "--cores", "2"]
    bad = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert bad.returncode == 1, bad.stderr[-3000:]
    assert "done" not in bad.stdout
    said = sorted(ln for ln in bad.stderr.splitlines() if ln.startswith("dsac study: sweep_shard"))
    assert len(said) == 2 and all(": climb: EOFError: Ran out of input (at " in ln for ln in said)
    assert [ln.split(",")[0] for ln in said] == ["dsac study: sweep_shard: error: cell A = 0.7",
                                                "dsac study: sweep_shard: error: cell A = 0.8"]
    sweeps = out / "results" / "sweeps"
    assert not (sweeps / "m.nc").exists() and not list(sweeps.glob("m/shard~*.nc"))
    for i in range(2):
        log = (out / "results" / "logs" / "sweep_shard" / "m" / f"shard~{i}.log").read_text()
        errors = [ln for ln in log.splitlines() if "error" in ln]
        assert len(errors) == 1 and "Traceback" not in log, log
        assert errors[0].startswith("sweep_shard: error: cell A = 0.")
        assert ": climb: EOFError: Ran out of input (at " in errors[0]
    env.pop("DSAC_TEST_FAULT")  # the cache repaired: the rerun computes what failed
    good = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert good.returncode == 0, good.stderr[-3000:]
    assert good.stdout.startswith("dsac study: done in ")
    ds = dio.open_results(sweeps / "m.nc")
    assert (ds.status.values == 0).all() and np.isfinite(ds.climb_per_leap.values).all()
    assert "cell_faults" not in ds.attrs
    # asked for explicitly: the faults are recorded, and the summary says so
    study.write_text(STUDY.replace("    shards: 2\n", "    shards: 2\n    on_cell_error: record\n"))
    env["DSAC_TEST_FAULT"] = "1"
    rec = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert rec.returncode == 0, rec.stderr[-3000:]
    assert ("    4 cells raised an exception (status exception, fill values): climb: EOFError: "
            "Ran out of input (4 cells)") in rec.stdout.splitlines(), rec.stdout
    ds = dio.open_results(sweeps / "m.nc")
    assert (ds.status_name.values == "exception").all() and ds.attrs["cell_faults"] == 4
