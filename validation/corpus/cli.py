"""``splinecad validate PATH... --scheduler ADDRESS`` (and ``--out``/``--files-from``/``--resume``).

The corpus mode of ``splinecad validate``: per-file audits as tasks on a Dask
cluster, results in a Parquet store, the corpus report next to it.  Exit codes:
0 when every file is ok (warnings do not fail), 1 when any file failed, errored, timed out
or crashed,
2 for a usage error (a store that already holds results without ``--resume``,
an unreachable scheduler), 130 when interrupted (rerun with ``--resume``).
"""

from __future__ import annotations

import sys
from typing import Any

#: Where results go when --scheduler is given without --out.
DEFAULT_OUT = "corpus-results"


def wants_corpus(args: Any) -> bool:
    """True when the parsed ``validate`` arguments ask for the corpus mode."""
    return bool(args.scheduler or args.out or args.files_from or args.resume)


def run(args: Any, out: Any = None, progress: bool = False) -> int:
    """Run the corpus mode for parsed ``splinecad validate`` arguments; the exit code."""
    stream = out if out is not None else sys.stdout
    try:
        from .driver import run_corpus
        from .report import write_report
        from .store import CorpusError
    except ImportError as exc:
        print(f"splinecad validate: error: the corpus mode needs the 'scale' extra "
              f"(pip install 'splinecad[scale]'): {exc}", file=sys.stderr)
        return 2
    if not args.files and not args.files_from:
        print("splinecad validate: error: give folders or files to audit, or --files-from LIST",
              file=sys.stderr)
        return 2
    target = args.out or DEFAULT_OUT
    try:
        summary = run_corpus(args.files, out=target, files_from=args.files_from,
                             scheduler=args.scheduler, workers=args.jobs, resume=args.resume,
                             time_limit=float(args.timeout), progress=progress)
        print(summary.headline(), file=stream)
        if summary.interrupted:
            print(f"interrupted: finished files are stored in {target}; run again with "
                  "--resume to continue", file=stream)
            return 130
        page = write_report(target, pictures=not args.no_pictures)
    except CorpusError as exc:
        print(f"splinecad validate: error: {exc}", file=sys.stderr)
        return 2
    print(f"results: {target}/files, {target}/curves (Parquet); report: {page}", file=stream)
    return 0 if summary.clean and not _bad_in_store(target) else 1


def _bad_in_store(target: str) -> bool:
    import pyarrow as pa
    import pyarrow.compute as pc

    from .store import files_dataset

    status = files_dataset(target).to_table(columns=["status"]).column("status")
    return bool(pc.any(pc.invert(pc.is_in(status, value_set=pa.array(["ok", "warn"])))).as_py())
