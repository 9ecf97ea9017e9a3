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


def _gait(row: dict | None) -> list[str]:
    """The Table I gait's cells of one setup: (θ, θ′), |λ|, climb, admissibility."""
    if row is None:
        return ["- (no claim row)"] * 4
    d = row.get("data") or {}
    z, moduli = d.get("z") or [], d.get("moduli") or []
    mult = d.get("multipliers") or []
    mtext = ", ".join(f"{re:.4f}{im:+.4f}i" for re, im in mult)
    stable = "stable" if d.get("stable") else "unstable"
    why = d.get("inadmissible_why") or []
    judged = "" if row.get("release", "paper") == "paper" else ", not judged under eq. (2)"
    adm = ("-" if "admissible" not in d else
           f"{'admissible' if d['admissible'] else 'inadmissible: ' + ', '.join(why)} "
           f"(friction demand {_g(d.get('friction_demand'), 4)}{judged})")
    return [f"θ = {_g(z[0])} rad, θ′ = {_g(z[1])}" if len(z) >= 2 else "- (no period-1 point)",
            f"{_g(max(moduli))} ({stable}; multipliers {mtext})" if moduli else "-",
            f"{_g(d.get('climb'))} d_wall", adm]


#: the two ways to vary l_s, as the page names them (dsac.reproduction.LS_MODES)
LS_MODE_TEXT = {"L_s_fixed": "l_s mode L_s_fixed: Table I literally, the body length changes",
                "l_fixed": "l_s mode l_fixed: the body length kept, the leg lengthened"}


def _mode_of(claim: str) -> str:
    return claim.partition("[")[2].rstrip("]")


def _claim_title(row: dict) -> str:
    mode = _mode_of(row["claim"])
    return row.get("title", row["claim"]) + (f" ({LS_MODE_TEXT[mode]})" if mode else "")


def _doubling(row: dict | None, unit: str) -> str:
    if row is None:
        return "- (not checked: not this setup's l_s mode)"
    d = row.get("data") or {}
    if row["claim"].startswith("ls_pd"):
        found = [f"{kind.replace('_', ' ')} at l_s = {_g(v, 4)} ({direction.replace('_', ' ')})"
                 for kind, v, direction in d.get("decreasing") or []]
        ours = "; ".join(found) or "none as l_s decreases from 1"
    else:
        ours = (f"{_g(d.get('value'), 6)} {unit}" if d.get("value") is not None
                else row.get("ours", "-"))
    return f"{ours} ({row['verdict']})"


def _counts(c: dict[str, int]) -> str:
    n = sum(c.values())
    return ", ".join(f"{c.get(v, 0)} {v}" for v in VERDICTS) + f" (of {n} claims)"


def _rank_of(table: list[dict], su) -> dict | None:
    """The search's scored setup that is ``su`` (a preset's Setup: the same release, mass
    layout, l_s mode and omega scale to 1e-3), or None."""
    for t in table:
        if (t["release"] == su.reading.release and t["ls_mode"] == su.ls_mode
                and abs(t["leg_com"] - su.leg_com) < 1e-9 and abs(t["J_Bs"] - su.J_Bs) < 1e-9
                and abs(t["omega_scale"] - float(su.omega_scale)) < 1e-3):
            return t
    return None


def key_numbers_rst(rows: list[dict], setup: str, data_files: Sequence[str], version: str,
                    commit: str, preset: str = "paper_fit") -> str:
    """The key-numbers page (reStructuredText) from the claim rows of every setup: the
    configured reading ``setup`` (``Reading.label()``: the literal model) and the preset
    ``preset`` side by side (its column only when its rows are there: ``reproduction.search``),
    with the counts of docs/REPRODUCTION.md: the literal model's of its 15 claim rows (both l_s
    modes), the preset's of its 13 and its rank among the search's scored setups
    (:func:`dsac.reproduction.search.search_table`). ``data_files``: the paths relative to
    ``results/`` (the report's folder) that the page links to."""
    from ..reproduction.presets import get_preset
    from ..reproduction.search import search_table

    pname = get_preset(preset).setup.name
    mine = {r["claim"]: r for r in rows if r.get("setup") == setup}
    fit = {r["claim"]: r for r in rows if r.get("setup") == pname}
    sides = [(f"literal model ({setup})", mine)] + ([(f"preset {preset}", fit)] if fit else [])
    s = scores(rows)
    table = search_table(rows)
    lines = [
        f"**Key numbers** -- the literal model (reading ``{setup}``, the configured one)"
        + (f" and the preset ``{preset}`` (a fit, not a reading: docs/REPRODUCTION.md §7)"
           if fit else "") + f", dsac {version}, commit ``{commit}``. Every number below is "
        "from the reproduction study's claim rows (rule ``reproduction_claims``; also in "
        "``reproduction/readings.csv``; the search's ranks in ``reproduction/search.csv``).",
    ]
    quantities = ["Table I gait (θ, θ′) at release", "its largest multiplier modulus |λ|",
                  "its climb per leap", "is it admissible (docs/MODEL.md §7)"]
    paper = ["stable, climbing P1", "< 1", "climbing (> 0)", "-"]
    cells = [_gait(side.get("table1_p1")) for _n, side in sides]
    body = [[q, *(c[i] for c in cells), p] for i, (q, p) in enumerate(zip(quantities, paper,
                                                                          strict=True))]
    for cid, param, unit in DOUBLINGS:
        ref = next((side[cid] for _n, side in sides if cid in side), None)
        if ref is None:
            continue
        body.append([_claim_title(ref) if param == "l_s" else f"first period doubling along "
                     f"{param}", *(_doubling(side.get(cid), unit) for _n, side in sides),
                     ref.get("paper", "-")])
    counts = [_counts(s[setup]) + ", both l_s modes" if setup in s
              else "- (no rows for this reading)"]
    if fit:
        su = get_preset(preset).setup
        t = _rank_of(table, su)
        counts.append(_counts(s[pname]) + f", l_s mode {su.ls_mode}" + (
            f"; search rank {t['rank']} of {len(table)} scored setups" if t else ""))
    body.append(["what reproduces", *counts, "-"])
    lines += _table(("quantity", *(n for n, _s in sides), "the paper"), body,
                    "22 30 30 18" if fit else "22 50 28")
    if table:
        b = table[0]
        mine_b = fit and (_rank_of(table, get_preset(preset).setup) or {}).get("rank") == 1
        lines.append(f"**The search's best** (rank 1 of {len(table)} scored setups, 13 claims "
                     f"each, docs/REPRODUCTION.md §6"
                     f"{f'; the preset {preset} is it' if mine_b else ''}): "
                     f"``{b['setup']}``, l_s mode "
                     f"{b['ls_mode']}: {b['agree']} agree, {b['differ']} differ, "
                     f"{b['not_reproducible']} not reproducible, {b['inadmissible']} "
                     f"reproduced only by an inadmissible gait (of {b['claims']} claims).")
        lines.append("")
    lines.append("**The paper's claims**, each under both (all setups: "
                 "``reproduction/readings.csv`` and the figure *reproduction_readings.png*):")
    claims = []
    for cid in dict.fromkeys([*mine, *fit]):
        ref = mine.get(cid) or fit[cid]
        cl = [_claim_title(ref), ref.get("paper", "-")]
        for _n, side in sides:
            r = side.get(cid)
            cl += [r.get("ours", "-"), r["verdict"]] if r else ["- (not its l_s mode)", "-"]
        claims.append(cl)
    head = ["claim", "the paper"] + [x for n, _s in sides for x in (n, "verdict")]
    lines += _table(head, claims, "16 16 24 10 24 10" if fit else "25 28 35 12")
    lines.append("**Data** (paths relative to ``results/``, where this report is; open a NetCDF "
                 "file with ``dsac.open_results``):")
    data = [[Markup(f"`{f} <{f}>`__"), DATA_FILES.get(Path(f).name, _sweep_text(f))]
            for f in data_files]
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


__all__ = ["key_numbers_rst", "figure_order", "git_commit", "DOUBLINGS", "DATA_FILES",
           "LS_MODE_TEXT"]
