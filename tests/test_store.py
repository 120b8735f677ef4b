"""The sweep result store: round trip, resume, duplicates, identity checks, bad files, a killed writer."""

import signal
import sqlite3
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import pytest

import railsim.sweep.store
from railsim.errors import RailsimInputError
from railsim.sweep.store import FORMAT, IDENTITY_KEYS, Store, StoreMismatch

ROOT = Path(__file__).resolve().parents[1]


def make_meta(**changes):
    meta = {
        "model_sha256": "a" * 64,
        "codegen_sha256": "b" * 64,
        "parameter_set": "table1",
        "base_parameters_sha256": "c" * 64,
        "parameters": {"Q": 51250.0},
        "grid": {"V": [10.0, 20.0, 30.0], "k_oy": [885e3, 1e6]},
        "log": False,
        "quantities": ["critical_speed", "damping"],
        "method": {"name": "linear", "tol": 1e-8},
        "created": "2026-01-01T00:00:00+00:00",
    }
    return {**meta, **changes}


def make_row(index, key=None, status="ok", critical=55.5):
    return {"key": key or f"p{index}", "index": index, "params": {"V": 10.0 * (index + 1), "k_oy": 885e3},
            "results": {"critical_speed": critical, "damping": None}, "status": status,
            "message": "" if status == "ok" else "did not converge", "seconds": 0.25,
            "model_sha256": "a" * 64, "parameters_sha256": "d" * 64}


def snapshot(path):
    """Bytes and mtime of the store file and of its -wal file (None when absent)."""
    files = [Path(path), Path(f"{path}-wal")]
    return [(f.read_bytes(), f.stat().st_mtime_ns) if f.exists() else None for f in files]


# A changed value for each identity key, of the key's own kind.
CHANGED = {
    "model_sha256": "e" * 64,
    "codegen_sha256": "f" * 64,
    "parameter_set": "table1-swapped-inertia",
    "base_parameters_sha256": "9" * 64,
    "parameters": {"Q": 50000.0},
    "grid": {"V": [10.0, 20.0, 40.0], "k_oy": [885e3, 1e6]},
    "log": True,
    "quantities": ["critical_speed"],
    "method": {"name": "linear", "tol": 1e-6},
}


def test_round_trip(tmp_path):
    path = tmp_path / "sweep.db"
    with Store.open(path, make_meta()) as store:
        # Added out of grid order, as parallel workers finish.
        for index in (2, 0, 1):
            assert store.add(make_row(index, status="failed" if index == 1 else "ok"))
        assert store.count() == 3
        rows = store.rows()
        assert store.meta == {**make_meta(), "format": FORMAT}
    assert [r["index"] for r in rows] == [0, 1, 2]  # ordered by grid position, not insertion
    first = rows[0]
    expected = make_row(0)
    assert {k: first[k] for k in expected} == expected
    assert type(first["index"]) is int and type(first["seconds"]) is float
    assert first["results"]["damping"] is None  # a missing quantity stays None, not NaN or 0
    assert rows[1]["status"] == "failed" and rows[1]["message"] == "did not converge"
    finished = datetime.fromisoformat(first["finished_at"])
    assert finished.utcoffset() == timezone.utc.utcoffset(None)  # UTC, with the offset written out
    assert abs((datetime.now(timezone.utc) - finished).total_seconds()) < 60


def test_reopen_resumes(tmp_path):
    path = tmp_path / "sweep.db"
    with Store.open(path, make_meta()) as store:
        store.add(make_row(0))
        store.add(make_row(3))
    # "created" is not part of the identity: a later run resumes the same sweep.
    with Store.open(path, make_meta(created="2026-02-02T00:00:00+00:00")) as store:
        assert store.done_keys() == {"p0", "p3"}
        assert store.meta["created"] == "2026-01-01T00:00:00+00:00"  # the store keeps its own meta
        assert store.add(make_row(1))
        assert store.count() == 3


def test_duplicate_add_is_ignored(tmp_path):
    with Store.open(tmp_path / "sweep.db", make_meta()) as store:
        assert store.add(make_row(0, critical=55.5))
        assert store.add(make_row(0, critical=99.0)) is False
        rows = store.rows()
    assert len(rows) == 1
    assert rows[0]["results"]["critical_speed"] == 55.5  # the first one stays, not overwritten


def test_tuples_compare_equal_to_stored_lists(tmp_path):
    path = tmp_path / "sweep.db"
    Store.open(path, make_meta()).close()
    # The caller may build the grid with tuples; JSON stores lists. Same sweep all the same.
    Store.open(path, make_meta(quantities=("critical_speed", "damping"))).close()


@pytest.mark.parametrize("key", IDENTITY_KEYS)
def test_mismatch_names_the_key_and_leaves_the_file(tmp_path, key):
    path = tmp_path / "sweep.db"
    with Store.open(path, make_meta()) as store:
        store.add(make_row(0))
    before = snapshot(path)
    with pytest.raises(StoreMismatch) as info:
        Store.open(path, make_meta(**{key: CHANGED[key]}))
    message = str(info.value)
    assert str(path) in message and key in message
    assert "restart=True" in message and "1 point " in message and "another store file" in message
    assert snapshot(path) == before
    assert not Path(f"{path}-shm").exists()  # not even a shared-memory file was made


def test_mismatch_message_shortens_hashes_and_names_grid_entries(tmp_path):
    path = tmp_path / "sweep.db"
    Store.open(path, make_meta()).close()
    with pytest.raises(StoreMismatch) as info:
        Store.open(path, make_meta(model_sha256=CHANGED["model_sha256"], grid=CHANGED["grid"]))
    message = str(info.value)
    assert "model_sha256: stored aaaaaaaaaaaa, now eeeeeeeeeeee" in message
    assert "a" * 13 not in message  # 64-character hashes are cut to 12
    assert "grid.V: stored [10.0, 20.0, 30.0], now [10.0, 20.0, 40.0]" in message
    assert "k_oy" not in message  # the grid entry that did not change is not listed
    assert "0 points" in message


def test_mismatch_leaves_a_live_wal_untouched(tmp_path):
    # A sweep still running (or killed) holds its latest points in the -wal file only.
    path = tmp_path / "sweep.db"
    running = Store.open(path, make_meta())
    running.add(make_row(0))
    assert Path(f"{path}-wal").stat().st_size > 0
    before = snapshot(path)
    with pytest.raises(StoreMismatch):
        Store.open(path, make_meta(grid=CHANGED["grid"]))
    assert snapshot(path) == before
    running.close()


def test_restart_clears_points_and_replaces_meta(tmp_path):
    path = tmp_path / "sweep.db"
    with Store.open(path, make_meta()) as store:
        store.add(make_row(0))
        store.add(make_row(1))
    new = make_meta(model_sha256=CHANGED["model_sha256"], created="2026-03-03T00:00:00+00:00")
    with Store.open(path, new, restart=True) as store:
        assert store.count() == 0 and store.done_keys() == set()
        assert store.meta == {**new, "format": FORMAT}
    with Store.open(path, new) as store:  # the new identity is the one now checked
        assert store.count() == 0


def test_read_needs_no_meta_and_cannot_add(tmp_path):
    path = tmp_path / "sweep.db"
    with Store.open(path, make_meta()) as store:
        store.add(make_row(0))
    before = snapshot(path)
    with Store.read(path) as store:
        assert store.meta["grid"] == make_meta()["grid"]
        assert [r["key"] for r in store.rows()] == ["p0"]
        with pytest.raises(RuntimeError):
            store.add(make_row(1))
    assert snapshot(path)[0] == before[0]  # reading never changes the store file


def test_text_file_is_not_a_store(tmp_path):
    path = tmp_path / "notes.db"
    path.write_text("not a database, but someone's notes\n" * 20)
    before = snapshot(path)
    for call in (lambda: Store.open(path, make_meta()), lambda: Store.read(path),
                 lambda: Store.open(path, make_meta(), restart=True)):  # --restart must not wipe it either
        with pytest.raises(RailsimInputError, match="is not a railsim sweep store") as info:
            call()
        assert not isinstance(info.value, StoreMismatch) and str(path) in str(info.value)
    assert snapshot(path) == before
    assert not Path(f"{path}-shm").exists()


def test_sqlite_file_without_format_is_not_a_store(tmp_path):
    # What a creation killed before its meta was written would look like, or another program's file.
    path = tmp_path / "other.db"
    connection = sqlite3.connect(path)
    for statement in railsim.sweep.store._TABLES:
        connection.execute(statement)
    connection.commit()
    connection.close()
    before = snapshot(path)
    with pytest.raises(RailsimInputError, match="no format entry"):
        Store.open(path, make_meta())
    assert snapshot(path) == before


def test_creation_cut_short_leaves_no_store(tmp_path, monkeypatch):
    # The new store is linked into place only when complete; stop it just before that.
    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(railsim.sweep.store.os, "link", interrupted)
    with pytest.raises(KeyboardInterrupt):
        Store.open(tmp_path / "sweep.db", make_meta())
    assert list(tmp_path.iterdir()) == []  # no store, and no temporary file left behind


def test_missing_folder_and_missing_file(tmp_path):
    with pytest.raises(RailsimInputError, match="folder '.*nowhere' does not exist; create it first"):
        Store.open(tmp_path / "nowhere" / "sweep.db", make_meta())
    with pytest.raises(RailsimInputError, match="absent.db' does not exist"):
        Store.read(tmp_path / "absent.db")
    assert list(tmp_path.iterdir()) == []  # neither call created anything


def test_point_survives_sigkill_right_after_add(tmp_path):
    path = tmp_path / "sweep.db"
    Store.open(path, make_meta()).close()
    child = f"""
import os, signal
from railsim.sweep.store import Store
from tests.test_store import make_meta, make_row
store = Store.open({str(path)!r}, make_meta())
assert store.add(make_row(7))
os.kill(os.getpid(), signal.SIGKILL)
"""
    result = subprocess.run([sys.executable, "-c", child], cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert result.returncode == -signal.SIGKILL, result.stderr  # killed, not exited cleanly
    # The child never closed the store, so its point is only in the WAL: recovery must find it.
    assert Path(f"{path}-wal").stat().st_size > 0
    # A mismatched open must not fold that WAL into the file (as closing a writer would).
    before = snapshot(path)
    with pytest.raises(StoreMismatch):
        Store.open(path, make_meta(grid=CHANGED["grid"]))
    assert snapshot(path) == before
    with Store.open(path, make_meta()) as store:
        assert store.done_keys() == {"p7"}
        assert store.rows()[0]["params"] == make_row(7)["params"]


def test_a_reader_looks_again_when_the_writers_wal_vanishes(tmp_path, monkeypatch):
    """A writer that closes its last connection deletes -wal and -shm; a reader caught between its
    checks of them (FileNotFoundError on one) looks again and reads the whole store."""
    path = tmp_path / "s.sqlite"
    with Store.open(path, make_meta()) as store:
        store.add(make_row(0))
    connect, calls = railsim.sweep.store._uri_connect, []

    def vanishing_once(*args):
        calls.append(args)
        if len(calls) == 1:
            raise FileNotFoundError(2, "No such file or directory")
        return connect(*args)

    monkeypatch.setattr(railsim.sweep.store, "_uri_connect", vanishing_once)
    connection = railsim.sweep.store._reader(path)
    assert connection.execute("SELECT COUNT(*) FROM points").fetchone()[0] == 1 and len(calls) == 2
    connection.close()
    path.unlink()  # the store itself gone: no second look helps
    calls.clear()

    def gone(*args):
        calls.append(args)
        raise FileNotFoundError(2, "No such file or directory")

    monkeypatch.setattr(railsim.sweep.store, "_uri_connect", gone)
    with pytest.raises(RailsimInputError, match="cannot read it"):
        railsim.sweep.store._reader(path)
    assert len(calls) == 1
