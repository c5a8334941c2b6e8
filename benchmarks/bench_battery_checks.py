"""CPU seconds per battery check over a whole battery (one process, no workers).

Run: ``python benchmarks/bench_battery_checks.py [--seed S] [--cases N] [CHECK ...]``.

Every case of the battery is built once; each check (all by default) runs on
every case and its CPU time (``time.process_time``, so the machine's load
matters less than in wall-clock figures) is summed per check.  This is how
the toolkit checks' share of the battery is measured.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

from splinecad.validation.cases import CATEGORIES, case_names, make_case
from splinecad.validation.checks import CHECKS
from splinecad.validation.checks.base import Context


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cases", type=int, default=30)
    ap.add_argument("checks", nargs="*")
    args = ap.parse_args([] if argv is None else argv)
    names = args.checks or list(CHECKS)
    spent: dict[str, float] = defaultdict(float)
    worst: dict[str, tuple[float, str]] = {}
    for case_name in case_names(list(CATEGORIES), args.cases):
        case = make_case(case_name, args.seed)
        ctx = Context(case)
        for check in names:
            t0 = time.process_time()
            try:
                CHECKS[check](ctx)
            except Exception as exc:  # noqa: BLE001  (timing only; the battery reports it)
                print(f"{case_name} {check}: {type(exc).__name__}: {exc}")
            dt = time.process_time() - t0
            spent[check] += dt
            if dt > worst.get(check, (0.0, ""))[0]:
                worst[check] = (dt, case_name)
    total = sum(spent.values())
    print(f"{'check':18s} {'CPU s':>8s} {'share':>6s}  slowest case")
    for check in names:
        w = worst.get(check, (0.0, ""))
        print(f"{check:18s} {spent[check]:8.2f} {spent[check] / total:6.1%}  {w[1]} {w[0]:.2f} s")
    print(f"{'total':18s} {total:8.2f}")


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
