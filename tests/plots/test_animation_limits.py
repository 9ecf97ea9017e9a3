"""The animation's memory budget (checked before any work, and on load), its real frame count,
and ``--out`` errors of ``dsac animate`` as one line.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from support import ANIM
from support import cli as _cli
from support import config_error as _config_error
from support import one_line as _one_line
from support import patched as _patched

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


@pytest.mark.parametrize(("flags", "expected"), [
    (["--leaps", "2", "--frames-per-leap", "60", "--dpi", "1000"],
     "dsac animate: 121 frames of 3400 x 4200 pixels (--dpi 1000) would hold 3.43 GiB until the "
     "GIF is written; allowed: at most 2 GiB (fewer --leaps or --frames-per-leap, or a lower "
     "--dpi)"),
    (["--leaps", "1000", "--frames-per-leap", "5"],
     "dsac animate: --leaps 1000 x --frames-per-leap 5 + 1 = 5001 frames; allowed: at most 5000"),
    (["--leaps", "1000", "--frames-per-leap", "1000"],
     "dsac animate: --leaps 1000 x --frames-per-leap 1000 + 1 = 1000001 frames; allowed: at most "
     "5000"),
])
def test_animation_budget_is_checked_before_any_work(tmp_path, flags, expected):
    """Reproduces: ``--dpi 1000`` with 120 frames (unchecked, a MemoryError after 98 s: the
    5,000 frames allowed at dpi 1000 need ~286 GB); 1000 leaps x 5 frames (5,001 frames, past
    the limit): the real count and the memory are checked first, one line, exit 2, in well
    under a second."""
    t0 = time.perf_counter()
    code, out, err = _cli(ANIM + flags + ["--out", str(tmp_path / "x.gif")])
    assert time.perf_counter() - t0 < 2.0
    assert code == 2 and out == "" and _one_line(err) == expected
    assert not list(tmp_path.iterdir())


def test_frame_count_is_the_real_count():
    from dsac import Model, Params
    from dsac.plots import animate as A

    tr = A.frames(Model(Params(A=0.8)), n_leaps=2, n_transient=20, frames_per_leap=5)
    assert len(tr.t) <= A.frame_count(2, 5) == 11
    assert A.animation_problem(1, A.MAX_FRAMES - 1, 20) is None  # exactly MAX_FRAMES frames
    assert "5001 frames" in A.animation_problem(1, A.MAX_FRAMES, 20)
    with pytest.raises(ValueError, match="5001 frames"):  # the library checks too
        A.animate_model(Model(Params(A=0.8)), "never.gif", n_leaps=1000, frames_per_leap=5)


def test_animation_budget_is_a_config_error_on_load(figures):
    cfg = _patched(lambda c: c["animation"].update(dpi=1000, frames_per_leap=60))
    assert _config_error(cfg, figures) == (
        "config error: animation: 121 frames of 3400 x 4200 pixels (animation.dpi 1000) would "
        "hold 3.43 GiB until the GIF is written; allowed: at most 2 GiB (fewer animation.n_leaps "
        "or animation.frames_per_leap, or a lower animation.dpi)")


@pytest.mark.parametrize(("out", "expected"), [
    ("/nonexistent-dsac/x.gif", "no directory '/nonexistent-dsac'"),
    ("/proc/x.gif", "/proc/x.gif"),                          # a folder nothing can be written in
    ("{tmp}/sub", "must end in .gif"),
])
def test_animate_out_errors_are_one_line(tmp_path, out, expected):
    code, _out, err = _cli(ANIM + ["--leaps", "1", "--frames-per-leap", "2", "--dpi", "20",
                                   "--out", out.format(tmp=tmp_path)])
    assert code == 2 and expected in _one_line(err), err
