"""The key-numbers page of the workflow's report (``results/report/key_numbers.rst``, included
at the top of ``workflow/report/workflow.rst``, so ``results/report.html`` opens with it).

:func:`key_numbers_rst` renders it from the reproduction study's claim rows (the JSON of rule
``reproduction_claims``: one source for every number, the same as ``readings.csv``): the Table I
gait of the configured model reading (θ, θ′, \\|λ\\|, climb per leap), where it first doubles
along ω, A and l_s, how many of the paper's claims agree / differ / cannot be tested, the
claims one by one, links to the data files, and the dsac version and commit. Pure text in,
text out; rule ``key_numbers`` (workflow/rules/report.smk) reads and writes the files.
"""

from __future__ import annotations

import math
import re
import subprocess
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..reproduction import VERDICTS, scores

#: the doubling claims of the key-numbers table: claim row id, what is varied, its unit
DOUBLINGS = (("pd_omega", "omega", "rad/s"), ("pd_A", "A", "rad"),
             ("ls_pd[L_s_fixed]", "l_s", ""), ("ls_pd[l_fixed]", "l_s", ""))
#: what each kind of data file holds (by file name), for the data table
DATA_FILES = {
    "readings.csv": "every claim under every model reading and scale (one row per claim)",
    "readings.md": "the same as a Markdown table",
    "basin.nc": "basin of attraction of the Table I gait",
    "maps.nc": "friction demand and release-rule maps over Fig. 3's plane",
}


def _g(v: Any, digits: int = 6) -> str:
    """A number as the page shows it (``-`` for none / NaN); minus signs as typed."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{float(v):.{digits}g}"


class Markup(str):
    """Cell text that is reStructuredText already (a link): not escaped."""


def _cell(text: Any) -> str:
    """Table cell text: one line, no stray rst markup (unless it is :class:`Markup`)."""
    if isinstance(text, Markup):
        return str(text)
    s = " ".join(str(text).split())
    return s.replace("|", "\\|").replace("*", "\\*").replace("`", "'") or "-"


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]], widths: str) -> list[str]:
    if not rows:  # a list-table needs a body
        return ["", "(none)", ""]
    out = ["", ".. list-table::", "   :header-rows: 1", f"   :widths: {widths}", ""]
    for row in [header, *rows]:
        out.append(f"   * - {_cell(row[0])}")
        out += [f"     - {_cell(c)}" for c in row[1:]]
    return out + [""]


def _gait(row: dict | None) -> list[list[str]]:
    if row is None:
        return [["Table I gait", "- (no claim row)", "-", "-"]]
    d = row.get("data") or {}
    z, moduli = d.get("z") or [], d.get("moduli") or []
    mult = d.get("multipliers") or []
    mtext = ", ".join(f"{re:.4f}{im:+.4f}i" for re, im in mult)
    stable = "stable" if d.get("stable") else "unstable"
    return [
        ["Table I gait (θ, θ′) at release",
         f"θ = {_g(z[0])} rad, θ′ = {_g(z[1])}" if len(z) >= 2 else "- (no period-1 point)",
         row.get("paper", "-"), row["verdict"]],
        ["its largest multiplier modulus |λ|",
         f"{_g(max(moduli))} ({stable}; multipliers {mtext})" if moduli else "-", "< 1",
         row["verdict"]],
        ["its climb per leap", f"{_g(d.get('climb'))} d_wall", "climbing (> 0)", row["verdict"]],
    ]


def _doubling(row: dict | None, param: str, unit: str) -> list[str]:
    if row is None:
        return [f"first period doubling along {param}", "- (no claim row)", "-", "-"]
    d = row.get("data") or {}
    if row["claim"].startswith("ls_pd"):
        found = [f"{kind.replace('_', ' ')} at l_s = {_g(v, 4)} ({direction.replace('_', ' ')})"
                 for kind, v, direction in d.get("decreasing") or []]
        ours = "; ".join(found) or "none as l_s decreases from 1"
    else:
        ours = (f"{_g(d.get('value'), 6)} {unit}" if d.get("value") is not None
                else row.get("ours", "-"))
    variant = row["claim"].partition("[")[2].rstrip("]").replace("_fixed", " fixed")
    title = row.get("title", row["claim"]) + (f" ({variant})" if variant else "")
    return [title, ours, row.get("paper", "-"), row["verdict"]]


def _counts(c: dict[str, int]) -> str:
    n = sum(c.values())
    return ", ".join(f"{c.get(v, 0)} {v}" for v in VERDICTS) + f" (of {n} claims)"


def key_numbers_rst(rows: list[dict], setup: str, data_files: Sequence[str], version: str,
                    commit: str) -> str:
    """The key-numbers page (reStructuredText) from the claim rows of every setup; ``setup``
    is the configured reading's row label (``Reading.label()``), ``data_files`` the paths
    relative to ``results/`` (the report's folder) that the page links to."""
    mine = [r for r in rows if r.get("setup") == setup]
    by_claim = {r["claim"]: r for r in mine}
    n_setups = len({r.get("setup") for r in rows})
    s = scores(rows)
    lines = [
        f"**Key numbers** -- model reading ``{setup}`` (the configured one), dsac {version}, "
        f"commit ``{commit}``. Every number below is from the reproduction study's claim rows "
        "(rule ``reproduction_claims``; also in ``reproduction/readings.csv``).",
    ]
    table = _gait(by_claim.get("table1_p1"))
    table += [_doubling(by_claim.get(c), p, u) for c, p, u in DOUBLINGS if c in by_claim]
    table.append(["what reproduces (this reading)",
                  _counts(s[setup]) if setup in s else "- (no rows for this reading)",
                  f"{len(by_claim)} claims checked", ""])
    if n_setups > 1:
        best = max(s.items(), key=lambda kv: (kv[1].get("agree", 0), -kv[1].get("differ", 0)))
        table.append([f"what reproduces (best of {n_setups} readings and scales)",
                      f"{best[0]}: {_counts(best[1])}", "", ""])
    lines += _table(("quantity", "this model", "the paper", "verdict"), table, "22 38 28 12")
    lines.append(f"**The paper's claims under reading** ``{setup}`` (all {n_setups} setups: "
                 "``reproduction/readings.csv`` and the figure *reproduction_readings.png*):")
    claims = [[r.get("title", r["claim"]), r.get("paper", "-"), r.get("ours", "-"), r["verdict"]]
              for r in mine]
    lines += _table(("claim", "the paper", "this model", "verdict"), claims, "25 28 35 12")
    lines.append("**Data** (paths relative to ``results/``, where this report is; open a NetCDF "
                 "file with ``dsac.open_results``):")
    data = [[Markup(f"`{f} <{f}>`__"), DATA_FILES.get(Path(f).name, _sweep_text(f))] for f in data_files]
    lines += _table(("file", "what"), data, "35 65")
    return "\n".join(lines) + "\n"


def _sweep_text(path: str) -> str:
    p = Path(path)
    if p.parent.name == "sweeps":
        return f"sweep {p.stem} (config/config.yaml: sweeps.{p.stem})"
    if p.parent.name == "claims":
        return "claim rows of one shard of the reproduction study (JSON)"
    return "-"


def figure_order(fid: str) -> str:
    """The report label that sorts a figure in the paper's order: ``fig5b_omega_doubling`` ->
    "Fig. 05b", ``fig12_time_series`` -> "Fig. 12" (the report sorts labels as text); a figure
    with no paper number keeps its name."""
    m = re.match(r"fig(\d+)([a-z]*)_", fid)
    return f"Fig. {int(m.group(1)):02d}{m.group(2)}" if m else fid


def git_commit(where: str | Path) -> str:
    """The commit checked out at ``where`` (``git rev-parse HEAD``), or "not a git checkout"."""
    try:
        out = subprocess.run(["git", "-C", str(where), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return "not a git checkout"
    return out.stdout.strip() or "not a git checkout"


__all__ = ["key_numbers_rst", "figure_order", "git_commit", "DOUBLINGS", "DATA_FILES"]
