"""Files: atomic writes, NetCDF write/read with checksums, opening results, the job-log tee.

Four modules: :mod:`.files` (the atomic writer, temporaries, mtimes, the job log),
:mod:`.netcdf` (CF attributes, checksums, writing and reading NetCDF, opening results),
:mod:`.signals` (signals raised as exceptions where Python can pass them on: the command's
Ctrl-C, a job's SIGTERM) and :mod:`.cf` (the CF checker on a file, offline: ``dsac check-cf``,
imported on its own); every name below is importable from :mod:`dsac.io`.

Every writer of the package goes through :func:`atomic_path`: it yields a temporary name beside
the target, and only a complete file is renamed to the final name (a killed job leaves a
temporary, never half a file under the final name). Temporaries are named
``.<name>.<host>.<pid>.tmp`` (a long name shortened to its head and a digest, so that a 255-byte
name has a temporary too); those of writers on this host that no longer run are removed
(:func:`remove_stale_temporaries`) when the file is written again, and all of them below a
folder by :func:`remove_stale_temporaries_under` (the workflow does so when it starts: a figure,
a GIF or a NetCDF file killed mid-write is swept even when no job writes it again).

* :func:`write_dataset` writes NetCDF4 (zlib, Fletcher-32 checksums on every variable,
  ``Conventions`` :data:`CONVENTIONS`, and in the group :data:`FILE_GROUP` the attribute
  ``dsac_checksum``, a SHA-256 of the contents, :func:`content_checksum`, beside the file's
  own attributes such as a shard's index: xarray neither reads nor copies that group).
* :func:`read_dataset` opens one file; a truncated or corrupted one, or one whose checksum is
  missing or not its contents', is an :class:`UnreadableFileError` naming it (one line), never
  a NetCDF/HDF5 traceback. A file without the group (not written by dsac: a subset or an edit
  a user saved with xarray) is a :class:`ForeignFileError` unless ``require_checksum=False``,
  which opens it unchecked: the user's file, vouched for by the user. :func:`checksum_problem`
  says, from the group alone, whether a file of the workflow lost its checksum (the workflow
  and ``dsac study`` ask it of every merged sweep before they run).
* :func:`open_results` opens a merged sweep file (``results/sweeps/<sweep>.nc``) for a user:

  >>> ds = open_results("results/sweeps/stability_map.nc")        # doctest: +SKIP
  >>> ds.A.where((ds.stable == 1) & (ds.A > 0.7), drop=True)        # doctest: +SKIP

  It adds, for convenience (:func:`decorated`), ``regime_name`` (``status_name``, ...): the
  flag meaning of each integer code, so ``ds.where(ds.regime_name == "stable_p1")`` reads as it
  says. Codes stay small integers in the file (``flag_values`` / ``flag_meanings``, no
  ``_FillValue``: a plain ``xr.open_dataset`` keeps them integers too); :func:`code` turns a
  meaning into its value: ``ds.regime == code(ds.regime, "stable_p1")``. The multipliers are
  stored as ``*_re`` / ``*_im`` pairs; :func:`complex_pair` makes them complex. What
  ``open_results`` returns writes back with ``to_netcdf`` and reopens with
  ``open_results(path, require_checksum=False)``.
  A directory of shards is merged by :func:`dsac.study.open_shards` (the merge is the sweep's
  business, not this module's).
* :class:`Tee`: the log of a workflow job, to its log file and optionally stderr (the frame
  of a workflow script is :func:`dsac.study.jobs.job`); :func:`compile_notice`: the one line
  a command or job says when numba compiles the kernels (a cold cache).

This package knows nothing of sweeps or models (it imports only numpy, and xarray and netCDF4
when used). :mod:`.netcdf`'s names are imported when first used (PEP 562): a command that
writes no NetCDF file does not load it.
"""

from importlib import import_module

from .files import (
    NAME_MAX,
    Tee,
    UnreadableFileError,
    _temporary_name,  # noqa: F401 - the name tests check temporaries against
    atomic_path,
    clamp_future_mtimes,
    compile_notice,
    in_chain,
    pid_alive,
    remove_stale_temporaries,
    remove_stale_temporaries_under,
)
from .signals import raise_on_signals, restore_signals

__all__ = ["NAME_MAX", "atomic_path", "remove_stale_temporaries",
           "remove_stale_temporaries_under", "clamp_future_mtimes",
           "write_dataset", "read_dataset", "checksum_problem", "encoding_for",
           "content_checksum",
           "CHECKSUM_ATTR", "CONVENTIONS", "FILE_GROUP", "FILE_ATTRS", "LENGTH_UNIT", "cf_units",
           "UnreadableFileError", "ForeignFileError", "open_results", "decorated",
           "complex_pair", "code", "meanings", "Tee", "compile_notice", "in_chain", "pid_alive",
           "raise_on_signals", "restore_signals"]


def __getattr__(name: str):
    """A name of :mod:`.netcdf` (those in ``__all__`` not imported above), on first use."""
    if name == "netcdf":
        return import_module(f"{__name__}.netcdf")
    if name in __all__:
        globals()[name] = value = getattr(import_module(f"{__name__}.netcdf"), name)
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
