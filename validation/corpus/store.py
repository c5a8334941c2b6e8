"""The corpus results store: Parquet files through pyarrow, one row per file and one per curve.

Layout of the output folder::

    OUT/files/part-000001.parquet    one row per audited file   (rows.FILE_COLUMNS)
    OUT/curves/part-000001.parquet   one row per curve          (rows.CURVE_COLUMNS)
    OUT/report.html, OUT/*.png       the corpus report

Rows are buffered and written as numbered parts (every few hundred files or
half a minute), each written under a temporary name and renamed, the curves
part before the files part: a file row present means its curves are there.  A
run that stops (Ctrl-C, a lost client, a power cut) loses at most its buffered
rows; ``--resume`` reads the ``file_id`` column of the file parts (8 bytes per
file), removes curve parts left without their file part, and skips those files.
Read the store with ``pyarrow.dataset.dataset(OUT / "files")`` (or pandas,
polars, DuckDB: it is plain Parquet).
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

from splinecad.errors import SplineError

from .rows import CURVE_COLUMNS, FILE_COLUMNS


class CorpusError(SplineError):
    """A corpus run cannot go on: the store, the cluster or the audit process (see message)."""


def _schemas() -> tuple[pa.Schema, pa.Schema]:
    files = pa.schema([
        ("file_id", pa.int64()), ("file", pa.string()), ("name", pa.string()),
        ("size_bytes", pa.int64()), ("exporter", pa.string()), ("exporter_family", pa.string()),
        ("status", pa.string()), ("quality", pa.string()), ("kernel", pa.string()),
        ("reason", pa.string()), ("problems", pa.int32()), ("curves", pa.int32()),
        ("failed_curves", pa.int32()),
        ("warned_curves", pa.int32()), ("worst_agreement", pa.float64()),
        ("seconds", pa.float64()), ("cpu_seconds", pa.float64()),
        ("task_seconds", pa.float64()), ("attempts", pa.int8()),
        ("worker", pa.string()), ("finished", pa.timestamp("s", tz="UTC")),
    ])
    ints = pa.list_(pa.int16())
    curves = pa.schema([
        ("file_id", pa.int64()), ("file", pa.string()), ("index", pa.int32()),
        ("entity", pa.string()), ("edges", pa.int32()), ("product", pa.string()),
        ("degree", pa.int16()), ("poles", pa.int32()), ("rational", pa.bool_()),
        ("form", pa.string()), ("periodic", pa.bool_()), ("knots", pa.int32()),
        ("multiplicities", ints), ("continuity_expected", ints), ("continuity_measured", ints),
        ("continuity_geometric", ints), ("continuity_deficit", pa.int16()),
        ("domain_lo", pa.float64()), ("domain_hi", pa.float64()), ("size", pa.float64()),
        ("vs_occt", pa.float64()), ("vs_scipy", pa.float64()),
        ("exact_splinecad", pa.float64()), ("exact_occt", pa.float64()),
        ("agreement_unit", pa.string()), ("status", pa.string()), ("quality", pa.string()),
        ("kernel", pa.string()), ("warnings", pa.list_(pa.string())),
    ])
    assert files.names[:-1] == FILE_COLUMNS and curves.names == CURVE_COLUMNS
    return files, curves


FILE_SCHEMA, CURVE_SCHEMA = _schemas()
_PART = re.compile(r"part-(\d+)\.parquet$")


def _parts(folder: Path) -> dict[int, Path]:
    out = {}
    if folder.is_dir():
        for p in folder.iterdir():
            m = _PART.fullmatch(p.name)
            if m:
                out[int(m.group(1))] = p
    return out


def has_results(out: str | os.PathLike[str]) -> bool:
    """True when ``out`` holds at least one part of file rows."""
    return bool(_parts(Path(out) / "files"))


def files_dataset(out: str | os.PathLike[str]) -> ds.Dataset:
    """The file rows of a store, as a pyarrow dataset (read lazily)."""
    return ds.dataset(str(Path(out) / "files"), format="parquet", schema=FILE_SCHEMA)


def curves_dataset(out: str | os.PathLike[str]) -> ds.Dataset:
    """The curve rows of a store, as a pyarrow dataset (read lazily)."""
    return ds.dataset(str(Path(out) / "curves"), format="parquet", schema=CURVE_SCHEMA)


class CorpusStore:
    """Append-only writer of a store (see the module's description).

    Parameters
    ----------
    out : path-like
        The store's folder (created when missing).
    resume : bool
        Continue a store that already holds results; without it an existing,
        non-empty store is an error (results are never overwritten silently).
    flush_files, flush_seconds : int, float
        Write a part after this many buffered files or this much time.
    """

    def __init__(self, out: str | os.PathLike[str], *, resume: bool = False,
                 flush_files: int = 500, flush_seconds: float = 30.0) -> None:
        self.out = Path(out)
        self.files_dir, self.curves_dir = self.out / "files", self.out / "curves"
        try:
            self.files_dir.mkdir(parents=True, exist_ok=True)
            self.curves_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CorpusError(f"cannot create the results folder {self.out}: {exc}") from None
        fparts, cparts = _parts(self.files_dir), _parts(self.curves_dir)
        if fparts and not resume:
            raise CorpusError(f"{self.out} already holds results of {len(fparts)} part(s): pass"
                              " --resume to continue that run, or choose another --out folder")
        for folder in (self.files_dir, self.curves_dir):  # interrupted writes
            for p in folder.glob("*.tmp"):
                p.unlink()
        for n, p in cparts.items():  # curves written, files part never written: redo those
            if n not in fparts:
                p.unlink()
        self._next = max(fparts, default=0) + 1
        self.done = self._done_ids() if fparts else np.empty(0, dtype=np.int64)
        self.flush_files, self.flush_seconds = flush_files, flush_seconds
        self._files: list[dict[str, Any]] = []
        self._curves: list[dict[str, Any]] = []
        self._last = time.monotonic()
        self.written_files = 0

    def _done_ids(self) -> np.ndarray:
        table = files_dataset(self.out).to_table(columns=["file_id"])
        return np.unique(table.column("file_id").to_numpy())

    def is_done(self, ids: np.ndarray) -> np.ndarray:
        """Boolean mask: which of these file ids already have a file row in the store."""
        if not self.done.size:
            return np.zeros(len(ids), dtype=bool)
        return np.isin(np.asarray(ids, dtype=np.int64), self.done)

    def add(self, file_row: dict[str, Any], curve_rows: list[dict[str, Any]]) -> None:
        row = dict(file_row)
        row.setdefault("finished", int(time.time()))
        self._files.append(row)
        self._curves.extend(curve_rows)
        if (len(self._files) >= self.flush_files
                or time.monotonic() - self._last >= self.flush_seconds):
            self.flush()

    def _write(self, rows: list[dict[str, Any]], schema: pa.Schema, folder: Path) -> None:
        table = pa.Table.from_pylist(rows, schema=schema)
        final = folder / f"part-{self._next:06d}.parquet"
        tmp = final.with_suffix(".tmp")
        pq.write_table(table, tmp, compression="zstd")
        os.replace(tmp, final)

    def flush(self) -> None:
        """Write the buffered rows as one more part (curves first, then files)."""
        self._last = time.monotonic()
        if not self._files:
            return
        try:
            self._write(self._curves, CURVE_SCHEMA, self.curves_dir)
            self._write(self._files, FILE_SCHEMA, self.files_dir)
        except OSError as exc:
            raise CorpusError(f"cannot write results to {self.out}: {exc}") from None
        self._next += 1
        self.written_files += len(self._files)
        self._files, self._curves = [], []

    def close(self) -> None:
        self.flush()
