"""Plain helpers shared by test files of several parts (fixtures live in conftest.py).

* Snakemake: ``smk_env`` / ``smk_cmd`` / ``write_config`` / ``smk`` / ``run_smk`` /
  ``assert_ok``, the small configs ``SMALL``, ``SLOW``, ``KILL_CONFIG``.
* Processes: ``children`` / ``descendants`` / ``running`` / ``cmdline`` (from /proc),
  ``default_signals`` and ``start_job`` (a Snakemake job started in its own session).
* Configs: ``base_config`` (``.test``'s), ``patched``, ``config_error`` / ``one_line``;
  ``sweep_config`` / ``sweep_config_error`` / ``only_line`` / ``run_sweep`` (one sweep);
  ``resolved``, ``tiny_config`` / ``checked``, ``same_bytes``.
* The CLI in process: ``cli`` and ``run_cli`` (redirected streams), ``cli_capsys`` (capsys).
* Faults injected: ``count`` adds to the terminal summary's reliability tally (a module that
  counts uses conftest's ``reliability_tally`` fixture).
* The report in headless chromium: ``chromium``, ``browse``.
"""

from __future__ import annotations

import collections
import contextlib
import copy
import html as html_lib
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
#: the terminal summary's section of faults injected and bad inputs tried (conftest's leap_tally)
RELIABILITY = "reliability: faults injected and bad inputs tried"
#: faults injected and bad inputs tried, by kind: conftest's ``reliability_tally`` binds it to
#: the terminal summary's counter (notes in parentheses)
TALLY: collections.Counter = collections.Counter()


def count(kind: str, n: int = 1) -> None:
    TALLY[f"({kind})"] += n


def smk_env(pythonpath: bool = True) -> dict:
    """The environment of a Snakemake or ``dsac`` child: this venv's bin first on PATH and,
    with ``pythonpath``, the repository first on PYTHONPATH."""
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    if pythonpath:
        paths = [str(ROOT), env.get("PYTHONPATH", "")]
        env["PYTHONPATH"] = os.pathsep.join(paths).rstrip(os.pathsep)
    return env


def smk_cmd(workdir: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "workflow" / "Snakefile"),
            "--directory", str(workdir), "--profile", str(ROOT / "profiles" / "local"), *args]


def write_config(workdir: Path, cfg: dict) -> Path:
    (workdir / "config").mkdir(parents=True, exist_ok=True)
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return workdir





def smk(wd: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(smk_cmd(wd, *args), cwd=wd, env=smk_env(), capture_output=True,
                          text=True, timeout=timeout)


def assert_ok(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


#: two shards of a few cells each (seconds)
SMALL = {
    "sweeps": {"small": {"grid": {"A": {"values": [0.7, 0.9]}, "omega": {"values": [20.0, 40.0]}},
                         "analysis": {"classify": {"n_transient": 40, "n_keep": 20}},
                         "shards": 2}},
    "figures": {},
    "animation": {"enabled": False},
}


def cli(argv: list[str]) -> tuple[int, str, str]:
    import io

    from dsac.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


ANIM = ["animate", "--transient", "0"]





def one_line(msg: str) -> str:
    assert msg and "\n" not in msg.strip(), repr(msg)
    assert "Traceback" not in msg
    return msg.strip()


def base_config() -> dict:
    return yaml.safe_load(TEST_CONFIG.read_text())


def config_error(cfg: dict, figures) -> str:
    from dsac import study as S

    with pytest.raises(S.ConfigError) as e:
        S.check_config(cfg, SCHEMA, figures)
    return one_line(str(e.value))


def patched(patch) -> dict:
    cfg = base_config()
    patch(cfg)
    return cfg





def resolved(sweep: dict, name: str = "h") -> dict:
    from dsac import study as S

    cfg = S.check_config({"sweeps": {name: copy.deepcopy(sweep)}}, SCHEMA)
    return S.resolve_sweep(cfg, name)


def run_smk(wd: Path, *args: str, timeout: float = 180,
            pythonpath: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(smk_cmd(wd, *args), cwd=wd, env=smk_env(pythonpath),
                          capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def same_bytes(a, b, label: str) -> None:
    assert sorted(a.data_vars) == sorted(b.data_vars), label
    for v in list(a.data_vars) + list(a.coords):
        assert a[v].dtype == b[v].dtype, (label, v)
        assert a[v].values.tobytes() == b[v].values.tobytes(), (label, v)


#: six slow-enough shards (about 1.5 s of work each on one core)
KILL_CONFIG = {
    "sweeps": {"slow": {"grid": {"A": {"start": 0.6, "stop": 1.1, "num": 6},
                                 "omega": {"start": 15.0, "stop": 60.0, "num": 60}},
                        "analysis": {"classify": {"n_transient": 300, "n_keep": 200}},
                        "shards": 6}},
    "figures": {},
    "animation": {"enabled": False},
}


TARGET = "results/sweeps/slow.nc"





def children(pid: int) -> list[int]:
    out: list[int] = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):
            out += [int(c) for c in (task / "children").read_text().split()]
    return out


def descendants(pid: int) -> list[int]:
    todo, seen = [pid], []
    while todo:
        for c in children(todo.pop()):
            seen.append(c)
            todo.append(c)
    return seen


def running(pid: int) -> bool:
    """The process exists and is not a zombie (a container's init may not reap orphans)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


#: one shard that runs for minutes (cells cost ~5 ms; 30 x 2000 of them)
SLOW = {
    "sweeps": {"slow": {"grid": {"A": {"start": 0.6, "stop": 1.1, "num": 30},
                                 "omega": {"start": 15.0, "stop": 60.0, "num": 2000}},
                        "analysis": {"classify": {"n_transient": 300, "n_keep": 200}}}},
    "figures": {},
    "animation": {"enabled": False},
}


def default_signals() -> None:
    """Run in a test's child before exec: the signals a test sends get their default
    disposition there (a suite run under nohup, or in a shell's background, passes SIGHUP or
    SIGINT on ignored, and an ignored signal stays ignored across exec)."""
    for sig in (signal.SIGHUP, signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)


def start_job(wd: Path, script: str, target: str, timeout: float = 120):
    """Start snakemake on ``target`` in its own session; return (proc, pid of the job
    running ``script``) once the job has written its first log line."""
    proc = subprocess.Popen(smk_cmd(wd, "--cores", "1", target), cwd=wd, env=smk_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, preexec_fn=default_signals)
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        jobs = [p for p in descendants(proc.pid) if script in cmdline(p)]
        logs = list((wd / "results" / "logs").rglob("*.log")) if (wd / "results").is_dir() else []
        if jobs and any(f.stat().st_size for f in logs):
            return proc, jobs[0]
        assert proc.poll() is None, "snakemake ended before the job started"
        time.sleep(0.1)
    raise AssertionError("the job did not start")





def tiny_config(shards: int = 2) -> dict:
    return {
        "sweeps": {
            "m": {
                "grid": {"A": {"values": [0.7, 0.8, 0.9, 1.1]}, "omega": {"values": [20.0, 40.0]}},
                "analysis": {"classify": {"n_transient": 60, "n_keep": 40},
                             "orbit": {"n_maps": 8, "n_transient": 40},
                             "climb": {"n": 10, "n_transient": 20}},
                "shards": shards,
            },
            "line": {
                "grid": {"omega": {"start": 20.0, "stop": 30.0, "num": 3}},
                "fixed": {"A": 0.8},
                "analysis": {"trajectory": {"n_leaps": 1, "n_transient": 20, "dt": 0.05}},
            },
        }
    }


def checked(cfg: dict) -> dict:
    from dsac import study as S

    return S.check_config(cfg, SCHEMA)





def cli_capsys(capsys, *argv: str) -> tuple[int, str, str]:
    from dsac.cli import main

    capsys.readouterr()
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def only_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def sweep_config(sweep: dict, name: str = "s") -> dict:
    return {"sweeps": {name: copy.deepcopy(sweep)}}


def sweep_config_error(config: dict) -> str:
    from dsac import study as S

    with pytest.raises(S.ConfigError) as e:
        S.check_config(config, SCHEMA)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


def run_sweep(sweep: dict) -> tuple:
    from dsac import study as S

    cfg = S.check_config(sweep_config(sweep), SCHEMA)
    sw = S.resolve_sweep(cfg, "s")
    lines: list[str] = []
    return S.run_shard(sw, 0, 1, log=lines.append), lines





def run_cli(argv: list[str]) -> tuple[int, str, str]:
    from dsac.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:  # --help / --version only
            code = e.code if isinstance(e.code, int) else 0
    return code, out.getvalue(), err.getvalue()





def tiny_ds():
    import numpy as np
    import xarray as xr

    return xr.Dataset({"v": ("x", np.arange(3.0), {"units": "1"})})





def chromium() -> str:
    """Debian's chromium (ci/browser/install.sh, run by make test); on CI its absence is a
    failure, elsewhere a skip that says what to install."""
    path = shutil.which("chromium")
    if path is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is missing: ci/browser/install.sh should have installed it")
        pytest.skip("needs chromium (ci/browser/install.sh, or apt-get install chromium)")
    return path


def browse(report: Path, tmp_path: Path, first_figure: str) -> tuple[dict, Path]:
    """Open a copy of the report in headless chromium with tests/report_drive.js appended;
    return the text each step saw and a screenshot of the last (the figure view)."""
    drive = (ROOT / "tests" / "report_drive.js").read_text()
    drive = drive.replace("FIRST_FIGURE", json.dumps(first_figure))
    page = report.read_text(encoding="utf-8")
    cut = page.rfind("</body>")
    driven = tmp_path / "driven.html"
    driven.write_text(page[:cut] + "<script>" + drive + "</script>" + page[cut:], encoding="utf-8")
    # each run its own profile: a second chromium on a profile still closing waits for it
    args = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
            "--no-first-run", "--no-default-browser-check", "--disable-extensions",
            "--disable-background-networking", "--virtual-time-budget=20000",
            "--window-size=1280,900"]
    dom = subprocess.run([*args, f"--user-data-dir={tmp_path / 'profile-dom'}", "--dump-dom",
                          driven.as_uri()], capture_output=True, text=True, timeout=300,
                         check=True).stdout
    shot = tmp_path / "shot.png"
    subprocess.run([*args, f"--user-data-dir={tmp_path / 'profile-shot'}", f"--screenshot={shot}",
                    driven.as_uri()], capture_output=True, timeout=300, check=True)
    steps = {k: html_lib.unescape(v) for k, v in re.findall(r'data-(\w+)="([^"]*)"', dom)}
    return steps, shot


def assert_rendered(steps: dict, shot: Path) -> None:
    """The figure view of :func:`browse` shows an image larger than 300 px a side and its
    screenshot is not blank: many colours (text, the figure's colours, antialiasing), mostly
    not white."""
    from PIL import Image

    width, height = map(int, steps["image"].split("x"))
    assert width > 300 and height > 300, steps["image"]
    with Image.open(shot) as im:
        rgb = im.convert("RGB")
        colours = rgb.getcolors(maxcolors=1 << 20) or []
        white = sum(n for n, c in colours if c == (255, 255, 255))
    assert len(colours) > 200, len(colours)
    assert white < 0.8 * rgb.width * rgb.height


def difference_step_changes(curve) -> tuple[float, float]:
    """How much dH/dv of the PD augmented system in (A, omega), at the middle point of
    ``curve``, changes when the difference step DSAC_H is halved and when it is doubled,
    relative to its largest entry (docs/CURVES.md, "Derivatives")."""
    import numpy as np

    from dsac import Model
    from dsac.analysis.curves import _Aug
    from dsac.analysis.dsac_curves import DSAC_H, DsacFamily

    i = len(curve) // 2
    scale = np.array([1.0, 1.0, 0.8, 65.0])
    fam = DsacFamily(Model(), ("A", "omega"))
    v = np.concatenate([curve.z[i], curve.values[i]]) / scale
    Ds = []
    for h in (DSAC_H / 2, DSAC_H, 2 * DSAC_H):
        aug = _Aug(fam, "pd", 1, 2, scale, h)
        H, jac, xk = aug.eval(v)
        Ds.append(aug.derivative(v, jac, H[2], xk))
    size = np.max(np.abs(Ds[1]))
    return (float(np.max(np.abs(Ds[0] - Ds[1])) / size),
            float(np.max(np.abs(Ds[2] - Ds[1])) / size))
