"""Command line: ``python -m validation.fuzz --inputs N --jobs 2 --seed S --out DIR``."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from .generators import FAMILY_OF
from .report import counts_by_kind, deduplicate, summary_text, write
from .runner import run
from .worker import FAILURE_KINDS


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m validation.fuzz", description=__doc__)
    ap.add_argument("--inputs", type=int, default=100_000, help="number of inputs (100000)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (2)")
    ap.add_argument("--seed", type=int, default=None,
                    help="run seed (default: from the clock; printed, so a run can be repeated)")
    ap.add_argument("--start", type=int, default=0, help="first input index (0)")
    ap.add_argument("--out", type=Path, default=Path("fuzz-report"),
                    help="folder for findings.json and summary.md (fuzz-report)")
    ap.add_argument("--generator", action="append", choices=sorted(FAMILY_OF),
                    help="only these input generators (repeatable)")
    ap.add_argument("--batch", type=int, default=40, help="inputs per worker batch (40)")
    ap.add_argument("--input-limit", type=float, default=20.0,
                    help="seconds before an input counts as a hang (20)")
    ap.add_argument("--batch-limit", type=float, default=900.0,
                    help="seconds before a batch counts as a hang (900)")
    ap.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="a progress line every 10 s on stderr (default: only on a terminal)")
    ap.add_argument("--strict", action="store_true",
                    help="exit 1 when any failure (not unclear-message) was found")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    seed = args.seed if args.seed is not None else int(time.time()) % 1_000_000
    print(f"splinecad fuzz: {args.inputs} inputs, seed {seed}, {args.jobs} workers",
          file=sys.stderr, flush=True)
    progress = sys.stderr.isatty() if args.progress is None else args.progress

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    res = run(args.inputs, seed=seed, jobs=args.jobs, batch=args.batch,
              input_limit=args.input_limit, batch_limit=args.batch_limit,
              only=args.generator, start=args.start, progress=progress)
    meta = {"inputs": res.inputs, "seed": seed, "jobs": args.jobs, "wall": res.wall,
            "cpu": res.cpu,
            "restarts": res.restarts, "start": args.start, "generators": args.generator,
            "interrupted": res.interrupted,
            "command": "python -m validation.fuzz " + " ".join(argv or sys.argv[1:])}
    jpath, mpath = write(args.out, meta, res.outcomes, res.findings)
    counts = counts_by_kind(res.findings)
    groups = deduplicate(res.findings)
    distinct = {k: sum(1 for g in groups if g["kind"] == k) for k in counts}
    print(summary_text(meta, res.outcomes, counts, distinct, groups, reproducers=False))
    for g in groups[:40]:
        print(f"  [{g['kind']}] {g['function']}: {g['signature']}  x{g['count']}"
              f"  (index {g['index']})")
    print(f"\nreport: {mpath}  data: {jpath}")
    failures = sum(counts[k] for k in FAILURE_KINDS)
    return 1 if (args.strict and failures) else 0


if __name__ == "__main__":
    sys.exit(main())
