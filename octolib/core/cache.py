"""Expensive results cached in ``data/``, keyed by a hash of their configuration.

(One module of about 700 lines on purpose: keys, entries, atomic writes, locks and healing
are one protocol whose invariants, below, each function relies on; tests patch its
internals by name, e.g. ``cache._pid_alive``.)

Each entry is ``data/<name>-<hash12>.<ext>`` with a provenance sidecar
``data/<name>-<hash12>.json`` (configuration, hash, code version, library versions, commit,
time). The hash covers the configuration *and* the version of the code that computes the
result (:func:`code_version`): the sha256 of the sources of every module the computing system
depends on, followed through the import graph and leaving out the modules declared
presentation-only (:mod:`octolib.core.codehash`). A result is therefore never reused after the
code behind it changed. :func:`used_keys` lists the entries this process read or wrote, for
the claims tables' provenance.

Durability and healing: files are written to a temporary name of their own (host, process
and a random token: :func:`temporary_name`), fsynced, renamed by the process that wrote them
and their folder fsynced (:func:`write_atomic`), so a crash never leaves a half-written
result behind; temporaries whose writer is gone are removed when a process first locks an
entry of the folder (:func:`clean_temporaries`). The sidecar records the entry's name, key,
kind (extension), configuration and code version, and the file's sha256, size and row count
(rows of a table, shapes of arrays). :meth:`Entry.check` runs before anything reads the
file: a sidecar of another entry (a swapped or copied pair), a file whose size or sha256 is
not the sidecar's, and a directory, link or special file in place of the file or its sidecar
(moved aside to ``data/.aside/``, which keeps the :data:`ASIDE_MAX_COUNT` newest for
:data:`ASIDE_MAX_AGE_S` at most: :func:`prune_aside`) are refused;
:func:`frame`/:func:`arrays` check the rows/shapes after reading. A refused entry is
reported in one line on stderr (which entry, what is wrong), removed and recomputed; it is
never returned and never fatal.

What this guarantees: integrity against damage (truncation, bit rot, a crash mid-write) and
mix-ups (files copied, renamed or swapped between entries, stale temporaries). It does not
authenticate: someone who can write ``data/`` can craft a file with a consistent sidecar,
and it is then used. The readers never run code from a cached file (``torch.load(
weights_only=True)``, ``np.load(allow_pickle=False)``, parquet), so such a file can give
wrong numbers but cannot run anything.

Concurrency: every entry has a lock (:meth:`Entry.lock`, a ``filelock`` file in
``data/.locks/``) held while it is checked, read, computed and written, so two processes on
one data folder never see each other's half-made entries: the second waits (saying so in one
line) and then reads what the first computed. A data folder that is read-only is used
without locks (nobody can write it, so nobody makes an entry there): every cached result is
read from it, and only a result that must be computed (or a damaged entry that must be
replaced) stops the run, with one line (:class:`ReadOnlyData`).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
import socket
import stat
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Iterator, cast

import filelock
import numpy as np
import pandas as pd
import pyarrow.parquet as pq

import octolib
from octolib.core import paths
from octolib.core.provenance import git_state, versions


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        return float(obj)
    if hasattr(obj, "__dataclass_fields__"):
        return _jsonable(asdict(obj))
    if isinstance(obj, (str, int, bool)) or obj is None:
        return obj
    raise TypeError(
        f"configuration value {obj!r} ({type(obj).__name__}) cannot be hashed; "
        "use numbers, strings, lists, dicts or dataclasses"
    )


_versions: dict[str, str] = {}
_used: dict[str, str] = {}
_healed: list[str] = []  # one line per damaged entry found by this process (for tests)


def report_damage(what: str, problem: str, then: str = "recomputing it") -> None:
    """One line on stderr: which cached file is damaged, what is wrong and what happens now
    (by default: it is recomputed)."""
    from octolib.core.progress import message

    line = f"octolib cache: {what}: {problem}; {then}"
    _healed.append(line)
    message(line)  # stderr, and the runner's terminal and summary


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (no-op where directories cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname()) or "host"


# .<target name>.<host>.<pid>.<token>.tmp, and the pre-issue-29 <target name>.tmp<pid>
_TEMPORARY = re.compile(
    r"^\.(?P<target>.+)\.(?P<host>[A-Za-z0-9-]+)\.(?P<pid>\d+)\.[0-9a-f]{8}\.tmp$"
)
_OLD_TEMPORARY = re.compile(r"^(?P<target>.+)\.tmp(?P<pid>\d+)$")
STALE_ELSEWHERE_S = 24 * 3600  # a temporary of another host's process is stale after a day


def temporary_name(path: Path) -> Path:
    """A name beside ``path`` that no other process (nor thread) uses: host, pid and a random
    token; only the process that made it writes it and renames it to ``path``."""
    path = Path(path)
    return path.with_name(f".{path.name}.{_host()}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # alive, another user's
        return True
    return True


def clean_temporaries(folder: Path) -> list[Path]:
    """Remove the temporaries in ``folder`` whose writer is gone (a process of this host that
    no longer runs, or one of another host older than :data:`STALE_ELSEWHERE_S`); returns
    them. A temporary of a running writer is left alone."""
    removed: list[Path] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _TEMPORARY.match(name)
        old = None if m else _OLD_TEMPORARY.match(name)
        hit = m or old
        if hit is None:
            continue
        f = Path(folder) / name
        try:
            st = f.lstat()
        except OSError:
            continue
        if m and m["host"] != _host():
            stale = time.time() - st.st_mtime > STALE_ELSEWHERE_S
        else:
            stale = not _pid_alive(int(hit["pid"]))
        if stale and not stat.S_ISDIR(st.st_mode):
            try:
                f.unlink(missing_ok=True)
            except OSError:  # a folder where nothing can be removed: left as it is
                continue
            removed.append(f)
    return removed


def write_atomic(path: Path, write: Callable[[Path], object]) -> Path:
    """``write(tmp)`` to a :func:`temporary_name` beside ``path``, fsync it, rename it to
    ``path`` and fsync the folder: after a crash ``path`` is either the old file or the
    complete new one."""
    path = Path(path)
    tmp = temporary_name(path)
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)
    return path


class CacheError(OSError):
    """An entry that can be neither used nor moved out of the way (one line)."""


class ReadOnlyData(CacheError):
    """Something must be written into a read-only data folder (one line saying what)."""


_writable: set[str] = set()  # folders seen writable by this process


def writable(folder: Path) -> bool:
    """Whether a file can be made in ``folder`` (made if missing): tried, not guessed from
    permissions (root, ACLs, a read-only mount). A folder seen writable is not tried again."""
    import tempfile

    folder = Path(folder)
    if str(folder) in _writable:
        return True
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".octolib-write-test-"):
            pass
    except OSError:
        return False
    _writable.add(str(folder))
    return True


def require_writable(what: str) -> None:
    """:class:`ReadOnlyData` when the data folder is read-only: ``what`` (an entry, a sweep)
    is not cached there and cannot be computed and kept; called before computing it."""
    data = paths.data_dir()
    if not writable(data):
        raise ReadOnlyData(
            f"octolib cache: {what} is not cached in {data}, which is read-only; make it "
            "writable or set OCTOLIB_DATA to a writable copy of it to compute it"
        )


def odd_file(path: Path) -> str | None:
    """What ``path`` is when it exists but is not a regular file (a directory, a symbolic
    link, a FIFO, a socket, a device), else None."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return None
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a directory"
    return "a special file (FIFO, socket or device)"


def move_aside(path: Path) -> Path:
    """Move ``path`` (whatever it is) into ``data/.aside/`` of its folder, under a name of
    its own; returns where it went. :class:`CacheError` when it cannot be moved."""
    path = Path(path)
    aside = path.parent / ".aside"
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S")
    target = aside / f"{path.name}.{stamp}.{os.getpid()}.{os.urandom(2).hex()}"
    try:
        if os.path.lexists(aside) and (aside.is_symlink() or not aside.is_dir()):
            raise FileExistsError(f"{aside} is not a folder")
        aside.mkdir(exist_ok=True)
        os.rename(path, target)
    except OSError as err:
        raise CacheError(
            f"octolib cache: {path} is {odd_file(path) or 'in the way'} and cannot be moved "
            f"aside ({type(err).__name__}: {err}); remove it by hand"
        ) from None
    prune_aside(aside, keep=target)
    return target


_ASIDE_STAMP = re.compile(r"\.(\d{8}T\d{6})\.\d+\.[0-9a-f]{4}$")
ASIDE_MAX_AGE_S = 30 * 24 * 3600  # what was moved aside is kept 30 days ...
ASIDE_MAX_COUNT = 50  # ... and the 50 newest at most


def prune_aside(
    aside: Path,
    max_age_s: float = ASIDE_MAX_AGE_S,
    max_count: int = ASIDE_MAX_COUNT,
    keep: Path | None = None,
) -> list[Path]:
    """Remove from ``aside`` (a ``data/.aside/``) what was moved there more than
    ``max_age_s`` ago and all but the ``max_count`` newest (by the time it was moved aside,
    the UTC stamp :func:`move_aside` puts in its name; else its modification time), never
    ``keep``; returns what was removed. A directory is removed with its content, a link or
    special file as such (never followed); what cannot be removed is left."""
    import shutil

    try:
        found = []
        for name in os.listdir(aside):
            p = Path(aside) / name
            m = _ASIDE_STAMP.search(name)
            try:
                when = (
                    datetime.strptime(m[1], "%Y%m%dT%H%M%S")
                    .replace(tzinfo=timezone.utc)
                    .timestamp()
                    if m
                    else os.lstat(p).st_mtime
                )
            except (OSError, ValueError):
                continue
            found.append((when, p))
    except OSError:
        return []
    found.sort(reverse=True)  # newest first
    now = time.time()
    removed = []
    for rank, (when, p) in enumerate(found):
        if p == keep or (rank < max_count and now - when <= max_age_s):
            continue
        try:
            if stat.S_ISDIR(os.lstat(p).st_mode):
                shutil.rmtree(p)
            else:
                p.unlink()
        except OSError:
            continue
        removed.append(p)
    return removed


_locks: dict[str, Any] = {}
_cleaned: set[str] = set()
_waited: dict[str, float] = {}  # lock file -> seconds this process waited for it last


@contextmanager
def locked(lock_file: Path, what: str) -> Iterator[None]:
    """Hold the inter-process lock ``lock_file`` (``filelock``; re-entrant in this thread)
    while the block runs. When another process holds it, one line on stderr says so and
    this one waits. A folder where no lock can be made (read-only) is used unlocked."""
    lock_file = Path(lock_file)
    folder = lock_file.parent
    if not writable(folder.parent):  # a read-only data folder: nobody makes entries there
        yield
        return
    try:
        if os.path.lexists(folder) and not folder.is_dir():
            move_aside(folder)
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        yield
        return
    data = str(folder.parent)
    if data not in _cleaned:  # the first lock of a data folder in this process
        _cleaned.add(data)
        clean_temporaries(folder.parent)
        prune_aside(folder.parent / ".aside")
    lock = _locks.get(str(lock_file))
    if lock is None:
        lock = _locks[str(lock_file)] = filelock.FileLock(lock_file)
    try:
        try:
            lock.acquire(timeout=0)
        except filelock.Timeout:
            from octolib.core.progress import message

            message(
                f"octolib cache: {what} is being made by another process; waiting for it "
                f"(lock {lock_file})"
            )
            t0 = time.perf_counter()
            lock.acquire()
            _waited[str(lock_file)] = time.perf_counter() - t0
    except OSError:  # a folder where no lock file can be made
        yield
        return
    try:
        yield
    finally:
        lock.release()
        if not lock.is_locked:  # the outermost hold ends: its wait is no longer news
            _waited.pop(str(lock_file), None)


def describe_file(path: Path) -> dict:
    """``sha256``, ``bytes`` and, where the format has them, ``rows`` (parquet) or ``shapes``
    (npz) of a file: what the sidecar records and :meth:`Entry.check` compares."""
    path = Path(path)
    out: dict = {"sha256": sha256_file(path), "bytes": path.stat().st_size}
    if path.suffix == ".parquet":
        out["rows"] = int(pq.ParquetFile(path).metadata.num_rows)
    elif path.suffix == ".npz":
        with np.load(path) as z:
            out["shapes"] = {k: list(z[k].shape) for k in z.files}
    return out


def code_version(system: str) -> str:
    """12-hex-digit sha256 of the code behind ``system`` (a robot's name, or ``all``):
    :func:`octolib.core.codehash.code_version`, computed once per process."""
    if system not in _versions:
        from octolib.core import codehash

        _versions[system] = codehash.code_version(system)
    return _versions[system]


def module_system(module: str) -> str | None:
    """The system keying results computed by ``module``'s functions
    (:func:`octolib.core.codehash.module_system`): a robot's scope (``octolib.snake.grid`` ->
    ``snake:grid``), a robot (``octolib.biped.walking`` -> ``biped``), or None."""
    from octolib.core import codehash

    return codehash.module_system(module)


def system_of(fn: Any) -> str:
    """The system whose code computes ``fn``: that of the module that defines it
    (:func:`module_system`), else ``all`` (a test's or an imported script's function), and
    ``__main__`` for a function of a notebook or a running script, which :func:`entry` refuses
    without an explicit ``system``: its code is not in any file the key could hash."""
    module = getattr(fn, "__module__", "") or ""
    if module == "__main__":
        return "__main__"
    return module_system(module) or "all"


def used_keys() -> dict[str, str]:
    """``{entry file stem: code version}`` of every entry this process read or wrote."""
    return dict(sorted(_used.items()))


def config_hash(config: dict) -> str:
    """Stable 12-hex-digit hash of a JSON-able configuration."""
    text = json.dumps(_jsonable(config), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Entry:
    """One cached result: ``name``, its ``config``, file extension ``ext`` and ``system``, whose
    :func:`code_version` is part of the key."""

    name: str
    config: dict
    ext: str
    system: str = "all"

    @property
    def key(self) -> str:
        return config_hash({"config": self.config, "code": code_version(self.system)})

    @property
    def path(self) -> Path:
        return paths.data_dir() / f"{self.name}-{self.key}.{self.ext}"

    @property
    def sidecar(self) -> Path:
        return self.path.with_suffix(".json")

    def lock(self):
        """The inter-process lock of this entry (:func:`locked`): held while it is checked,
        read, computed (:func:`frame`, :func:`arrays`) and written."""
        return locked(self._lock_file, self.label)

    @property
    def _lock_file(self) -> Path:
        return paths.data_dir() / ".locks" / f"{self.path.stem}.lock"

    @property
    def label(self) -> str:
        return f"{self.name} ({self.path.name})"

    def exists(self) -> bool:
        """True when the file and its sidecar are on disk, the sidecar is this entry's and
        the file's sha256 and size are the sidecar's (:meth:`check`); a refused entry is
        reported (:func:`report_damage`), removed or moved aside, and False returned, so
        the caller recomputes it."""
        with self.lock():
            if not (os.path.lexists(self.path) or os.path.lexists(self.sidecar)):
                return False
            problem = self.check()
            if problem is not None:
                self.discard(problem)
                return False
            self.mark_used()
            return True

    def check(self) -> str | None:
        """None when the entry is whole and its sidecar is its own, else what is wrong with
        it (one phrase). Never opens anything but regular files."""
        for what, p in (("the file", self.path), ("the sidecar", self.sidecar)):
            odd = odd_file(p)
            if odd is not None:
                return f"{what} {p.name} is {odd}, not a cache file"
        if not self.path.exists():
            return "the sidecar has no data file"
        if not self.sidecar.exists():
            return "no sidecar (an unfinished write)"
        try:
            meta = json.loads(self.sidecar.read_text())
            want_sha, want_bytes = meta["sha256"], int(meta["bytes"])
        except (OSError, ValueError, KeyError, TypeError) as err:
            return f"sidecar unreadable or without a checksum ({type(err).__name__})"
        foreign = self._foreign(meta)
        if foreign is not None:
            return foreign
        try:
            size = self.path.stat().st_size
            if size != want_bytes:
                return f"{size} bytes, the sidecar says {want_bytes}"
            sha = sha256_file(self.path)
        except OSError as err:
            return f"cannot be read ({type(err).__name__})"
        if sha != want_sha:
            return f"sha256 {sha[:12]}, the sidecar says {str(want_sha)[:12]}"
        return None

    def _foreign(self, meta: dict) -> str | None:
        """What says that the sidecar ``meta`` is not this entry's (None when it is)."""
        owner = (meta.get("name"), meta.get("hash"), meta.get("kind"))
        if owner != (self.name, self.key, self.ext):
            return (
                f"its sidecar is entry {owner[0]}-{owner[1]}.{owner[2]}'s, not this one's "
                "(a swapped or copied file and sidecar)"
            )
        same_config = json.dumps(meta.get("config"), sort_keys=True) == json.dumps(
            _jsonable(self.config), sort_keys=True
        )  # as JSON text, so that a NaN in a configuration equals itself
        if not same_config or meta.get("code_version") != code_version(self.system):
            return "its sidecar's configuration or code version is not this entry's"
        return None

    def discard(self, problem: str) -> None:
        """Report ``problem`` and remove the entry's files (a directory, link or special file
        is moved aside to ``data/.aside/``, never deleted), so it is recomputed."""
        try:
            moved = self._clear()
        except (OSError, CacheError) as err:
            if writable(paths.data_dir()):
                raise
            raise ReadOnlyData(
                f"octolib cache: {self.label}: {problem}; the data folder {paths.data_dir()} "
                f"is read-only, so it can be neither removed nor recomputed "
                f"({type(err).__name__}); make it writable or restore the entry"
            ) from None
        if moved:
            problem += "; moved aside to " + ", ".join(str(m) for m in moved)
        report_damage(self.label, problem)

    def _clear(self) -> list[Path]:
        """Remove the file and sidecar; move aside what is not a regular file."""
        moved = []
        for p in (self.path, self.sidecar):
            if odd_file(p) is not None:
                moved.append(move_aside(p))
            else:
                p.unlink(missing_ok=True)
        return moved

    def load(
        self, read: Callable[[Path], Any], check: Callable[[Any, dict], str | None] | None = None
    ) -> Any | None:
        """``read(path)`` of a whole entry, or None (the entry is then recomputed) when it is
        missing, refused by :meth:`check`, cannot be read, or ``check(value, sidecar)`` names a
        problem."""
        with self.lock():
            if not self.exists():
                return None
            try:
                value = read(self.path)
                problem = check(value, self.provenance()) if check else None
            except Exception as err:  # unreadable despite its checksum
                first = (str(err).splitlines() or [""])[0][:120]
                problem = f"cannot be read ({type(err).__name__}: {first})"
            if problem is not None:
                self.discard(problem)
                return None
            waited = _waited.pop(str(self._lock_file), None)
            if waited is not None:
                from octolib.core.progress import message

                message(
                    f"octolib cache: {self.label}: read after waiting {waited:.0f} s for the "
                    "process that made it (not computed by this one)"
                )
            return value

    def mark_used(self) -> None:
        _used[self.path.stem] = code_version(self.system)

    def provenance(self) -> dict:
        return json.loads(self.sidecar.read_text())

    def commit(self, write: Callable[[Path], None], extra: dict | None = None) -> Path:
        """Write the result with ``write(tmp_path)``, then the sidecar, both atomically, under
        the entry's lock."""
        with self.lock():
            return self._commit(write, extra)

    def _commit(self, write: Callable[[Path], None], extra: dict | None) -> Path:
        require_writable(self.label)
        if odd_file(self.path) or odd_file(self.sidecar):
            self.discard("a directory, link or special file was in its place")
        self.sidecar.unlink(missing_ok=True)  # a data file without its sidecar is not whole
        write_atomic(self.path, write)
        commit, dirty = git_state()
        meta = {
            "name": self.name,
            "hash": self.key,
            "kind": self.ext,
            "config": _jsonable(self.config),
            "system": self.system,
            "code_version": code_version(self.system),
            "octolib": octolib.__version__,
            "commit": commit,
            "dirty": dirty,
            "versions": versions(),
            "written_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            **(_jsonable(extra) if extra else {}),
            **describe_file(self.path),
        }
        meta.update(name=self.name, hash=self.key, kind=self.ext)  # whatever ``extra`` says
        text = json.dumps(meta, indent=2) + "\n"
        write_atomic(self.sidecar, lambda p: p.write_text(text))
        self.mark_used()
        return self.path


def entry(name: str, config: dict, ext: str, system: str | None = None) -> Entry:
    """The cache entry of ``name`` at ``config``. ``system`` names whose code computes it (a
    robot, a scope, ``all``, or an octolib module name such as ``__name__``); ``all`` when
    not given; ``__main__`` is refused (``ValueError``: see :func:`system_of`)."""
    if not name.replace("_", "").isalnum():
        raise ValueError(f"cache name {name!r} must be letters, digits and underscores")
    if system == "__main__":
        raise ValueError(
            f"cache entry {name!r}: its compute function is defined in __main__ (a notebook or "
            "a running script), whose code no key can cover; pass system= naming the robot "
            'whose code computes it (e.g. system="snake") or move the function into octolib'
        )
    if system and system.startswith("octolib."):
        system = module_system(system) or "all"
    system = system or "all"
    code_version(system)  # validates the name
    return Entry(name, dict(config), ext, system)


def frame(
    name: str, config: dict, compute: Callable[[], pd.DataFrame], system: str | None = None
) -> pd.DataFrame:
    """A DataFrame from ``data/`` if this configuration was computed before by the same code,
    else computed now; keyed on the code of ``system``, by default that of ``compute``'s
    module (:func:`system_of`)."""
    e = entry(name, config, "parquet", system or system_of(compute))
    with e.lock():  # another process computing it: wait, then read its result
        cached = e.load(pd.read_parquet, rows_match)
        if cached is not None:
            return cached
        require_writable(e.label)
        df = compute()
        if not isinstance(df, pd.DataFrame):
            raise TypeError(
                f"compute for {name!r} returned {type(df).__name__}, expected a DataFrame"
            )
        e.commit(lambda p: df.to_parquet(p, index=False))
        return df


def arrays(
    name: str, config: dict, compute: Callable[[], dict[str, np.ndarray]], system: str | None = None
) -> dict[str, np.ndarray]:
    """A dict of numpy arrays (``.npz``) from ``data/``, or computed now and stored."""
    e = entry(name, config, "npz", system or system_of(compute))
    with e.lock():
        cached = e.load(_read_npz, _shapes_match)
        if cached is not None:
            return cached
        require_writable(e.label)
        out = compute()

        def write(p: Path) -> None:
            with open(p, "wb") as f:
                # savez's stubs type **kwds as if one could be its allow_pickle flag
                np.savez(f, **cast("dict[str, Any]", out))

        e.commit(write)
        return out


def rows_match(df: pd.DataFrame, meta: dict) -> str | None:
    """A table's row count against its sidecar's."""
    if len(df) != meta.get("rows"):
        return f"{len(df)} rows, the sidecar says {meta.get('rows')}"
    return None


def _read_npz(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _shapes_match(arrays: dict[str, np.ndarray], meta: dict) -> str | None:
    shapes = {k: list(v.shape) for k, v in arrays.items()}
    if shapes != meta.get("shapes"):
        return f"arrays {shapes}, the sidecar says {meta.get('shapes')}"
    return None
