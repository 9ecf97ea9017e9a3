"""The fenced blocks of the docs, classified: run, not run (with its reason), or not code.

A block is read with the HTML comment on the line just above its fence, if any. The rules
(``classify``):

* ```` ```python ```` with ``>>>`` prompts: run by doctest.
* ```` ```console ```` with ``$ `` prompts: each command runs in bash and its stdout (with what
  the command line itself redirects) is compared with the lines under it.
* any block after ``<!-- not run: REASON -->``: not run; the reason must be given.
* ```` ```yaml ````, ```` ```text ```` and a fence with no language: not code (output or a
  file's text); such a block must hold no ``$ `` or ``>>>`` prompt.
* anything else (a ``bash`` block of commands without a reason, a ``python`` block without
  prompts): unclassified, which the test suite refuses.

Output is compared by ``matches``: ``...`` stands for any text, a run of whitespace for any
other (or none), and a number the doc writes with k decimals equals any number within
0.5 x 10^-k of it (one that rounds to it; an integer exactly); a time (a number directly
followed by `` s``) equals any number.
"""

from __future__ import annotations

import doctest
import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: the docs whose blocks are classified and run
DOCS = ("README.md", "config/README.md", *sorted(
    str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md")))

NOT_CODE = {"", "yaml", "text"}
_NOT_RUN = re.compile(r"<!--\s*not run:\s*(.*?)\s*-->")
_TIME = re.compile(r"\d+(?:\.\d+)? s\b")
_NUM = r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"
_TOKEN = re.compile(rf"(\.\.\.)|(\s+)|(?<![\w.])({_NUM})(?![\w.])")


@dataclass(frozen=True)
class Block:
    """One fenced block: its file, the line of its opening fence, its language and text."""

    doc: str
    line: int
    lang: str
    text: str
    note: str  # the HTML comment just above the fence ("" when none)

    @property
    def id(self) -> str:
        return f"{self.doc}:{self.line}"


def blocks(doc: str) -> list[Block]:
    """The fenced blocks of ``doc`` (a path relative to the repository root), in order."""
    lines = (ROOT / doc).read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        m = re.match(r"^(\s*)```(\w*)\s*$", lines[i])
        if not m:
            i += 1
            continue
        start, lang, indent = i, m.group(2), len(m.group(1))
        i += 1
        body = []
        while not lines[i].strip().startswith("```"):
            body.append(lines[i][indent:])
            i += 1
        note = lines[start - 1].strip() if start and lines[start - 1].strip().startswith(
            "<!--") else ""
        out.append(Block(doc, start + 1, lang, "\n".join(body) + "\n", note))
        i += 1
    return out


def classify(b: Block) -> tuple[str, str]:
    """``("run", "doctest" | "console")``, ``("not run", reason)``, ``("not code", lang)`` or
    ``("unclassified", why)``."""
    m = _NOT_RUN.fullmatch(b.note) if b.note else None
    prompts = re.search(r"^(\$ |>>> )", b.text, flags=re.M)
    if m:
        return ("not run", m.group(1)) if m.group(1) else ("unclassified", "no reason given")
    if b.lang == "python" and re.search(r"^>>> ", b.text, flags=re.M):
        return "run", "doctest"
    if b.lang == "console" and re.search(r"^\$ ", b.text, flags=re.M):
        return "run", "console"
    if b.lang in NOT_CODE and not prompts:
        return "not code", b.lang or "plain"
    return "unclassified", f"a {b.lang or 'plain'} block without prompts or a not-run reason"


def console_steps(b: Block) -> list[tuple[str, str]]:
    """The ``(command, expected output)`` pairs of a console block."""
    steps: list[tuple[str, list[str]]] = []
    for ln in b.text.splitlines():
        if ln.startswith("$ "):
            steps.append((ln[2:], []))
        elif steps:
            steps[-1][1].append(ln)
    return [(cmd, "\n".join(want).strip("\n") + "\n" if want else "") for cmd, want in steps]


def mask_times(text: str) -> str:
    """Every time in seconds (a number followed by `` s``) replaced by ``<t> s``."""
    return _TIME.sub("<t> s", text)


def _tolerance(token: str) -> float:
    mantissa, _, exp = token.lower().partition("e")
    k = len(mantissa.partition(".")[2]) if "." in mantissa else 0
    return (0.5 * 10.0 ** -k if "." in mantissa else 0.0) * 10.0 ** int(exp or 0)


def matches(want: str, got: str) -> bool:
    """Whether ``got`` is the output ``want`` shows (the rules in the module docstring)."""
    want, got = mask_times(want).strip(), mask_times(got).strip()
    pattern, numbers, pos = [], [], 0
    for m in _TOKEN.finditer(want):
        pattern.append(re.escape(want[pos:m.start()]))
        if m.group(1):
            pattern.append(".*?")
        elif m.group(2):
            pattern.append(r"\s*")
        else:
            pattern.append(f"({_NUM})")
            numbers.append(m.group(3))
        pos = m.end()
    pattern.append(re.escape(want[pos:]))
    found = re.fullmatch("".join(pattern), got, flags=re.S)
    return bool(found) and all(
        abs(float(g) - float(w)) <= _tolerance(w) * (1 + 1e-9)
        for w, g in zip(numbers, found.groups(), strict=True))


class Checker(doctest.OutputChecker):
    """doctest's output check by ``matches``."""

    def check_output(self, want: str, got: str, optionflags: int) -> bool:
        return matches(want, got)
