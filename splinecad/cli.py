"""The ``splinecad`` command.

``splinecad validate [FILE.step ...]`` runs the validation battery (or audits
STEP files); see :mod:`validation`.
"""

from __future__ import annotations

import argparse
import sys


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="splinecad", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    val = sub.add_parser("validate", help="cross-check splinecad against OpenCASCADE")
    val.add_argument("files", nargs="*", help="STEP files to audit (default: the built-in battery)")
    val.add_argument("--seed", type=int, default=0)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "validate":
        from validation.quick import run

        return run(seed=args.seed)
    return 2


if __name__ == "__main__":
    sys.exit(main())
