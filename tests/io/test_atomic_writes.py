"""Nothing is half-written: a figure or GIF killed mid-write leaves only a temporary, which the
next write removes (swept like the NetCDF ones); a 255-byte file name has a temporary too.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from support import smk_env as _smk_env
from support import tiny_ds as _tiny_ds

ROOT = Path(__file__).resolve().parents[2]


_KILLED_WRITER = """
import sys, time
from pathlib import Path
from types import SimpleNamespace
kind, out = sys.argv[1], sys.argv[2:]

def stall(self, fp, *args, **kw):  # half a file, then the kill comes
    Path(fp).write_bytes(b"half a file")
    print("writing", flush=True)
    time.sleep(120)

if kind == "figure":
    from matplotlib.figure import Figure
    from dsac.plots.style import save
    Figure.savefig = stall
    save(Figure(), *out)
else:
    import numpy as np
    from PIL import Image
    from dsac.plots.animate import render_gif
    Image.Image.save = stall
    t = np.linspace(0.0, 1.0, 3)
    tr = {k: np.zeros(3) for k in ("tip_x", "tip_y", "joint_x", "joint_y", "body_x", "body_y",
                                    "stance")}
    render_gif(SimpleNamespace(**tr, t=t), out[0], dpi=20)
"""


def _kill_mid_write(kind: str, *out: Path) -> int:
    proc = subprocess.Popen([sys.executable, "-c", _KILLED_WRITER, kind, *map(str, out)],
                            stdout=subprocess.PIPE, text=True, env=_smk_env())
    assert proc.stdout.readline().strip() == "writing"
    proc.kill()
    proc.wait()
    return proc.pid


@pytest.mark.parametrize("kind", ["figure", "gif"])
def test_a_figure_or_gif_killed_mid_write_leaves_a_temporary_the_next_write_removes(
        tmp_path, kind):
    """SIGKILL mid-plot left ``.<name>.<host>.<pid>.tmp`` beside the figure: the next write of
    the figure (or GIF) removes it, and so does the workflow's sweep when it starts, for
    temporaries no job writes again (``remove_stale_temporaries_under``)."""
    import socket

    import numpy as np

    from dsac import io as dio

    host = socket.gethostname()
    if kind == "figure":
        out = (tmp_path / "figures" / "f.png", tmp_path / "figures" / "f.pdf")
    else:
        out = (tmp_path / "figures" / "climb.gif",)
    pid = _kill_mid_write(kind, *out)
    stale = out[0].with_name(f".{out[0].name}.{host}.{pid}.tmp")
    assert stale.exists() and not out[0].exists()
    if kind == "figure":
        from matplotlib.figure import Figure

        from dsac.plots.style import save

        save(Figure(figsize=(1, 1)), *out)
    else:
        from types import SimpleNamespace

        from dsac.plots.animate import render_gif

        t = np.linspace(0.0, 1.0, 3)
        tr = {k: np.zeros(3) for k in ("tip_x", "tip_y", "joint_x", "joint_y", "body_x",
                                        "body_y", "stance")}
        render_gif(SimpleNamespace(**tr, t=t), out[0], dpi=20)
    assert not stale.exists() and out[0].stat().st_size > 100
    assert sorted(p.name for p in out[0].parent.iterdir()) == sorted(p.name for p in out)

    # a temporary whose file is never written again: the sweep of a folder removes it
    pid = _kill_mid_write(kind, *[p.with_name("other" + p.suffix) for p in out])
    orphan = out[0].with_name(f".other{out[0].suffix}.{host}.{pid}.tmp")
    live = out[0].with_name(f".x.png.{host}.{os.getppid()}.tmp")
    elsewhere = out[0].with_name(".x.png.another-host.1.tmp")
    for keep in (live, elsewhere):
        keep.write_bytes(b"kept")
    assert orphan.exists()
    assert dio.remove_stale_temporaries_under(tmp_path) == [orphan]
    assert live.exists() and elsewhere.exists()


@pytest.mark.parametrize("n", [200, 240, 252])
def test_a_255_byte_file_name_has_a_temporary_too(tmp_path, n):
    """A final name of up to 255 bytes has a temporary (``.<name>.<host>.<pid>.tmp`` in full
    would be longer: ENAMETOOLONG): a long name's temporary is its head and a digest; a killed
    writer's is removed by the next write like any other."""
    import socket

    from dsac import io as dio

    target = tmp_path / ("b" * n + ".nc")
    assert len(target.name) == n + 3 <= 255
    dio.write_dataset(_tiny_ds(), target)
    assert dio.read_dataset(target).v.values.tolist() == [0.0, 1.0, 2.0]
    tmp = dio._temporary_name(target)
    assert len(os.fsencode(tmp.name)) <= 255
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp.with_name(tmp.name.replace(f".{os.getpid()}.tmp", f".{dead.pid}.tmp"))
    assert socket.gethostname() in stale.name
    stale.write_bytes(b"half")
    dio.write_dataset(_tiny_ds(), target)
    assert not stale.exists() and sorted(p.name for p in tmp_path.iterdir()) == [target.name]
