"""The ``splinecad`` command.

``splinecad validate`` runs the validation battery (every case category through
every check, cross-checked against OpenCASCADE) and writes a report folder;
``splinecad validate FILE.step [...]`` audits the B-spline curves of STEP files;
``splinecad validate PATH... --scheduler ADDRESS`` (or ``--out DIR`` for an embedded
cluster) audits a whole corpus on Dask into Parquet (:mod:`validation.corpus`).
Exit codes: 0 when everything passed, 1 when a check failed (or a file could not
be audited), 2 for a usage error or an unwritable report folder.

Examples
--------
>>> from splinecad.cli import build_parser
>>> args = build_parser().parse_args(["validate", "--cases", "3", "--category", "bezier,periodic"])
>>> args.cases, args.category
(3, ['bezier,periodic'])
"""

from __future__ import annotations

import argparse
import os
import sys


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``splinecad`` command."""
    parser = argparse.ArgumentParser(prog="splinecad", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    val = sub.add_parser(
        "validate", help="cross-check splinecad against OpenCASCADE, or audit STEP files",
        description="Run the validation battery (no FILE) or audit STEP files.")
    val.add_argument("files", nargs="*", metavar="FILE.step",
                     help="STEP files to audit (default: run the built-in battery)")
    val.add_argument("--seed", type=int, default=0, help="battery seed (default 0)")
    val.add_argument("--cases", type=_positive, default=None, metavar="N",
                     help="cases per category (default 30)")
    val.add_argument("--category", action="append", default=None, metavar="NAME",
                     help="only these categories (repeatable or comma-separated; 'c2-*')")
    val.add_argument("--jobs", type=_positive, default=None, metavar="N",
                     help="worker processes (default: the number of CPUs, at most 2)")
    val.add_argument("--report", default="validation-report", metavar="DIR",
                     help="report folder (default ./validation-report)")
    val.add_argument("--no-progress", action="store_true", help="no progress bar")
    val.add_argument("--no-pictures", action="store_true", help="skip the report's pictures")
    val.add_argument("--list-categories", action="store_true", help="list categories and exit")
    corpus = val.add_argument_group(
        "corpus audit (Dask cluster, Parquet results; needs splinecad[scale])",
        "With any of these, folders and files are audited as tasks on a Dask cluster (an "
        "embedded one of --jobs processes without --scheduler) and the results and the "
        "corpus report go to --out.")
    corpus.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="address of a running Dask scheduler, e.g. tcp://host:8786")
    corpus.add_argument("--out", metavar="DIR", default=None,
                        help="results folder (Parquet and report; default ./corpus-results)")
    corpus.add_argument("--files-from", metavar="LIST", default=None,
                        help="a file with one path per line ('-': standard input)")
    corpus.add_argument("--resume", action="store_true",
                        help="skip files whose results are already in --out")
    corpus.add_argument("--time-limit", type=float, default=600.0, metavar="SECONDS",
                        help="time limit of one file's audit (default 600; 0: none)")
    return parser


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``splinecad`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command != "validate":
        return 2
    from splinecad.errors import ReportError

    try:
        if args.list_categories:
            from validation.cases import CATEGORIES

            print("\n".join(CATEGORIES))
            return 0
        from validation.corpus.cli import wants_corpus

        if wants_corpus(args):
            from validation.corpus.cli import run as run_corpus

            return run_corpus(args)
        if args.files:
            from validation.audit import validate_files

            return validate_files(args.files, report_dir=args.report,
                                  progress=not args.no_progress)
        from validation.cases import parse_categories
        from validation.runner import DEFAULT_CASES, validate_battery

        try:
            cats = parse_categories(args.category)
        except ValueError as exc:
            parser.error(str(exc))
        jobs = args.jobs if args.jobs is not None else max(1, min(2, os.cpu_count() or 1))
        return validate_battery(seed=args.seed, cases_per_category=args.cases or DEFAULT_CASES,
                                categories=cats, jobs=jobs, report_dir=args.report,
                                progress=not args.no_progress, pictures=not args.no_pictures)
    except ReportError as exc:
        print(f"splinecad validate: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
