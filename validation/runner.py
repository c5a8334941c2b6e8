"""Run the battery: every case of the chosen categories through every check.

Cases are independent and rebuilt from their names in the worker processes
(multiprocessing with the ``spawn`` context, which is safe with OCCT), so
``--jobs N`` changes the speed and never the results.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from .cases import CaseUnavailable, case_names, make_case
from .checks import CHECKS, TOL, run_checks
from .checks.base import ERROR, FAIL, SKIP, CheckResult

#: Cases per category of the default battery (sized for `make validate` < 60 s on 2 cores).
DEFAULT_CASES = 30


@dataclass
class CaseOutcome:
    """Everything measured on one case (JSON-ready through :meth:`to_dict`)."""

    name: str
    category: str
    index: int
    description: str
    curve: dict[str, Any]
    results: list[CheckResult] = field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "category": self.category, "index": self.index,
                "description": self.description, "curve": self.curve,
                "seconds": round(self.seconds, 4),
                "checks": [r.to_dict() for r in self.results]}

    @property
    def failed(self) -> bool:
        return any(r.status in (FAIL, ERROR) for r in self.results)


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence OCCT's C++ messages written to file descriptor 1 (STEP statistics)."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def run_case(name: str, seed: int, checks: list[str] | None = None) -> CaseOutcome:
    """Build one case from its name and seed and run the checks on it."""
    t0 = time.perf_counter()
    category, _, idx = name.rpartition("/")
    try:
        case = make_case(name, seed)
    except CaseUnavailable as exc:
        out = CaseOutcome(name, category, int(idx), str(exc), {})
        out.results = [CheckResult(c, SKIP, detail=str(exc)) for c in checks or CHECKS]
        return out
    except Exception as exc:  # building the case is part of what is validated
        out = CaseOutcome(name, category, int(idx), f"case construction failed: {exc}", {})
        out.results = [CheckResult("construction", ERROR,
                                   detail=f"{type(exc).__name__}: {exc}")]
        return out
    c = case.curve
    info = {"degree": c.degree, "n_control": c.n_control, "dim": c.dim,
            "rational": c.is_rational, "periodic": c.is_periodic, "clamped": c.is_clamped,
            "domain": list(c.domain), "size": c.size}
    out = CaseOutcome(name, category, case.index, case.description, info)
    with _quiet_stdout():
        out.results = run_checks(case, checks)
    out.seconds = time.perf_counter() - t0
    return out


def _worker(args: tuple[str, int, list[str] | None]) -> CaseOutcome:
    return run_case(*args)


def run_battery(categories: list[str], cases_per_category: int, seed: int, *, jobs: int = 1,
                checks: list[str] | None = None, progress: bool = True) -> list[CaseOutcome]:
    """Run every case; results in case order whatever the number of processes."""
    names = case_names(categories, cases_per_category)
    tasks = [(n, seed, checks) for n in names]
    bar = _bar(len(tasks), progress)
    results: list[CaseOutcome] = []
    try:
        if jobs <= 1 or len(tasks) < 2:
            for t in tasks:
                results.append(_worker(t))
                bar.update(1)
        else:
            import multiprocessing as mp

            ctx = mp.get_context("spawn")
            with ctx.Pool(processes=min(jobs, len(tasks))) as pool:
                for r in pool.imap(_worker, tasks, chunksize=max(1, len(tasks) // (8 * jobs))):
                    results.append(r)
                    bar.update(1)
    finally:
        bar.close()
    return results


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _bar(total: int, enabled: bool) -> Any:
    if not enabled:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, desc="validate", unit="case", file=sys.stderr, leave=False)


__all__ = ["DEFAULT_CASES", "TOL", "CaseOutcome", "run_battery", "run_case"]


def validate_battery(*, seed: int = 0, cases_per_category: int = DEFAULT_CASES,
                     categories: list[str] | None = None, jobs: int = 1,
                     report_dir: str | os.PathLike[str] = "validation-report",
                     progress: bool = True, pictures: bool = True,
                     out: Any = None) -> int:
    """Run the battery, print the summary table, write the report; the exit code.

    0 when every check passed (OCCT discrepancies and skips do not fail), 1
    otherwise.  An unwritable report folder raises
    :class:`~splinecad.errors.ReportError` before any case is run.
    """
    from . import occt, report
    from .cases import parse_categories

    stream = out if out is not None else sys.stdout
    folder = report.prepare_report_dir(report_dir)
    cats = parse_categories(categories)
    t0 = time.perf_counter()
    outcomes = run_battery(cats, cases_per_category, seed, jobs=jobs, progress=progress)
    elapsed = time.perf_counter() - t0
    cases = [o.to_dict() for o in outcomes]
    checks = list(CHECKS)
    summary = report.summarize(cases, checks)
    found = report.findings(cases)
    n_results = sum(len(c["checks"]) for c in cases)
    failed = len(found["failures"])
    passed = failed == 0
    headline = (f"{len(cases)} cases in {len(cats)} categories, {n_results} check results:"
                f" {failed} failed, {len(found['occt_discrepancies'])} OCCT discrepancies,"
                f" {len(found['skipped'])} skipped; battery {elapsed:.1f} s with {jobs} job(s),"
                f" seed {seed}")
    payload: dict[str, Any] = {
        "schema": report.SCHEMA_VERSION, "kind": "battery", "seed": seed,
        "cases_per_category": cases_per_category, "categories": cats, "checks": checks,
        "tolerance": TOL, "jobs": jobs, "seconds": round(elapsed, 3), "passed": passed,
        "headline": headline, "summary": summary, **found, "cases": cases,
        "occ_gaps": occt.missing_from_occ(),
    }
    problems: list[str] = []
    pics: list[tuple[str, bytes]] = []
    if pictures:
        pics, problems = report.make_pictures(cases, seed, checks, TOL)
    payload["picture_problems"] = problems
    report.write_json(folder, payload)
    report.write_html(folder, payload, pics)
    print(report.format_table(summary, checks), file=stream)
    for item in found["failures"][:20]:
        print(f"FAIL {item['case']} [{item['check']}] {item['text']}", file=stream)
    if len(found["failures"]) > 20:
        print(f"... {len(found['failures']) - 20} more failures in results.json", file=stream)
    print(headline, file=stream)
    print(f"report: {folder / 'report.html'}", file=stream)
    return 0 if passed else 1
