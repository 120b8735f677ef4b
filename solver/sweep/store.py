"""The SQLite result store of a parameter sweep: one row per grid point, committed as it completes.

A sweep killed at any moment (even SIGKILL) loses only the points in flight; rerunning it with the
same store resumes from the points already there. The store refuses to mix sweeps: opening it for
a sweep whose identity (model, code generation, parameters, grid, quantities, method) differs from
the stored one raises `StoreMismatch` and leaves the file untouched. It also refuses a damaged file
(SQLite's quick check) and, before any computation, a store it could not write to.

Several sweeps may run on one store at once and share its points: a sweep claims a few points in
the ``claims`` table before it computes them, and skips the points another live sweep has claimed.
The claims of a process that died are taken over.

Layout: ``meta(key, value)`` with JSON values, ``points(key, idx, params, results, status, message,
seconds, model_sha256, parameters_sha256, finished_at)`` with params and results as JSON text,
``claims(key, owner, host, pid, started, claimed_at)``.
"""

import json
import os
import shutil
import socket
import sqlite3
import tempfile
import time
import uuid
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

from railsim.errors import RailsimInputError, RailsimOutputError
from railsim.output import plain_file_mode

FORMAT = "railsim-sweep-1"
IDENTITY_KEYS = ("model_sha256", "codegen_sha256", "parameter_set", "base_parameters_sha256",
                 "parameters", "grid", "log", "quantities", "method")

_CLAIMS_TABLE = ("CREATE TABLE IF NOT EXISTS claims (key TEXT PRIMARY KEY, owner TEXT, host TEXT, pid INTEGER, "
                 "started TEXT, claimed_at REAL)")
_TABLES = (
    "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)",
    "CREATE TABLE points (key TEXT PRIMARY KEY, idx INTEGER, params TEXT, results TEXT, status TEXT, "
    "message TEXT, seconds REAL, model_sha256 TEXT, parameters_sha256 TEXT, finished_at TEXT)",
    _CLAIMS_TABLE,
)
_COLUMNS = ("key", "idx", "params", "results", "status", "message", "seconds", "model_sha256",
            "parameters_sha256", "finished_at")
_STATUSES = ("ok", "failed")
_TIMEOUT = 30.0  # [s] to wait for a lock held by another process (a reader during a checkpoint)
CLAIM_STALE_SECONDS = 600.0  # [s] a claim of another machine not refreshed for this long is taken over
_MISSING = object()
_OPEN_HINT = "give another store file"
_READ_HINT = "check the file name"


class StoreMismatch(RailsimInputError):
    """The store file belongs to another sweep or model version.

    Attributes
    ----------
    path : Path
    differences : list of str
        One line per differing identity key: ``"grid.V: stored [...], now [...]"``.
    count : int
        Points in the store.
    """

    def __init__(self, path, differences, count):
        self.path, self.differences, self.count = Path(path), list(differences), count
        points = f"{count} point" + ("" if count == 1 else "s")
        super().__init__("\n".join([f"sweep store '{path}' belongs to another sweep or model version:",
                                    *(f"  - {d}" for d in self.differences),
                                    f"open it with restart=True to discard its {points} and start anew, "
                                    "or give another store file"]), "store")

    def __reduce__(self):
        return type(self), (self.path, self.differences, self.count)


class Store:
    """An open sweep store; use `Store.open` (to run a sweep) or `Store.read` (to export or plot).

    Usable as a context manager, which closes it.
    """

    def __init__(self, connection, path, readonly=False):
        self._connection = connection
        self.path = Path(path)
        self.readonly = readonly
        self._owner = uuid.uuid4().hex  # this Store's claims

    @staticmethod
    def check(path, meta, restart=False):
        """Check, writing nothing, that `Store.open` would succeed: the store can be written and,
        when it exists, is a sound store of this sweep.

        Raises
        ------
        RailsimOutputError
            If the folder or the file cannot be written.
        StoreMismatch, RailsimInputError
            As `Store.open`.
        """
        path = Path(path)
        _check_identity_keys(meta)
        check_writable(path)
        if path.exists():
            stored, count = _inspect(path, _OPEN_HINT)
            differences = _differences(stored, meta)
            if differences and not restart:
                raise StoreMismatch(path, differences, count)

    @classmethod
    def open(cls, path, meta, restart=False):
        """Open or create the store at ``path`` for the sweep described by ``meta``.

        Creation is atomic: of several processes creating the same store at once, one makes it and
        the others open it.

        Parameters
        ----------
        path : str or Path
        meta : dict
            JSON-able; holds at least every key of `IDENTITY_KEYS`, plus anything else (e.g.
            ``"created"``). A new store records all of it; an existing one keeps its own.
        restart : bool
            Discard the points and the meta of an existing store (of any sweep) and start anew.

        Returns
        -------
        Store

        Raises
        ------
        StoreMismatch
            If an existing store was made for a different sweep (and ``restart`` is false).
        RailsimOutputError
            If the folder or the file cannot be written.
        RailsimInputError
            If the folder does not exist, or the file is not a railsim sweep store or is damaged.
        """
        path = Path(path)
        existed = path.exists()
        Store.check(path, meta, restart)
        created = False if existed else _create(path, meta)
        if not (existed or created):
            # Made by another process since the check: the same checks on what is there.
            stored, count = _inspect(path, _OPEN_HINT)
            differences = _differences(stored, meta)
            if differences and not restart:
                raise StoreMismatch(path, differences, count)
        with _writing(path):
            connection = _connect(path)
            connection.execute(_CLAIMS_TABLE)  # stores made before claims existed
            if restart and existed:
                with _transaction(connection):
                    for table in ("points", "meta", "claims"):
                        connection.execute(f"DELETE FROM {table}")
                    _write_meta(connection, meta)
        store = cls(connection, path)
        # Another process may have restarted the store since the check.
        differences = _differences(store.meta, meta)
        if differences:
            count = store.count()
            store.close()
            raise StoreMismatch(path, differences, count)
        return store

    @classmethod
    def read(cls, path):
        """Open an existing store read-only (for export or plots), whatever sweep made it.

        Works on a file or folder the user cannot write, and creates no file: a store with no
        pending ``-wal`` file is read as immutable; one a live sweep is writing is read through
        the sweep's own ``-wal`` and ``-shm`` files; one with a ``-wal`` left by a killed sweep in
        a folder that cannot be written is read from a private copy.

        Raises
        ------
        RailsimInputError
            If the file does not exist, or is not a railsim sweep store, or is damaged.
        """
        path = Path(path)
        if not path.exists():
            raise RailsimInputError(f"sweep store '{path}' does not exist; check the name or run the sweep first")
        connection = _reader(path)
        try:
            _check_store(connection, path, _READ_HINT)
        except BaseException:
            connection.close()
            raise
        return cls(connection, path, readonly=True)

    @property
    def meta(self):
        """The stored meta as a dict (values parsed from JSON), including ``"format"``."""
        return _read_meta(self._connection)

    def done_keys(self):
        """The set of keys of the points already stored."""
        return {key for (key,) in self._connection.execute("SELECT key FROM points")}

    def add(self, row):
        """Store one point and commit it.

        Parameters
        ----------
        row : dict
            ``key`` (str), ``index`` (int), ``params`` ({name: float}), ``results`` ({name: float or
            None}), ``status`` ("ok" or "failed"), ``message`` (str), ``seconds`` (float),
            ``model_sha256``, ``parameters_sha256`` (str). Any ``finished_at`` is replaced by now.

        Returns
        -------
        bool
            False, and nothing changed, if a point with this key is already stored.
        """
        return self.add_rows([row])[0]

    def add_rows(self, rows):
        """Store several points in one transaction, and drop this store's claims on them.

        Returns
        -------
        list of bool
            For each row, False if a point with its key was already stored (that row is ignored).

        Raises
        ------
        RailsimOutputError
            If the store cannot be written (a full disk, a file made read-only meanwhile).
        """
        if self.readonly:
            raise RuntimeError(f"sweep store '{self.path}' was opened with Store.read; it cannot add points")
        values = [_row_values(row) for row in rows]
        insert = (f"INSERT OR IGNORE INTO points ({', '.join(_COLUMNS)}) "
                  f"VALUES ({', '.join('?' * len(_COLUMNS))})")
        added = []
        with _writing(self.path), _transaction(self._connection):
            for value in values:
                added.append(self._connection.execute(insert, value).rowcount == 1)
            self._connection.executemany("DELETE FROM claims WHERE key = ? AND owner = ?",
                                         [(value[0], self._owner) for value in values])
        return added

    def claim(self, queue, count):
        """Claim up to ``count`` points for this process, taken from the front of ``queue``.

        Parameters
        ----------
        queue : collections.deque of str
            Keys not yet stored, in the order to compute them; claimed and unavailable keys are
            removed from it.
        count : int

        Returns
        -------
        claimed : list of str
            Keys now claimed by this store; compute them and `add_rows` them.
        elsewhere : list of str
            Keys already claimed by another live sweep.
        stored : list of str
            Keys another sweep has stored since ``queue`` was made.
        """
        claimed, elsewhere, stored = [], [], []
        me = _process_identity()
        with _writing(self.path), _transaction(self._connection):
            self._drop_stale_claims()
            while queue and len(claimed) < count:
                key = queue.popleft()
                if self._connection.execute("SELECT 1 FROM points WHERE key = ?", (key,)).fetchone():
                    stored.append(key)
                elif self._connection.execute("SELECT 1 FROM claims WHERE key = ?", (key,)).fetchone():
                    elsewhere.append(key)
                else:
                    self._connection.execute("INSERT INTO claims VALUES (?, ?, ?, ?, ?, ?)",
                                             (key, self._owner, *me, time.time()))
                    claimed.append(key)
        return claimed, elsewhere, stored

    def claimed_elsewhere(self, keys):
        """Which of ``keys`` are stored, and which are still claimed by other live sweeps.

        Claims of dead processes are dropped first, so a key in neither set is free to claim.

        Returns
        -------
        stored, claimed : set of str
        """
        with _writing(self.path), _transaction(self._connection):
            self._drop_stale_claims()
            claimed = {key for (key,) in self._connection.execute("SELECT key FROM claims WHERE owner != ?",
                                                                   (self._owner,))}
        return set(keys) & self.done_keys(), set(keys) & claimed

    def refresh_claims(self):
        """Mark this store's claims as alive now (other machines take over claims left stale)."""
        with _writing(self.path):
            self._connection.execute("UPDATE claims SET claimed_at = ? WHERE owner = ?", (time.time(), self._owner))

    def release_claims(self):
        """Drop every claim of this store (the points it will not compute after all)."""
        if not self.readonly:
            with _writing(self.path):
                self._connection.execute("DELETE FROM claims WHERE owner = ?", (self._owner,))

    def _drop_stale_claims(self):
        host = socket.gethostname()
        dead = [owner for owner, claim_host, pid, started, at in self._connection.execute(
                    "SELECT DISTINCT owner, host, pid, started, MAX(claimed_at) FROM claims GROUP BY owner")
                if owner != self._owner and not _claimer_alive(host, claim_host, pid, started, at)]
        self._connection.executemany("DELETE FROM claims WHERE owner = ?", [(owner,) for owner in dead])

    def rows(self):
        """All points as dicts (the keys `add` takes, plus ``finished_at``), ordered by ``index``."""
        cursor = self._connection.execute(f"SELECT {', '.join(_COLUMNS)} FROM points ORDER BY idx, key")
        return [_row(values) for values in cursor]

    def count(self):
        """The number of points stored."""
        return self._connection.execute("SELECT COUNT(*) FROM points").fetchone()[0]

    def close(self):
        """Close the connection (again is harmless)."""
        self._connection.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    def __repr__(self):
        return f"Store('{self.path}'{', read-only' if self.readonly else ''})"


def check_writable(path):
    """Check, by trying, that a sweep could write the store at ``path`` (made or not).

    Tries to create a file in the folder (SQLite's ``-wal`` and ``-shm`` files go there) and,
    when the store exists, to open it and its ``-wal``/``-shm`` files for writing. Permission bits
    are not enough: the superuser passes them on an immutable file or a read-only file system.

    Raises
    ------
    RailsimInputError
        If the folder does not exist or ``path`` is a folder.
    RailsimOutputError
        If the folder or one of the files cannot be written.
    """
    path = Path(path)
    if path.is_dir():
        raise RailsimInputError(f"sweep store '{path}' is a folder; give a file name")
    folder = path.parent
    if not folder.is_dir():
        raise RailsimInputError(f"sweep store '{path}': folder '{folder}' does not exist; create it first")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".probe")
    except OSError as exc:
        raise RailsimOutputError(f"sweep store '{path}': cannot write in folder '{folder}' ({exc.strerror}); "
                                 "give a store file in a folder you can write") from None
    os.close(fd)
    os.unlink(probe)
    for file in (path, Path(f"{path}-wal"), Path(f"{path}-shm")):
        if not file.exists():
            continue
        try:
            os.close(os.open(file, os.O_RDWR))
        except OSError as exc:
            raise RailsimOutputError(f"sweep store '{path}': '{file}' cannot be written ({exc.strerror}); "
                                     "make it writable, or give another store file "
                                     "(a read-only store can still be exported and plotted)") from None


def _check_identity_keys(meta):
    lacking = [k for k in IDENTITY_KEYS if k not in meta]
    if lacking:
        raise ValueError(f"sweep meta lacks the identity keys {', '.join(lacking)}")


def _connect(path):
    """A read-write connection in autocommit mode, WAL journal, synchronous=NORMAL.

    WAL with synchronous=NORMAL keeps every committed point through a killed process (only a power
    loss or OS crash may drop the last few) and never leaves the file corrupt.
    """
    connection = sqlite3.connect(path, isolation_level=None, timeout=_TIMEOUT)
    connection.execute("PRAGMA journal_mode=WAL")
    connection.execute("PRAGMA synchronous=NORMAL")
    return connection


@contextmanager
def _transaction(connection):
    """BEGIN IMMEDIATE ... COMMIT, or ROLLBACK on any exception."""
    connection.execute("BEGIN IMMEDIATE")
    try:
        yield
    except BaseException:
        if connection.in_transaction:
            connection.execute("ROLLBACK")
        raise
    connection.execute("COMMIT")


@contextmanager
def _writing(path):
    """Turn SQLite's write failures into one message each (RailsimOutputError, RailsimInputError)."""
    try:
        yield
    except sqlite3.Error as exc:
        code = getattr(exc, "sqlite_errorcode", None)
        if code is not None and code & 0xFF == sqlite3.SQLITE_CORRUPT:
            raise _damaged(path, str(exc)) from None
        if code is not None and code & 0xFF in (sqlite3.SQLITE_BUSY, sqlite3.SQLITE_LOCKED):
            raise RailsimOutputError(f"sweep store '{path}': another process has held it locked for over "
                                     f"{_TIMEOUT:.0f} s ({exc}); try again when it is done") from None
        if code is not None and code & 0xFF == sqlite3.SQLITE_FULL:
            raise RailsimOutputError(f"sweep store '{path}': the disk is full ({exc}); the points stored so "
                                     "far are kept: free some space and run the sweep again to resume") from None
        raise RailsimOutputError(f"sweep store '{path}': cannot write it ({exc}); the points stored so far "
                                 "are kept: make the store writable and run the sweep again to resume") from None


@contextmanager
def _folder_lock(folder):
    """An exclusive advisory lock on a folder (flock), where the platform has one."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def _create(path, meta):
    """Make a new store at ``path``, unless another process makes it first.

    The store is built in a temporary file (the tables and the meta in one transaction) and then
    hard-linked into place, which fails rather than replaces if the name exists. So a kill during
    creation leaves at most a stray ``.NAME.*.tmp`` file, never a half-made store, and of several
    processes creating the same store one wins and the others keep its file.

    Returns
    -------
    bool
        True if this call made the store, False if it was there already.
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        os.chmod(tmp, plain_file_mode())  # SQLite gives its -wal and -shm files the store's mode
        with _writing(path):
            connection = _connect(tmp)
            try:
                with _transaction(connection):
                    for statement in _TABLES:
                        connection.execute(statement)
                    _write_meta(connection, meta)
            finally:
                connection.close()  # the last connection moves the WAL into the file and deletes it
        # Under the folder's lock no other creator is between its check and its link, so a -wal
        # or -shm file here without its store is a stale one, which would be replayed onto the
        # new file.
        with _folder_lock(path.parent):
            if path.exists():
                return False
            for suffix in ("-wal", "-shm"):
                Path(f"{path}{suffix}").unlink(missing_ok=True)
            try:
                os.link(tmp, path)
            except FileExistsError:
                return False
            except OSError:  # a file system without hard links; the lock keeps this safe
                os.rename(tmp, path)
        return True
    finally:
        for suffix in ("", "-wal", "-shm"):
            Path(f"{tmp}{suffix}").unlink(missing_ok=True)


def _write_meta(connection, meta):
    items = {**meta, "format": FORMAT}
    connection.executemany("INSERT INTO meta (key, value) VALUES (?, ?)",
                           [(str(k), json.dumps(v, sort_keys=True)) for k, v in items.items()])


def _read_meta(connection):
    return {key: json.loads(value) for key, value in connection.execute("SELECT key, value FROM meta")}


def _uri_connect(path, query):
    return sqlite3.connect(f"{Path(path).resolve().as_uri()}?{query}", uri=True, isolation_level=None,
                           timeout=_TIMEOUT)


WAL_VANISHED_RETRIES = 3  # times a reader looks again when a writer's -wal vanished under it


def _reader(path):
    """A read-only connection to the store at ``path`` that creates no file next to it.

    Returns
    -------
    sqlite3.Connection

    Raises
    ------
    RailsimInputError
        If the file cannot be opened.
    """
    wal, shm = Path(f"{path}-wal"), Path(f"{path}-shm")
    for attempt in range(WAL_VANISHED_RETRIES + 1):
        try:
            if not wal.exists() or wal.stat().st_size == 0:
                # The file is the whole store. (A -wal file with no frames holds nothing.)
                return _uri_connect(path, "mode=ro&immutable=1")
            if shm.exists() and _writable(shm) and _writable(wal):
                # A sweep may be writing: share its WAL index, as its own connections do.
                return _uri_connect(path, "mode=ro")
            return _snapshot(path)
        except sqlite3.Error as exc:
            raise RailsimInputError(f"sweep store '{path}': cannot open it ({exc})") from None
        except FileNotFoundError as exc:
            # The -wal and -shm files go when their last writer closes (its WAL checkpointed into
            # the store): seen between the checks above, the store is then whole; look again.
            if not path.exists() or attempt == WAL_VANISHED_RETRIES:
                raise RailsimInputError(f"sweep store '{path}': cannot read it ({exc.strerror})") from None
        except OSError as exc:
            raise RailsimInputError(f"sweep store '{path}': cannot read it ({exc.strerror})") from None


def _writable(file):
    try:
        os.close(os.open(file, os.O_RDWR))
    except OSError:
        return False
    return True


def _snapshot(path):
    """An in-memory copy of a store whose ``-wal`` cannot be shared (a killed sweep's, in a folder
    that cannot be written, so no sweep can be writing it): the file and the WAL are copied to a
    private folder, opened there (which replays the WAL) and copied into memory."""
    folder = tempfile.mkdtemp(prefix="railsim-store-")
    try:
        copy = Path(folder) / "store.sqlite"
        shutil.copyfile(path, copy)
        shutil.copyfile(f"{path}-wal", f"{copy}-wal")
        source = sqlite3.connect(copy, isolation_level=None)
        try:
            memory = sqlite3.connect(":memory:", isolation_level=None)
            source.backup(memory)
        finally:
            source.close()
        return memory
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _inspect(path, hint):
    """The stored meta and number of points of the store at ``path``, read without writing anything.

    Raises
    ------
    RailsimInputError
        If ``path`` is a folder, cannot be read, is not a railsim sweep store or is damaged.
    """
    if path.is_dir():
        raise RailsimInputError(f"sweep store '{path}' is a folder; give a file name")
    connection = _reader(path)
    try:
        return _check_store(connection, path, hint)
    finally:
        connection.close()


def _check_store(connection, path, hint):
    """The meta and the number of points, after checking that this is a sound railsim store.

    Parameters
    ----------
    hint : str
        What the user can do about a file that is not a store (worded for the caller).
    """
    try:
        tables = {name for (name,) in connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not {"meta", "points"} <= tables:
            raise _not_a_store(path, "an SQLite file without the sweep tables", hint)
        problems = [line for (line,) in connection.execute("PRAGMA quick_check")]
        if problems != ["ok"]:
            raise _damaged(path, "; ".join(problems[:3]) + (f" (and {len(problems) - 3} more)"
                                                             if len(problems) > 3 else ""))
        meta = _read_meta(connection)
        if "format" not in meta:
            raise _not_a_store(path, "no format entry: its creation did not finish, or another program made it",
                               hint)
        if meta["format"] != FORMAT:
            raise _not_a_store(path, f"format {meta['format']!r}, this railsim reads {FORMAT!r}", hint)
        return meta, connection.execute("SELECT COUNT(*) FROM points").fetchone()[0]
    except json.JSONDecodeError:
        raise _not_a_store(path, "its meta values are not JSON", hint) from None
    except sqlite3.Error as exc:
        code = getattr(exc, "sqlite_errorcode", None)
        if code == sqlite3.SQLITE_NOTADB:
            raise _not_a_store(path, "not an SQLite database", hint) from None
        if code is not None and code & 0xFF == sqlite3.SQLITE_CORRUPT:
            raise _damaged(path, str(exc)) from None
        raise RailsimInputError(f"sweep store '{path}': cannot read it ({exc})") from None


def _not_a_store(path, reason, hint):
    return RailsimInputError(f"'{path}' is not a railsim sweep store ({reason}); {hint}")


def _damaged(path, detail):
    return RailsimInputError(f"sweep store '{path}' is damaged (SQLite: {detail}); nothing was written to it: "
                             "restore it from a copy, or move it away and run the sweep again")


def _process_identity():
    """(host, pid, start time) of this process: what tells a live claimer from a dead one."""
    return socket.gethostname(), os.getpid(), _start_time(os.getpid())


def _start_time(pid):
    """The start time of process ``pid`` in clock ticks since boot ("" where /proc cannot tell)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    return stat.rpartition(")")[2].split()[19]  # field 22 of stat, counted after the command name


def _claimer_alive(host, claim_host, pid, started, claimed_at):
    """Whether the process behind a claim still runs: on this machine by its pid and start time,
    on another by the claim's age."""
    if claim_host != host:
        return time.time() - claimed_at < CLAIM_STALE_SECONDS
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # another user's process
    return not started or _start_time(pid) in ("", started)


def _differences(stored, meta):
    """One line per identity key whose stored value differs from the one in ``meta``.

    Values are compared after a JSON round trip (so a tuple equals the stored list); for dicts
    (e.g. the grid) each differing entry is named.
    """
    differences = []
    for key in IDENTITY_KEYS:
        old, new = stored.get(key, _MISSING), json.loads(json.dumps(meta[key]))
        if old == new:
            continue
        if isinstance(old, dict) and isinstance(new, dict):
            differences += [f"{key}.{k}: {_compare(old.get(k, _MISSING), new.get(k, _MISSING))}"
                            for k in sorted(old.keys() | new.keys()) if old.get(k, _MISSING) != new.get(k, _MISSING)]
        else:
            differences.append(f"{key}: {_compare(old, new)}")
    return differences


def _compare(old, new, width=60):
    """``"stored X, now Y"``; lists too long to show whole say how many values each has, or the
    first position where they differ."""
    shown = f"stored {_show(old, width)}, now {_show(new, width)}"
    if not (isinstance(old, list) and isinstance(new, list)) or "..." not in shown:
        return shown
    if len(old) != len(new):
        return f"stored {len(old)} values {_show(old, width)}, now {len(new)} values {_show(new, width)}"
    at = next(i for i, (a, b) in enumerate(zip(old, new)) if a != b)
    return f"{len(old)} values each, first differing at position {at + 1}: stored {_show(old[at])}, now {_show(new[at])}"


def _show(value, width=60):
    """A value for a message: hashes to 12 characters, anything else as JSON cut to ``width``."""
    if value is _MISSING:
        return "(absent)"
    if isinstance(value, str) and len(value) >= 32 and all(c in "0123456789abcdef" for c in value.lower()):
        return value[:12]
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= width else text[:width - 3] + "..."


def _row_values(row):
    if row["status"] not in _STATUSES:
        raise ValueError(f"point status {row['status']!r}: expected one of {', '.join(_STATUSES)}")
    return (
        str(row["key"]), int(row["index"]),
        json.dumps({name: float(v) for name, v in row["params"].items()}),
        json.dumps({name: None if v is None else float(v) for name, v in row["results"].items()}),
        row["status"], str(row["message"]), float(row["seconds"]),
        str(row["model_sha256"]), str(row["parameters_sha256"]),
        datetime.now(timezone.utc).isoformat(timespec="seconds"),
    )


def _row(values):
    key, index, params, results, *rest = values
    return {"key": key, "index": index, "params": json.loads(params), "results": json.loads(results),
            **dict(zip(_COLUMNS[4:], rest))}
