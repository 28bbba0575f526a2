"""Durable results of an optimization run: ``evaluations.sqlite``.

Every finished evaluation is written (and committed) as soon as it arrives, keyed by the
exact bytes of its design vector; each generation's state is a checkpoint row.  All of it
is data (JSON text in SQLite), never pickle, so a results folder from someone else is
safe to open.  A resumed run replays the seeded search from generation 0 and takes every
design it meets from here, so it loses no finished evaluation and ends where an
uninterrupted run would.
"""

from __future__ import annotations

import hashlib
import json
import os
import sqlite3
import time
from pathlib import Path
from typing import Any

import numpy as np

from .evaluate import Evaluation

__all__ = ["Store", "StoreError", "StoreLockedError", "design_key"]


class StoreError(Exception):
    """A store that cannot be used as it is (corrupt, truncated, emptied, not ambopt's);
    it is left untouched."""


class StoreLockedError(StoreError):
    """Another run holds the store."""


_SCHEMA = """
CREATE TABLE IF NOT EXISTS evaluations (
    key TEXT PRIMARY KEY,
    generation INTEGER,
    x TEXT NOT NULL,
    objectives TEXT NOT NULL,
    cv REAL NOT NULL,
    stage TEXT,
    status TEXT,
    reason TEXT,
    seconds REAL,
    record TEXT NOT NULL,
    created REAL
);
CREATE TABLE IF NOT EXISTS checkpoints (
    generation INTEGER PRIMARY KEY,
    data TEXT NOT NULL,
    created REAL
);
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
"""


def design_key(x: np.ndarray) -> str:
    """Key of a design vector: a hash of its float64 bytes."""
    return hashlib.sha1(np.ascontiguousarray(x, dtype=float).tobytes()).hexdigest()


class Store:
    """The SQLite file of a run (one writer: the driver process).

    Parameters
    ----------
    path
        The file, ``evaluations.sqlite``.
    lock
        Hold an exclusive lock (``evaluations.sqlite.lock``, an OS file lock that ends with
        the process however it ends) for as long as the store is open, so that a second
        run cannot write into a store in use.

    Raises
    ------
    StoreLockedError
        When another process holds the lock.
    StoreError
        When an existing file is empty, not an SQLite database, fails SQLite's integrity
        check or lacks ambopt's tables; the file is never modified then.
    """

    def __init__(self, path: str | Path, lock: bool = False) -> None:
        self.path = Path(path)
        self._lock = None
        if lock:  # first: what follows must not race another run on the same folder
            self._lock = _acquire(self.path.with_name(self.path.name + ".lock"))
        try:
            #: the file was there before (a run to resume, or one to refuse)
            self.existed = self.path.exists()
            if self.existed and self.path.stat().st_size == 0:
                raise StoreError(
                    f"{self.path}: empty file (0 bytes), not a run's store; it was left as "
                    "it is: move it away or give another --out"
                )
            if self.existed:
                _check(self.path)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.db = sqlite3.connect(str(self.path))
            self.db.execute("PRAGMA synchronous=NORMAL")  # of this connection only
            if not self.existed:  # WAL is a property of the file: set on our own files only
                self.db.execute("PRAGMA journal_mode=WAL")
                self.db.executescript(_SCHEMA)
                self.db.commit()
        except BaseException:
            self._release()
            raise

    def close(self) -> None:
        """Close the database and release the lock."""
        self.db.close()
        self._release()

    def _release(self) -> None:
        if self._lock is not None:
            # closing the descriptor releases the lock.  The file stays, by design: were
            # it unlinked, a run that had opened it just before could lock the removed
            # file while a third run locks a new one, and both would write the store
            self._lock.close()
            self._lock = None

    # ------------------------------------------------------------------ meta
    def set_meta(self, key: str, value: Any) -> None:
        """Store a JSON value under a key."""
        self.db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, json.dumps(value)))
        self.db.commit()

    def meta(self, key: str, default: Any = None) -> Any:
        """A stored meta value (StoreError when the table or the value is not ambopt's)."""
        try:
            row = self.db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
            return json.loads(row[0]) if row else default
        except (sqlite3.DatabaseError, json.JSONDecodeError, TypeError) as exc:
            raise StoreError(f"{self.path}: its meta table is not an ambopt run's ({exc}); "
                             "it was left as it is") from None  # fmt: skip

    # ------------------------------------------------------------------ evaluations
    def put(self, key: str, generation: int, ev: Evaluation) -> None:
        """Write one evaluation and commit at once."""
        self.db.execute(
            "INSERT OR REPLACE INTO evaluations VALUES (?,?,?,?,?,?,?,?,?,?,?)",
            (
                key,
                generation,
                json.dumps(ev.x),
                json.dumps([_num(v) for v in ev.objectives]),
                float(ev.cv),
                ev.stage,
                ev.status,
                ev.reason,
                float(ev.seconds),
                json.dumps(ev.to_dict(), default=_num),
                time.time(),
            ),
        )
        self.db.commit()

    def _damaged(self, what: str, exc: BaseException) -> StoreError:
        return _damaged(self.path, what, exc)

    def get_many(self, keys: list[str]) -> dict[str, Evaluation]:
        """Stored evaluations of the given keys (StoreError naming a record that cannot be
        read: flipped bytes, a truncated record, text that is not UTF-8)."""
        out: dict[str, Evaluation] = {}
        try:
            for i in range(0, len(keys), 500):
                chunk = keys[i : i + 500]
                q = ",".join("?" * len(chunk))
                for key, rec in self.db.execute(
                    f"SELECT key, record FROM evaluations WHERE key IN ({q})", chunk
                ):
                    try:
                        d = json.loads(rec)
                        d["objectives"] = [float("nan") if v is None else v
                                           for v in d["objectives"]]  # fmt: skip
                        out[key] = Evaluation.from_dict(d)
                    except (ValueError, KeyError, TypeError, AttributeError) as exc:
                        raise self._damaged(f"the record of design {key}", exc) from None
        except (sqlite3.DatabaseError, UnicodeDecodeError) as exc:
            raise self._damaged("a record", exc) from None
        return out

    def count(self) -> int:
        """Number of stored evaluations."""
        return int(self.db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])

    def all(self) -> list[dict[str, Any]]:
        """Every evaluation as a dict (with its generation), in insertion order."""
        try:
            rows = self.db.execute("SELECT generation, record FROM evaluations ORDER BY rowid")
            return [{"generation": g, **json.loads(r)} for g, r in rows]
        except (sqlite3.DatabaseError, UnicodeDecodeError, ValueError, TypeError) as exc:
            raise self._damaged("a record", exc) from None

    # ------------------------------------------------------------------ checkpoints
    def checkpoint(self, generation: int, data: dict[str, Any]) -> None:
        """Write a generation's state."""
        self.db.execute(
            "INSERT OR REPLACE INTO checkpoints VALUES (?, ?, ?)",
            (generation, json.dumps(data, default=_num), time.time()),
        )
        self.db.commit()

    def checkpoints(self) -> list[dict[str, Any]]:
        """All checkpoints in generation order."""
        try:
            rows = self.db.execute("SELECT data FROM checkpoints ORDER BY generation")
            return [json.loads(r[0]) for r in rows]
        except (sqlite3.DatabaseError, UnicodeDecodeError, ValueError, TypeError) as exc:
            raise self._damaged("a checkpoint", exc) from None

    def last_generation(self) -> int:
        """The last checkpointed generation (0 if none)."""
        row = self.db.execute("SELECT MAX(generation) FROM checkpoints").fetchone()
        return int(row[0]) if row and row[0] is not None else 0


def _num(v: Any) -> Any:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not np.isfinite(v):
        return None
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


def _check(path: Path) -> None:
    """Refuse (StoreError) a file that is not an intact ambopt store, reading only."""
    try:
        # a URI made by pathlib: '#', '?' or '%' in a folder name are escaped
        con = sqlite3.connect(Path(path).resolve().as_uri() + "?mode=ro", uri=True)
        try:
            ok = con.execute("PRAGMA quick_check").fetchone()[0]
            rows = con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
            tables = {r[0] for r in rows}
            missing = {"evaluations", "checkpoints", "meta"} - tables
            if ok == "ok" and not missing:
                _check_records(path, con)
        finally:
            con.close()
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"{path}: not a readable store ({exc}); it was left as it is: move "
                         "it away or give another --out") from None  # fmt: skip
    if ok != "ok":
        raise StoreError(f"{path}: damaged (SQLite integrity check: {ok}); it was left as it "
                         "is: move it away or give another --out")  # fmt: skip
    if missing:
        raise StoreError(f"{path}: not an ambopt store (no table {', '.join(sorted(missing))}); "
                         "it was left as it is")  # fmt: skip


def _check_records(path: Path, con: sqlite3.Connection) -> None:
    """Refuse (StoreError) a store with a record or checkpoint that does not parse (flipped
    bytes inside an intact file), before anything is written to it: every record is read
    once (about 30 µs each)."""
    key = "?"
    try:
        for k, rec in con.execute("SELECT key, record FROM evaluations"):
            key = k  # named in the refusal
            d = json.loads(rec)
            if not isinstance(d, dict) or not isinstance(d.get("objectives"), list):
                raise ValueError("not an evaluation record")
        key = "a checkpoint"
        for (data,) in con.execute("SELECT data FROM checkpoints"):
            json.loads(data)
    except (ValueError, TypeError, UnicodeDecodeError, sqlite3.DatabaseError) as exc:
        what = key if key == "a checkpoint" else f"the record of design {key}"
        raise _damaged(path, what, exc) from None


def _damaged(path: Path, what: str, exc: BaseException) -> StoreError:
    """The refusal of a store with a part that cannot be read (the file left as it is)."""
    return StoreError(
        f"{path}: damaged ({what} cannot be read: {type(exc).__name__}: {exc}); it was left "
        "as it is: move it away or give another --out"
    )


def _acquire(lock_path: Path):
    """An exclusive, non-blocking OS lock on ``lock_path`` (the open file holds it)."""
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    f = open(lock_path, "a+")  # kept open: it is the lock
    try:
        import fcntl
    except ImportError:  # Windows
        import msvcrt

        try:
            msvcrt.locking(f.fileno(), msvcrt.LK_NBLCK, 1)
        except OSError:
            f.close()
            raise StoreLockedError(f"{lock_path.parent}: its store is in use by another "
                                   "run") from None  # fmt: skip
        return f
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.seek(0)
        who = f.read().strip()
        f.close()
        raise StoreLockedError(
            f"{lock_path.parent / 'evaluations.sqlite'} is in use by another run"
            + (f" (process {who})" if who else "")
            + "; wait for it to end, or give another --out"
        ) from None
    f.seek(0)
    f.truncate()
    f.write(str(os.getpid()))
    f.flush()
    return f
