"""The splinecad command.

splinecad validate runs the validation battery (every case category through
every check, cross-checked against OpenCASCADE) and writes a report folder;
splinecad validate FILE.step [...] audits the B-spline curves of STEP files;
splinecad validate PATH... --scheduler ADDRESS (or --out DIR for an embedded
cluster) audits a whole corpus on Dask into Parquet (validation.corpus).
Exit codes: 0 when everything passed, 1 when a check failed, 2 for a usage error,
a missing OpenCASCADE or an unwritable report folder, 130 when interrupted (Ctrl-C).
The STEP audit's exit codes are bit flags that add up: 1 a file could not be read
or is corrupted (each problem names its STEP entity), 4 a file-quality failure (a
gap), 8 a kernel failure (splinecad outside its rounding bound of the exact value);
warnings never fail.

Examples
--------
>>> from splinecad.cli import build_parser
>>> args = build_parser().parse_args(["validate", "--cases", "3", "--category", "bezier,periodic"])
>>> args.cases, args.category
(3, ['bezier', 'periodic'])
"""

from __future__ import annotations

import argparse
import io
import os
import sys
from typing import Any, NoReturn

#: Exit code of an interrupted run (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors that name the command and the bad value."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n"
                     f"(run '{self.prog} --help' for the options)\n")


def _version() -> str:
    from . import __version__

    return f"splinecad {__version__}"


def _category_list(text: str) -> list[str]:
    """``--category`` values: known names or ``prefix*``, comma-separated; never empty."""
    from splinecad.validation.cases import CATEGORIES, parse_categories

    parts = [p.strip() for p in text.split(",")]
    if not text.strip() or not any(parts):
        raise argparse.ArgumentTypeError(
            f"empty category name {text!r}; choose from {', '.join(CATEGORIES)}")
    bad = [p for p in parts if p and not (p in CATEGORIES or (
        p.endswith("*") and any(c.startswith(p[:-1]) for c in CATEGORIES)))]
    if bad:
        raise argparse.ArgumentTypeError(
            f"unknown category {bad[0]!r}; choose from {', '.join(CATEGORIES)}"
            " (or a prefix with '*', e.g. 'c2-*')")
    return parse_categories([text])


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def add_validate_arguments(val: argparse.ArgumentParser) -> None:
    """The options of ``splinecad validate`` (one place to add more)."""
    val.add_argument("files", nargs="*", metavar="FILE.step",
                     help="STEP files (.step/.stp/.p21, any case) or folders (searched"
                          " recursively) to audit (default: run the built-in battery)")
    val.add_argument("--seed", type=int, default=0, help="battery seed (default 0)")
    val.add_argument("--cases", type=_positive, default=None, metavar="N",
                     help="cases per category (default 30)")
    val.add_argument("--category", action="extend", type=_category_list, default=None,
                     metavar="NAME",
                     help="only these categories (repeatable or comma-separated; 'c2-*')")
    val.add_argument("--jobs", type=_positive, default=None, metavar="N",
                     help="worker processes (default: the number of CPUs, at most 2)")
    val.add_argument("--report", default=None, metavar="DIR",
                     help="report folder (default ./validation-report for the battery,"
                          " ./step-audit-report for STEP files)")
    val.add_argument("--timeout", type=_positive, default=300, metavar="SECONDS",
                     help="STEP audit: time limit per file (default 300)")
    val.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                     help="progress line on stderr (default: only when it is a terminal)")
    val.add_argument("--no-pictures", action="store_true", help="skip the report's pictures")
    val.add_argument("--without-occt", action="store_true",
                     help="run without OpenCASCADE (its checks become n/a); without this"
                          " flag a missing OCP is an error")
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``splinecad`` command."""
    parser = _Parser(prog="splinecad", description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=_Parser)
    val = sub.add_parser(
        "validate", help="cross-check splinecad against OpenCASCADE, or audit STEP files",
        description="Run the validation battery (no FILE) or audit STEP files. Exit code 0:"
                    " everything passed; 1: a check failed; 2: usage error, OpenCASCADE"
                    " missing or report folder not writable; 130: interrupted. STEP audit:"
                    " bit flags that add up: 1 unreadable or corrupted file, 4 file-quality"
                    " failure,"
                    " 8 kernel failure (warnings never fail).")
    add_validate_arguments(val)
    return parser


def _progress(args: argparse.Namespace) -> bool:
    if args.progress is not None:
        return bool(args.progress)
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


def _validate(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.list_categories:
        from splinecad.validation.cases import CATEGORIES

        print("\n".join(CATEGORIES))
        return 0
    from splinecad.validation.corpus.cli import wants_corpus

    if wants_corpus(args):
        from splinecad.validation.corpus.cli import run as run_corpus

        return run_corpus(args, progress=_progress(args))
    if args.files:
        from splinecad.validation.audit import validate_files

        kwargs: dict[str, Any] = {"progress": _progress(args), "jobs": args.jobs,
                                  "timeout": float(args.timeout)}
        if args.report is not None:
            kwargs["report_dir"] = args.report
        return int(validate_files(args.files, **kwargs))
    from splinecad.validation.runner import DEFAULT_CASES, occt_problem, validate_battery

    if not args.without_occt:
        problem = occt_problem()
        if problem:
            print(f"splinecad validate: error: {problem}", file=sys.stderr)
            return 2
    jobs = args.jobs if args.jobs is not None else max(1, min(2, os.cpu_count() or 1))
    return validate_battery(seed=args.seed, cases_per_category=args.cases or DEFAULT_CASES,
                            categories=args.category, jobs=jobs,
                            report_dir=args.report or "validation-report",
                            progress=_progress(args), pictures=not args.no_pictures,
                            without_occt=args.without_occt)


def _stack_dumps_on_sigusr1() -> None:
    """``kill -USR1 <pid>`` prints every thread's Python stack to stderr (POSIX): how to see
    where a long or stuck run is without stopping it."""
    import faulthandler
    import signal

    usr1 = getattr(signal, "SIGUSR1", None)
    if usr1 is not None:
        try:
            faulthandler.register(usr1, all_threads=True, chain=False)
        except (RuntimeError, ValueError, io.UnsupportedOperation):  # no usable stderr
            pass


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``splinecad`` console script; returns the exit code."""
    if argv is None:  # the console script, not a call from Python code
        _stack_dumps_on_sigusr1()
    parser = build_parser()
    args = parser.parse_args(argv)
    from .errors import ReportError

    try:
        if args.command == "validate":
            return _validate(args, parser)
        return 2
    except ReportError as exc:
        print(f"splinecad {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (the interpreter closes it)
        return 1
    except KeyboardInterrupt:
        print(f"splinecad {args.command}: interrupted; no report written", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
