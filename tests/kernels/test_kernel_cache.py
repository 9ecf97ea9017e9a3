"""The kernels' numba cache is verified before it is used (dsac/kernels/cache.py).

Each test copies a warm cache to a folder of its own (``NUMBA_CACHE_DIR``), damages the files of
one kernel (``leap_kernel``, the one ``dsac leap`` loads) and runs ``dsac leap`` in a fresh
process. Without the check a flipped bit gives other numbers or a signal death and a broken
index a traceback on every call; with it, each damage gives the undamaged run's output to the
byte and one line on stderr naming the folder and the file (the kernel is compiled again,
once), or, where the file cannot be deleted, one line and exit 2.
"""

from __future__ import annotations

import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core import caching

from dsac.kernels import cache

pytestmark = pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"),
                                reason="nothing is loaded from numba's cache without the JIT")

LEAP = ["-m", "dsac", "leap", "--theta", "-0.39", "--theta-dot", "0.37", "--json"]
#: the cache folder's name under NUMBA_CACHE_DIR (numba's, for the kernels' directory)
SUBDIR = caching._CacheLocator.get_suitable_cache_subpath(str(cache.HERE / "leap.py"))


def _run(numba_dir: Path, args=LEAP) -> subprocess.CompletedProcess:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(numba_dir))
    return subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True,
                          timeout=600)


@pytest.fixture(scope="module")
def warm(tmp_path_factory) -> tuple[Path, str]:
    """A warm cache (a copy of the package's own, warmed by one ``dsac leap``) and the output
    of ``dsac leap`` with it."""
    from dsac.kernels import leap_kernel

    subprocess.run([sys.executable, *LEAP], capture_output=True, timeout=600, check=True)
    root = tmp_path_factory.mktemp("warm")
    (root / SUBDIR).mkdir()
    for f in Path(leap_kernel._cache.cache_path).glob("*.nb[ic]"):
        shutil.copy2(f, root / SUBDIR / f.name)
    p = _run(root)
    assert p.returncode == 0 and p.stderr == "", p.stderr
    assert '"status": "ok"' in p.stdout
    return root, p.stdout


@pytest.fixture
def numba_dir(warm, tmp_path) -> Path:
    shutil.copytree(warm[0], tmp_path / "numba")
    return tmp_path / "numba"


def _file(numba_dir: Path, kind: str, kernel: str = "leap_kernel") -> Path:
    """A kernel's index (``nbi``) or first data file (``nbc``), by numba's name of this version
    (the package's cache may hold files of other versions too)."""
    from dsac.kernels import leap

    base = getattr(leap, kernel)._cache._impl.filename_base
    return numba_dir / SUBDIR / (f"{base}.1.nbc" if kind == "nbc" else f"{base}.nbi")


def _flip(path: Path, seed: int) -> None:
    """One random bit of the file flipped."""
    b = bytearray(path.read_bytes())
    rng = random.Random(seed)
    b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
    path.write_bytes(bytes(b))


DAMAGES = {
    "nbc truncated": ("nbc", lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]),
                      "digest mismatch"),
    "nbc emptied": ("nbc", lambda p: p.write_bytes(b""), "no digest"),
    "nbi bit flip": ("nbi", lambda p: _flip(p, 4), "digest mismatch"),
    "nbi truncated": ("nbi", lambda p: p.write_bytes(p.read_bytes()[:100]), "digest mismatch"),
    "nbi emptied": ("nbi", lambda p: p.write_bytes(b""), "no digest"),
    "nbi random bytes": ("nbi", lambda p: p.write_bytes(random.Random(5).randbytes(1600)),
                         "no digest"),
    "nbc without its digest": ("nbc", lambda p: p.write_bytes(p.read_bytes()[cache._HEAD:]),
                               "no digest"),
    "nbi without its digest": ("nbi", lambda p: p.write_bytes(
        cache.unseal(p.name, p.read_bytes())), "no digest"),
}


def _one_line(numba_dir: Path, path: Path, why: str) -> list[str]:
    return [f"dsac: kernel cache in {numba_dir / SUBDIR} failed verification ({path.name}: "
            f"{why}); recompiling"]


@pytest.mark.parametrize("seed", [
    *range(1, 4), *(pytest.param(s, marks=pytest.mark.exhaustive) for s in range(4, 41))])
def test_a_flipped_bit_in_the_kernel_is_compiled_again_with_one_line(warm, numba_dir, seed):
    """Reproduces: one random bit of leap_kernel's machine code file flipped (without the
    check, about one flip in four ends in other numbers, a traceback or a signal death).
    ``pytest -m exhaustive``: 40 seeds."""
    path = _file(numba_dir, "nbc")
    _flip(path, seed)
    p = _run(numba_dir)
    assert p.returncode == 0, p.stderr  # never a signal death (returncode < 0), no traceback
    assert p.stdout == warm[1], "other numbers from a damaged cache"
    assert p.stderr.splitlines() == _one_line(numba_dir, path, "digest mismatch")


@pytest.mark.parametrize("damage", DAMAGES)
def test_a_damaged_file_is_compiled_again_with_one_line(warm, numba_dir, damage):
    kind, spoil, why = DAMAGES[damage]
    path = _file(numba_dir, kind)
    spoil(path)
    p = _run(numba_dir)
    assert p.returncode == 0, p.stderr  # never a signal death (returncode < 0), no traceback
    assert p.stdout == warm[1], "other numbers from a damaged cache"
    assert p.stderr.splitlines() == _one_line(numba_dir, path, why)


@pytest.mark.parametrize("kind", ["nbc", "nbi"])
def test_another_kernels_file_copied_in_is_refused(warm, numba_dir, kind):
    """Another kernel's file under leap_kernel's name (each file's digest covers its name)."""
    path = _file(numba_dir, kind)
    shutil.copy(_file(numba_dir, kind, "_phases"), path)
    p = _run(numba_dir)
    assert p.returncode == 0 and p.stdout == warm[1], p.stderr
    assert p.stderr.splitlines() == _one_line(numba_dir, path, "digest mismatch")


def test_the_damage_is_repaired_once(warm, numba_dir):
    """After the one recompilation the cache is whole again: the next process loads it, silent,
    and every file the two processes read is sealed."""
    _flip(_file(numba_dir, "nbc"), 6)
    _file(numba_dir, "nbi").write_bytes(b"")
    first, second = _run(numba_dir), _run(numba_dir)
    assert len(first.stderr.splitlines()) == 1 and first.stdout == warm[1]  # one per folder
    assert second.returncode == 0 and second.stderr == "" and second.stdout == warm[1]
    for kind in ("nbc", "nbi"):
        path = _file(numba_dir, kind)
        cache.unseal(path.name, path.read_bytes())  # raises if the digest is not right


def test_on_a_terminal_too_the_one_line_is_all(warm, numba_dir):
    """On a terminal a compilation also says "compiling kernels (first run only)": not after the
    cache check has said why it compiles."""
    path = _file(numba_dir, "nbc")
    _flip(path, 8)
    master, slave = os.openpty()
    try:
        p = subprocess.run([sys.executable, *LEAP], stdout=subprocess.PIPE, stderr=slave,
                           env=dict(os.environ, NUMBA_CACHE_DIR=str(numba_dir)), timeout=600)
    finally:
        os.close(slave)
    os.set_blocking(master, False)
    tty = b""
    try:
        while chunk := os.read(master, 1 << 16):
            tty += chunk
    except OSError:  # drained (Linux: EIO once the other end is closed)
        pass
    os.close(master)
    assert p.returncode == 0 and p.stdout.decode() == warm[1]
    assert tty.decode().splitlines() == _one_line(numba_dir, path, "digest mismatch")


#: dsac leap in a process whose cache folder is made immutable after the kernels are imported
#: (numba itself skips a folder it cannot write when it imports them)
IMMUTABLE_AFTER_IMPORT = """
import subprocess, sys
import dsac.kernels
from dsac.cli import main
subprocess.run(["chattr", "+i", sys.argv[1]], check=True)
sys.exit(main(sys.argv[2:]))
"""


def test_a_damaged_file_that_cannot_be_deleted_is_one_line_and_exit_2(numba_dir):
    """The folder cannot be written (immutable: root ignores permission bits): the kernel would
    compile again in every process, so the command stops with one line naming the folder."""
    folder = numba_dir / SUBDIR
    probe = numba_dir / "probe"
    probe.mkdir()
    try:
        if subprocess.run(["chattr", "+i", str(probe)], capture_output=True).returncode != 0:
            pytest.skip("chattr +i does not work here (not root, or a filesystem without it)")
    finally:
        subprocess.run(["chattr", "-i", str(probe)], capture_output=True)
    path = _file(numba_dir, "nbc")
    _flip(path, 7)
    try:
        p = _run(numba_dir, ["-c", IMMUTABLE_AFTER_IMPORT, str(folder), *LEAP[2:]])
    finally:
        subprocess.run(["chattr", "-i", str(folder)], check=True)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.splitlines() == [
        f"dsac: error: kernel cache in {folder} failed verification ({path.name}: digest "
        "mismatch) and cannot be rewritten (Operation not permitted): delete it, or set "
        "NUMBA_CACHE_DIR to a writable folder"]


def test_numbas_own_index_of_another_version_is_a_silent_miss(tmp_path):
    """An index numba alone wrote (no seal) of another stamp is stale, as after any kernel
    edit: a miss and no line; numba's index of this version's stamp fails the check."""
    import pickle

    import numba
    from numba.core.serialize import dumps

    f = cache.VerifiedCacheFile(str(tmp_path), "k-1.py311", ("stamp", "digest"))
    index = Path(f._index_path)
    for stamp, result in ((("old", "digest"), {}), (("stamp", "digest"), None)):
        index.write_bytes(pickle.dumps(numba.__version__, protocol=-1)
                          + dumps((stamp, {"key": "k-1.py311.1.nbc"})))
        if result is None:
            with pytest.raises(cache._Unverified, match="no digest"):
                f._load_index()
        else:
            assert f._load_index() == result


def test_a_file_of_another_signature_or_stamp_is_a_miss(tmp_path):
    """A sealed data file is checked against the index key and the stamp it was written for:
    two processes that gave one data name to two signatures load neither's code for the
    other."""
    f = cache.VerifiedCacheFile(str(tmp_path), "k-1.py311", ("stamp", "digest"))
    f.save("key-a", ("payload a",))
    assert f.load("key-a") == ("payload a",)
    f._save_data("k-1.py311.1.nbc", (f._source_stamp, "key-b", ("payload b",)))
    assert f.load("key-a") is None
    f._save_data("k-1.py311.1.nbc", (("other", "digest"), "key-a", ("payload old",)))
    assert f.load("key-a") is None
    f.save("key-a", ("payload a",))
    f.save("key-c", ("payload c",))
    assert (f.load("key-a"), f.load("key-c")) == (("payload a",), ("payload c",))
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "k-1.py311.1.nbc", "k-1.py311.2.nbc", "k-1.py311.nbi"]


#: a writer saving one kernel's entry over and over, or a reader loading it meanwhile
HAMMER = """
import sys
from pathlib import Path
from dsac.kernels.cache import VerifiedCacheFile
f = VerifiedCacheFile(sys.argv[2], "k-1.py311", ("stamp", "digest"))
stop = Path(sys.argv[2]) / "stop"
if sys.argv[1] == "write":
    for i in range(400):
        f.save("key", ("x" * (20000 * (i % 7 + 1)),))
    stop.touch()
else:
    loads = 0
    while not stop.exists():
        data = f.load("key")
        assert data is None or data == ("x" * len(data[0]),) and len(data[0]) % 20000 == 0
        loads += data is not None
    print(loads)
"""


def test_a_reader_never_sees_a_file_being_written(tmp_path):
    """Two processes on one cache at once (``make paper`` and ``dsac study``): a file is written
    whole under another name and renamed, so the reader finds the old or the new entry, never a
    file that fails its check (that would be a line on stderr and a deleted file)."""
    run = [sys.executable, "-c", HAMMER]
    reader = subprocess.Popen([*run, "read", str(tmp_path)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    writer = subprocess.run([*run, "write", str(tmp_path)], capture_output=True, text=True,
                            timeout=120)
    out, err = reader.communicate(timeout=120)
    assert writer.returncode == 0 and writer.stderr == ""
    assert reader.returncode == 0 and err == "" and int(out) > 0


def test_two_processes_repair_one_cache_at_once(warm, numba_dir):
    """Two commands start on one damaged cache together: both give the right numbers, each says
    the one line, or (the other deleted the file first) nothing or the compile notice, one of
    them says the line, and the cache they leave loads silently."""
    path = _file(numba_dir, "nbc")
    _flip(path, 9)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(numba_dir))
    procs = [subprocess.Popen([sys.executable, *LEAP], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    said = []
    for p in procs:
        out, err = p.communicate(timeout=600)
        assert p.returncode == 0 and out == warm[1], err
        lines = err.splitlines()
        assert lines in ([], [cache.NOTICE], _one_line(numba_dir, path, "digest mismatch"))
        said += [line for line in lines if line != cache.NOTICE]
    assert said
    third = _run(numba_dir)
    assert third.returncode == 0 and third.stderr == "" and third.stdout == warm[1]
