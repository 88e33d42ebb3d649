"""A sweep's results store: one SQLite file (Python's `sqlite3`), one row per (scenario, controller).

Why SQLite rather than an appended CSV or a rewritten Parquet file: each run's row is written in
one transaction, so a process killed at any moment leaves whole rows only; ``UNIQUE(index,
controller)`` makes two processes writing one store unable to duplicate a run; WAL journaling lets
them (and a reader) work at once; and the store says which sweep it holds (a fingerprint of the
base scenario and the sweep's seed and duration, checked on every open), so a resume with other
settings is refused instead of mixed in. CSV and Parquet stay as exports (`export_rows`).

A run that raised is stored with its message and counts as not done: the next resume runs it again
and replaces the row. A finished run is never replaced.

Every open checks the file first, without writing beside it or into it: an SQLite file, whole (a
whole number of pages, as many as its header says), a sweep store of this version, every row's
index and controller present and every value of its column's type. Only then is a store to record
into opened for writing; a store to read (a summary, an export) is only ever opened read-only, so
that one in a read-only directory, or on read-only media, is read as any other.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import sqlite3
from pathlib import Path

STORE_SUFFIXES = (".sqlite", ".db")
_FORMAT = "drake-a1 sweep store 1"
_SQLITE_MAGIC = b"SQLite format 3\x00"
_BUSY_TIMEOUT_MS = 60_000  # another process holding the write lock: wait this long, then fail
_HEADER_SIZE = 100  # bytes: the SQLite file header
# The SQLite types each kind of column holds (a float column holds NULL for NaN, and may hold an
# integer that SQLite stored as one).
_SQL_TYPES = {"int": ("integer",), "bool": ("integer",), "float": ("real", "integer", "null"),
              "optional": ("real", "integer", "null"), "str": ("text", "null")}
_KEYS = ("index", "controller")  # never NULL: a row is a run of one scenario with one controller


def sweep_fingerprint(base_yaml: str, seed: int, duration: float) -> str:
    """What a store's rows depend on besides each row's own scenario: the base scenario, the seed
    and the duration (the scenario count and the controllers may grow)."""
    text = json.dumps({"base": base_yaml, "seed": int(seed), "duration": float(duration)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _sql_type(kind: str) -> str:
    return {"int": "INTEGER", "bool": "INTEGER", "float": "REAL", "optional": "REAL", "str": "TEXT"}[kind]


class SweepStore:
    """A sweep store opened for reading and recording runs.

    Args:
        path: the store (``.sqlite`` or ``.db``); created when missing.
        columns: the rows' columns and their kinds (`drake_a1.diagrams.sweep_results.COLUMNS`).
        fingerprint: `sweep_fingerprint` of the sweep, or None to open an existing store for
            reading only (any fingerprint).

    Raises:
        ValueError: the file exists and is not a sweep store, is damaged, holds another sweep, or
            has other columns (the file then left as it was).
    """

    def __init__(self, path: str | Path, columns: dict[str, str], fingerprint: str | None = None):
        self.path = Path(path)
        self._columns = dict(columns)
        if self.path.suffix not in STORE_SUFFIXES:
            raise ValueError(f"'{self.path}': a sweep store must end in {' or '.join(STORE_SUFFIXES)}")
        if not self.path.exists():
            if fingerprint is None:
                raise ValueError(f"'{self.path}': no such sweep store")
            try:
                self._create(fingerprint)
            except sqlite3.Error as error:
                raise ValueError(f"'{self.path}': the store cannot be made ({error})") from error
        _check_sqlite(self.path)
        self._db = _connect_read_only(self.path)
        try:
            self._open(fingerprint)
        except sqlite3.Error as error:
            self._db.close()
            raise ValueError(f"'{self.path}': not a readable sweep store ({error})") from error
        except BaseException:
            self._db.close()
            raise
        if fingerprint is not None:  # checked: now opened to record runs into
            self._db.close()
            self._db = _connect_to_record(self.path)

    def _create(self, fingerprint: str) -> None:
        """A new store, whole or not at all: built in a temporary file, then linked to its name (which
        fails if another process got there first: then that store is opened, and checked)."""
        temporary = self.path.with_name(f".{self.path.name}.{os.getpid()}.new")
        try:
            with contextlib.closing(sqlite3.connect(temporary, isolation_level=None)) as db:
                db.execute("PRAGMA journal_mode = WAL")
                columns = ", ".join(f'"{name}" {_sql_type(kind)}' for name, kind in self._columns.items())
                with _Transaction(db):
                    db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
                    db.execute(f'CREATE TABLE runs ({columns}, UNIQUE("index", "controller"))')
                    db.executemany("INSERT INTO meta VALUES (?, ?)", [("format", _FORMAT), ("fingerprint", fingerprint)])
            try:
                os.link(temporary, self.path)
            except FileExistsError:
                pass
            except OSError:  # a file system without hard links: a rename, racy only at the very first moment
                if not self.path.exists():
                    os.replace(temporary, self.path)
        finally:
            for leftover in (temporary, temporary.with_name(temporary.name + "-wal"),
                             temporary.with_name(temporary.name + "-shm")):
                with contextlib.suppress(FileNotFoundError):
                    leftover.unlink()

    def _open(self, fingerprint: str | None) -> None:
        db = self._db
        try:
            meta = dict(db.execute("SELECT key, value FROM meta").fetchall())
            columns = [row[1] for row in db.execute('PRAGMA table_info("runs")')]
        except sqlite3.DatabaseError as error:
            raise ValueError(f"'{self.path}': not a sweep store ({error})") from error
        if meta.get("format") != _FORMAT:
            raise ValueError(f"'{self.path}': not a sweep store (format {meta.get('format')!r})")
        if columns != list(self._columns):
            raise ValueError(f"'{self.path}': a sweep store of another version (columns {', '.join(columns)})")
        self._check_values()
        if fingerprint is not None and meta.get("fingerprint") != fingerprint:
            raise ValueError(f"'{self.path}' holds a sweep with another base scenario, seed or duration "
                             f"(seed {meta.get('seed')}, duration {meta.get('duration')} s): use another store")
        self.meta = meta

    def _check_values(self) -> None:
        """ValueError for a row whose index or controller is missing, or a value of another type
        than its column's (a store edited by hand or damaged); one pass over the rows."""
        allowed = {name: tuple(t for t in _SQL_TYPES[kind] if not (name in _KEYS and t == "null"))
                   for name, kind in self._columns.items()}
        types = ", ".join(f'typeof("{name}")' for name in allowed)
        wrong = " OR ".join(f'typeof("{name}") NOT IN ({", ".join(repr(t) for t in kinds)})'
                            for name, kinds in allowed.items())
        found = self._db.execute(f"SELECT rowid, {types} FROM runs WHERE {wrong} LIMIT 1").fetchone()
        if found is not None:
            name, kind = next((name, kind) for (name, kinds), kind in zip(allowed.items(), found[1:]) if kind not in kinds)
            raise ValueError(f"'{self.path}': a damaged sweep store (row {found[0]}: {name} is {kind}, "
                             f"not {' or '.join(allowed[name])})")

    def _transaction(self):
        return _Transaction(self._db)

    def describe(self, **values) -> None:
        """Stores descriptive fields (seed, duration, base scenario) if not there yet."""
        with self._transaction():
            self._db.executemany("INSERT OR IGNORE INTO meta VALUES (?, ?)",
                                 [(key, str(value)) for key, value in values.items()])
        self.meta = dict(self._db.execute("SELECT key, value FROM meta").fetchall())

    def rows(self) -> list[dict]:
        """Every stored row, typed as the columns say, in (index, controller) order."""
        names = list(self._columns)
        quoted = ", ".join(f'"{name}"' for name in names)
        try:
            cursor = self._db.execute(f'SELECT {quoted} FROM runs ORDER BY "index", "controller"')
            return [{name: _from_sql(self._columns[name], value) for name, value in zip(names, record)}
                    for record in cursor]
        except sqlite3.DatabaseError as error:
            raise ValueError(f"'{self.path}': a damaged sweep store ({error})") from error

    def record(self, row: dict) -> bool:
        """Stores one run's row in one transaction; returns whether it was stored. A row already
        there is replaced only if it records an error (two writers: the first finished run stays)."""
        names = list(self._columns)
        values = [_to_sql(self._columns[name], row[name]) for name in names]
        quoted = ", ".join(f'"{name}"' for name in names)
        updates = ", ".join(f'"{name}" = excluded."{name}"' for name in names)
        with self._transaction():
            cursor = self._db.execute(
                f'INSERT INTO runs ({quoted}) VALUES ({", ".join("?" * len(names))}) '
                f'ON CONFLICT("index", "controller") DO UPDATE SET {updates} WHERE runs."error" != \'\'', values)
        return cursor.rowcount > 0

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "SweepStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class _Transaction:
    """BEGIN IMMEDIATE … COMMIT (ROLLBACK on an exception): the write lock taken up front."""

    def __init__(self, db: sqlite3.Connection):
        self._db = db

    def __enter__(self):
        self._db.execute("BEGIN IMMEDIATE")

    def __exit__(self, kind, value, traceback):
        self._db.execute("COMMIT" if kind is None else "ROLLBACK")


def _check_sqlite(path: Path) -> None:
    """ValueError unless `path` is an SQLite file, whole: its header, a whole number of pages and
    at least as many as the header counts (a file cut short, by a full disk or a copy, is not)."""
    with path.open("rb") as file:
        header = file.read(_HEADER_SIZE)
        size = os.fstat(file.fileno()).st_size
    if not header.startswith(_SQLITE_MAGIC) or len(header) < _HEADER_SIZE:
        raise ValueError(f"'{path}': not a sweep store (not an SQLite file)")
    page_size = int.from_bytes(header[16:18], "big")
    page_size = 65536 if page_size == 1 else page_size
    pages = int.from_bytes(header[28:32], "big")
    counted = header[24:28] == header[92:96]  # the header's page count is valid
    if page_size < 512 or page_size & (page_size - 1):
        raise ValueError(f"'{path}': not a sweep store (an SQLite header with a page size of {page_size} bytes)")
    if size % page_size or (counted and size < pages * page_size):
        raise ValueError(f"'{path}': a damaged sweep store ({size} bytes, not the "
                         f"{pages if counted else 'whole'} pages of {page_size} bytes its header gives: cut short?)")


def _connect_read_only(path: Path) -> sqlite3.Connection:
    """A read-only connection that creates nothing beside the store. A store being written has its
    write-ahead log beside it: then a read-only connection that takes the readers' locks. Otherwise
    the file is all there is: opened as immutable (no lock files, nothing written, so in a
    read-only directory too)."""
    uri = Path(path).absolute().as_uri()
    if Path(f"{path}-wal").exists():
        db = sqlite3.connect(f"{uri}?mode=ro", uri=True, timeout=_BUSY_TIMEOUT_MS / 1000, isolation_level=None)
        db.execute(f"PRAGMA busy_timeout = {_BUSY_TIMEOUT_MS}")
        return db
    return sqlite3.connect(f"{uri}?mode=ro&immutable=1", uri=True, isolation_level=None)


def _connect_to_record(path: Path) -> sqlite3.Connection:
    """A connection to record runs into `path`, its write lock tried once (a read-only file or
    directory: a ValueError now, not at the first row)."""
    db = sqlite3.connect(path, timeout=_BUSY_TIMEOUT_MS / 1000, isolation_level=None)
    try:
        db.execute(f"PRAGMA busy_timeout = {_BUSY_TIMEOUT_MS}")
        db.execute("BEGIN IMMEDIATE")
        db.execute("ROLLBACK")
    except sqlite3.Error as error:
        db.close()
        raise ValueError(f"'{path}': runs cannot be recorded into this store ({error})") from error
    return db


def stored_runs(path: str | Path) -> int:
    """How many rows the sweep store at `path` holds; 0 when it is missing or unreadable (read-only,
    creating nothing)."""
    path = Path(path)
    try:
        _check_sqlite(path)
        with contextlib.closing(_connect_read_only(path)) as db:
            return int(db.execute("SELECT count(*) FROM runs").fetchone()[0])
    except (OSError, ValueError, sqlite3.Error):
        return 0


def _to_sql(kind: str, value):
    if value is None:
        return None
    if kind == "bool":
        return int(bool(value))
    if kind in ("float", "optional"):
        value = float(value)
        return None if math.isnan(value) else value  # SQLite stores NaN as NULL; read back as NaN
    if kind == "int":
        return int(value)
    return str(value)


def _from_sql(kind: str, value):
    if kind == "bool":
        return bool(value)
    if kind == "float":
        return math.nan if value is None else float(value)
    if kind == "optional":
        return None if value is None else float(value)
    if kind == "int":
        return int(value)
    return "" if value is None else str(value)
