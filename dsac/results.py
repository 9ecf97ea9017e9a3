"""Open the workflow's results (until the package split: :mod:`dsac.io` holds the code)."""

from __future__ import annotations

import os
from pathlib import Path

from .io import _decorate, code, meanings  # noqa: F401
from .io import open_results as _open_file


def open_results(path: str | os.PathLike, decorate: bool = True):
    """A merged sweep file, or a directory of its shards merged with the workflow's checks."""
    from .sweep import merge_shards

    p = Path(path)
    if p.is_dir():
        shards = sorted((q for q in p.glob("shard~*.nc") if q.stem.split("~")[1].isdigit()),
                        key=lambda q: int(q.stem.split("~")[1]))
        ds = merge_shards(shards)
        return _decorate(ds) if decorate else ds
    return _open_file(p, decorate)


__all__ = ["open_results", "code", "meanings"]
