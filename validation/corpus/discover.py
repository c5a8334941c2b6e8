"""Finding the STEP files of a corpus: folders searched recursively, or a list file.

Discovery is a generator: it walks one folder at a time and yields paths as it
finds them, so a corpus of a million files is never held in memory; the driver
takes it in batches (:func:`batched`).

Examples
--------
>>> import os, tempfile
>>> root = tempfile.mkdtemp()
>>> os.makedirs(os.path.join(root, "a", "b"))
>>> for name in ["a/x.STEP", "a/b/y.stp", "a/b/notes.txt", "z.p21"]:
...     open(os.path.join(root, name), "w").close()
>>> [os.path.relpath(p, root) for p in iter_files([root])]
['z.p21', 'a/x.STEP', 'a/b/y.stp']
>>> [len(b) for b in batched(range(5), 2)]
[2, 2, 1]
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Iterator
from itertools import islice
from typing import TypeVar

T = TypeVar("T")

#: File name endings searched for in folders (compared case-insensitively).
STEP_SUFFIXES = (".step", ".stp", ".p21")


def is_step_name(name: str) -> bool:
    """True when ``name`` ends like a STEP file (.step, .stp, .p21, any case)."""
    return name.lower().endswith(STEP_SUFFIXES)


def _walk(folder: str) -> Iterator[str]:
    # sorted, depth-first: the same corpus is always visited in the same order
    for root, dirs, files in os.walk(folder, followlinks=False):
        dirs.sort()
        for name in sorted(files):
            if is_step_name(name):
                yield os.path.join(root, name)


def _lines(list_file: str) -> Iterator[str]:
    stream = sys.stdin if list_file == "-" else open(list_file, encoding="utf-8")
    try:
        for line in stream:
            line = line.strip()
            if line and not line.startswith("#"):
                yield line
    finally:
        if stream is not sys.stdin:
            stream.close()


def iter_files(paths: Iterable[str | os.PathLike[str]] = (),
               files_from: str | os.PathLike[str] | None = None) -> Iterator[str]:
    """Every file to audit, as an absolute path, in a stable order, without loading the list.

    Parameters
    ----------
    paths : iterable of path-like
        Files (audited whatever their name) and folders (searched recursively for
        names ending in .step, .stp or .p21, any case; symbolic links to folders
        are not followed, links to files are audited under their own name).  A
        path that does not exist is yielded too: its audit reports "no such file".
    files_from : path-like, optional
        A text file with one path per line (blank lines and lines starting with
        ``#`` are skipped; folders are searched as above); ``"-"`` reads standard input.

    Paths are made absolute but symbolic links are not resolved, so the same data
    under two names counts as two files (two files of the same name in different
    folders stay distinct).
    """
    sources: list[Iterable[str]] = [(os.fspath(p) for p in paths)]
    if files_from is not None:
        sources.append(_lines(os.fspath(files_from)))
    for source in sources:
        for p in source:
            if os.path.isdir(p):
                for f in _walk(p):
                    yield os.path.abspath(f)
            else:
                yield os.path.abspath(p)


def batched(items: Iterable[T], size: int) -> Iterator[list[T]]:
    """Lists of at most ``size`` consecutive items (the last may be shorter)."""
    if size < 1:
        raise ValueError(f"batch size must be >= 1, got {size}")
    it = iter(items)
    while chunk := list(islice(it, size)):
        yield chunk
