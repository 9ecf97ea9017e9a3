"""The search for the model the paper used (docs/REPRODUCTION.md §6): the claims
(:func:`check_setup`) scored over the leg's mass position x the body's inertia x the gamma
scale x the way l_s is varied, for the default reading with release "paper" (eq. 3) and
"contact" (eq. 2).

**Scoring rule** (stated before the search; docs/REPRODUCTION.md §6). A scored setup is one
grid point with one l_s mode: its claims are the rows of :data:`CLAIM_ROWS` without the other
mode's two l_s rows (13 claims). Its score is, in this order:

1. ``agree``: the number of claims with verdict "agree" (the tolerances of
   docs/REPRODUCTION.md: doublings within 20 %, the first l_s doubling in [0.79, 0.91],
   periods exact, gaits climbing and admissible: "reproduced only by an inadmissible gait",
   counted as ``inadmissible``, does not count);
2. ``partial``: ties broken by the samples of the paper's l_s cascade that match with an
   admissible gait (0-5; the one claim whose agreement is graded);
3. then by ``pd_error`` = |omega_pd / 25 - 1| + |A_pd / 0.8 - 1| to 3 decimals (smaller first;
   inf where a doubling is missing): how near the two doublings of Figs. 3-4 fall (below 1e-3
   the difference is the bisection's tolerance, not the model's);
4. what is still tied (added after the first search run showed exact ties): the setup nearest
   the literal model first, ``(1 - leg_com) + J_Bs + |ln omega_scale|`` smaller, then
   ``L_s_fixed`` (Table I read literally) before ``l_fixed``.

One :func:`check_setup` scores both l_s modes of a grid point (the other checks do not
depend on the mode), so :func:`search_setups` lists grid points with ``ls_mode=None`` and
:func:`search_table` splits their rows into one scored setup per mode.
"""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from typing import Any

from ..params import Reading
from .claims import INADMISSIBLE, claim_of
from .setups import LS_MODES, Setup

#: the grid of the search: the leg's centre of mass (fraction of L from the tip; 1 = at the
#: joint, the default), the body's inertia J_B/(L^2 (m+M)) (a uniform rod of the body length l about
#: its middle would be m l^2/12 -> 0.037), the omega scale (gamma / scale^2; "fit": the doubling
#: at A = 0.8 put at 25 rad/s) and the release rule
SEARCH_LEG_COM: tuple[float, ...] = (1.0, 0.85, 0.7, 0.6, 0.57, 0.55, 0.5)
SEARCH_J_BS: tuple[float, ...] = (0.0, 0.02, 0.05, 0.1, 0.2)
SEARCH_OMEGA_SCALES: tuple[tuple[str, float | str], ...] = (
    ("omega x 1", 1.0),
    ("omega x 2", 2.0),
    ("omega x 2 sqrt2", 2.0 * math.sqrt(2.0)),
    ("omega x fit", "fit"),
)
SEARCH_RELEASES: tuple[str, ...] = ("paper", "contact")
#: the columns of the search table (one row per scored setup)
SEARCH_COLUMNS = ("rank", "setup", "scale", "release", "leg_com", "J_Bs", "omega_scale", "ls_mode",
                  "agree", "partial", "pd_error", "differ", "not_reproducible", "inadmissible",
                  "claims", "agreed", "inadmissible_claims")


def search_name(leg_com: float, J_Bs: float, scale: str, release: str) -> str:
    return f"search lc={leg_com:g} JB={J_Bs:g} {scale} {release}"


def search_setups() -> list[Setup]:
    """Every grid point of the search, ``ls_mode=None`` (both modes scored from one check)."""
    out = []
    for release in SEARCH_RELEASES:
        r = Reading(release=release)
        for lc in SEARCH_LEG_COM:
            for jb in SEARCH_J_BS:
                for label, k in SEARCH_OMEGA_SCALES:
                    out.append(Setup(search_name(lc, jb, label, release), r, 1.0, k,
                                     note="search (docs/REPRODUCTION.md §6)", leg_com=lc, J_Bs=jb))
    return out


def scale_label(name: str) -> str:
    """The omega scale's label in a search setup's name (:func:`search_name`)."""
    parts = str(name).split(" ", 3)
    return parts[3].rsplit(" ", 1)[0] if is_search(name) and len(parts) == 4 else ""


def is_search(name: str) -> bool:
    return str(name).startswith("search ")


def _float(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def score(rows: list[dict], ls_mode: str) -> dict[str, Any]:
    """The score (module docstring) of one setup's rows with one l_s mode."""
    other = [m for m in LS_MODES if m != ls_mode]
    mine = [r for r in rows if not any(r["claim"].endswith(f"[{m}]") for m in other)]
    by = {r["claim"]: r for r in mine}
    n = {v: sum(r["verdict"] == v for r in mine)
         for v in ("agree", "differ", "not reproducible", INADMISSIBLE)}
    casc = by.get(f"ls_cascade[{ls_mode}]")
    partial = _float(casc["value"]) if casc is not None else math.nan
    err = 0.0
    for cid, target in (("pd_omega", 25.0), ("pd_A", 0.8)):
        r = by.get(cid)
        v = _float(r["value"]) if r is not None else math.nan
        ok = r is not None and "period doubling" in str(r["ours"]) and math.isfinite(v)
        err += abs(v / target - 1.0) if ok else math.inf
    return {"agree": n["agree"], "partial": int(partial) if math.isfinite(partial) else 0,
            "pd_error": err, "differ": n["differ"], "not_reproducible": n["not reproducible"],
            "inadmissible": n[INADMISSIBLE], "claims": len(mine),
            "agreed": " ".join(claim_of(r["claim"]) for r in mine if r["verdict"] == "agree"),
            "inadmissible_claims": " ".join(claim_of(r["claim"]) for r in mine
                                            if r["verdict"] == INADMISSIBLE)}


def rank_key(s: dict) -> tuple:
    """The scoring rule as a sort key (best first)."""
    k = float(s["omega_scale"])
    change = (1.0 - float(s["leg_com"])) + float(s["J_Bs"]) + (abs(math.log(k)) if k > 0
                                                                 else math.inf)
    return (-int(s["agree"]), -int(s["partial"]), round(float(s["pd_error"]), 3), round(change, 9),
            LS_MODES.index(s["ls_mode"]))


def search_table(rows: list[dict]) -> list[dict]:
    """One row per scored setup (every search grid point x l_s mode; a setup with its own
    ``ls_mode`` once), ranked by the scoring rule (``rank`` 1 is the best). ``rows``: the
    claim rows of :func:`check_setup` (dicts, or read back from readings.csv)."""
    by: dict[str, list[dict]] = {}
    for r in rows:
        if is_search(r["setup"]):
            by.setdefault(r["setup"], []).append(r)
    out = []
    for name, rs in by.items():
        r0 = rs[0]
        modes = LS_MODES if str(r0.get("ls_mode", "both")) in ("both", "None", "") \
            else (str(r0["ls_mode"]),)
        for mode in modes:
            s = score(rs, mode)
            s.update({"setup": name, "scale": scale_label(name), "release": r0["release"],
                      "leg_com": _float(r0["leg_com"]),
                      "J_Bs": _float(r0["J_Bs"]), "omega_scale": _float(r0["omega_scale"]),
                      "ls_mode": mode})
            out.append(s)
    out.sort(key=rank_key)
    for i, s in enumerate(out, 1):
        s["rank"] = i
    return out


def best_setup(table: list[dict], rows: list[dict] | None = None) -> Setup:
    """The best-scoring setup of a search table as a :class:`Setup` (its omega scale the
    resolved number, its l_s mode fixed)."""
    b = table[0]
    return replace(Setup(b["setup"], Reading(release=b["release"]), 1.0, b["omega_scale"],
                         leg_com=b["leg_com"], J_Bs=b["J_Bs"]), ls_mode=b["ls_mode"])


def search_markdown(table: list[dict]) -> str:
    """The search table as Markdown (docs/REPRODUCTION.md §6 copies it)."""
    lines = ["| rank | release | leg_com | J_Bs | omega scale | l_s mode | agree | partial | "
             "pd error | differ | n.r. | inadm. | claims that agree | only inadmissible |",
             "|" + "---|" * 14]
    for s in table:
        err = "inf" if math.isinf(s["pd_error"]) else f"{s['pd_error']:.3f}"
        lines.append(f"| {s['rank']} | {s['release']} | {s['leg_com']:g} | {s['J_Bs']:g} | "
                     f"{s['omega_scale']:.4g} | {s['ls_mode']} | {s['agree']} | {s['partial']} | "
                     f"{err} | {s['differ']} | {s['not_reproducible']} | {s['inadmissible']} | "
                     f"{s['agreed']} | {s['inadmissible_claims']} |")
    return "\n".join(lines) + "\n"


def search_matrix(table: list[dict]) -> str:
    """Every scored setup in one Markdown matrix: a row per (release, leg_com, J_Bs), a column
    per (omega scale, l_s mode), each cell ``agree/partial`` (docs/REPRODUCTION.md §6)."""
    scales = list(dict.fromkeys(s["scale"] for s in sorted(table, key=lambda s: s["setup"])))
    scales = [lab for lab, _k in SEARCH_OMEGA_SCALES if lab in scales] + [
        lab for lab in scales if lab not in dict(SEARCH_OMEGA_SCALES)]
    modes = [m for m in LS_MODES if any(s["ls_mode"] == m for s in table)]
    cols = [(k, m) for k in scales for m in modes]
    keys = list(dict.fromkeys((s["release"], s["leg_com"], s["J_Bs"]) for s in sorted(
        table, key=lambda s: (S_RELEASE_ORDER.get(s["release"], 9), -s["leg_com"], s["J_Bs"]))))
    by = {(s["release"], s["leg_com"], s["J_Bs"], s["scale"], s["ls_mode"]): s for s in table}
    head = "| release | leg_com | J_Bs | " + " | ".join(
        f"{k.removeprefix('omega ')}, {'L_s' if m == 'L_s_fixed' else 'l'} fixed"
        for k, m in cols) + " |"
    lines = [head, "|" + "---|" * (3 + len(cols))]
    for rel, lc, jb in keys:
        cells = []
        for k, m in cols:
            s = by.get((rel, lc, jb, k, m))
            cells.append("" if s is None else f"{s['agree']}/{s['partial']}"
                         + (" **#1**" if s["rank"] == 1 else ""))
        lines.append(f"| {rel} | {lc:g} | {jb:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


S_RELEASE_ORDER = {"paper": 0, "contact": 1}


def write_table(table: list[dict], path, columns: tuple[str, ...] = SEARCH_COLUMNS) -> None:
    """A table (list of dicts) as CSV with ``columns`` (numbers to 6 significant digits)."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in table:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


__all__ = ["write_table", "search_matrix", "SEARCH_LEG_COM", "SEARCH_J_BS", "SEARCH_OMEGA_SCALES",
           "SEARCH_RELEASES", "SEARCH_COLUMNS", "search_name", "search_setups", "is_search",
           "score", "rank_key", "search_table", "best_setup", "search_markdown"]
