"""Run the battery: every case of the chosen categories through every check.

Cases are independent and rebuilt from their names in the worker processes
(multiprocessing with the ``spawn`` context, which is safe with OCCT), so
``--jobs N`` changes the speed and never the results.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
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


def _worker_batch(batch: list[tuple[str, int, list[str] | None]]) -> list[CaseOutcome]:
    """A few cases in one task (what imap's chunksize did: fewer round trips)."""
    return [run_case(*args) for args in batch]


@contextlib.contextmanager
def occt_disabled() -> Iterator[None]:
    """Run the checks as if OCP were not installed (``splinecad validate --without-occt``):
    every OCCT comparison and the STEP round trip become n/a or skip."""
    from . import occt

    saved = occt.available, occt.step_functions
    occt.available = lambda: False  # type: ignore[assignment]
    occt.step_functions = lambda: None  # type: ignore[assignment]
    try:
        yield
    finally:
        occt.available, occt.step_functions = saved  # type: ignore[assignment]


def _init_worker(no_occt: bool) -> None:
    """Worker initializer: Ctrl-C is the parent's to handle (no tracebacks from workers);
    the worker lives for one battery, so ``--without-occt`` holds for its lifetime."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    usr1 = getattr(signal, "SIGUSR1", None)
    if usr1 is not None:  # as the CLI: kill -USR1 prints the worker's stacks
        import faulthandler

        try:
            faulthandler.register(usr1, all_threads=True, chain=False)
        except (RuntimeError, ValueError, OSError):
            pass
    if no_occt:
        occt_disabled().__enter__()


def run_battery(categories: list[str], cases_per_category: int, seed: int, *, jobs: int = 1,
                checks: list[str] | None = None, progress: bool = True,
                no_occt: bool = False) -> list[CaseOutcome]:
    """Run every case; results in case order whatever the number of processes.

    ``progress`` draws a progress line on stderr when it is a terminal.  On
    Ctrl-C the worker processes are terminated before ``KeyboardInterrupt``
    propagates.
    """
    from .progress import Progress

    names = case_names(categories, cases_per_category)
    tasks = [(n, seed, checks) for n in names]
    bar = Progress(len(tasks), jobs=jobs, enabled=progress)
    results: list[CaseOutcome] = []
    try:
        if jobs <= 1 or len(tasks) < 2:
            with occt_disabled() if no_occt else contextlib.nullcontext():
                for t in tasks:
                    results.append(_worker(t))
                    bar.update(1)
        else:
            import multiprocessing as mp
            import signal

            ctx = mp.get_context("spawn")
            # the workers ignore Ctrl-C from birth (an ignored signal stays ignored across
            # exec, and Python then installs no handler of its own), not only once their
            # initializer ran: a SIGINT while a worker still imports would kill it with a
            # traceback and make the pool start another one
            in_main = threading.current_thread() is threading.main_thread()
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
            try:
                pool = ctx.Pool(processes=min(jobs, len(tasks)), initializer=_init_worker,
                                initargs=(no_occt,))
            finally:
                if in_main:
                    signal.signal(signal.SIGINT, previous)
            try:
                # small chunks: the progress line moves case by case, not 40 at a time
                chunk = max(1, min(4, len(tasks) // (8 * jobs)))
                # (as batches of chunk cases with imap's chunksize 1: only then is its
                # iterator one whose next() takes a timeout, see _responsive)
                batches = [tasks[i: i + chunk] for i in range(0, len(tasks), chunk)]
                for batch in _responsive(pool.imap(_worker_batch, batches), len(batches)):
                    results.extend(batch)
                    bar.update(len(batch))
                pool.close()
                pool.join()
            except BaseException:
                _stop_pool(pool)
                raise
    finally:
        bar.close()
    return results


#: How often the main thread wakes while it waits for the next result.
_POLL = 0.25


def _responsive(results: Any, count: int) -> Iterator[Any]:
    """The ``count`` results of a pool's ``imap`` iterator (chunksize 1, whose ``next``
    takes a timeout), waited for in short slices.

    A blocking wait would not see Ctrl-C: a SIGINT the kernel delivers to one of
    the pool's threads (any thread may take a process-directed signal) sets
    Python's flag, but the main thread, blocked on a lock, runs no bytecode to
    raise it until the next result arrives -- a minute and more when a chunk of
    cases runs long (the open timeout of the Ctrl-C test: 60 s after SIGINT the
    battery was still waiting there; reproduced by sending SIGINT to another
    thread: 8.1 s, the task's length, against 1.0 s with this).
    """
    import multiprocessing as mp

    for _ in range(count):
        while True:
            try:
                item = results.next(timeout=_POLL)
            except mp.TimeoutError:
                continue
            break
        yield item


def _stop_pool(pool: Any, grace: float = 10.0) -> None:
    """Terminate a worker pool within ``grace`` seconds whatever state it is in.

    ``Pool.terminate`` drains the task queue and joins its handler threads,
    under locks that a worker can hold; once, in CI on a loaded machine, a
    Ctrl-C left the run going for over a minute (where it waited was not
    found).  So terminate runs in a daemon thread, and workers still alive
    after ``grace`` are killed outright (SIGKILL): the interrupt ends the run
    within seconds and leaves no worker behind.
    """
    workers = list(getattr(pool, "_pool", ()))
    stopper = threading.Thread(target=pool.terminate, name="splinecad-pool-stop", daemon=True)
    stopper.start()
    stopper.join(grace)
    # with the pool's own list again: workers it started meanwhile go too
    workers += [w for w in getattr(pool, "_pool", ()) if w not in workers]
    for proc in workers:
        if proc.is_alive():
            proc.kill()
    for proc in workers:
        proc.join(5.0)
    stopper.join(1.0)


def _bar(total: int, enabled: bool) -> Any:
    """A :class:`~validation.progress.Progress` line (kept for :mod:`validation.audit`)."""
    from .progress import Progress

    return Progress(total, enabled=enabled, label="audit")


__all__ = ["DEFAULT_CASES", "TOL", "CaseOutcome", "run_battery", "run_case"]


def occt_problem() -> str | None:
    """Why OCCT cannot be used here (None when it can): missing OCP or a broken OCP pair."""
    from . import occt

    if not occt.available():
        return ("OpenCASCADE is not importable (the OCP module of cadquery-ocp); install it"
                " with pip install 'splinecad[cad]' (or pip install cadquery-ocp), or run"
                " with --without-occt to check without it")
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover
        return None
    found = {}
    for dist in ("cadquery-ocp", "cadquery-ocp-novtk"):
        try:
            found[dist] = version(dist)
        except PackageNotFoundError:
            pass
    if len(set(found.values())) > 1:
        pins = " ".join(f"'{d}=={max(found.values())}'" for d in found)
        return (f"cadquery-ocp {found['cadquery-ocp']} and cadquery-ocp-novtk"
                f" {found['cadquery-ocp-novtk']} share the OCP/ folder and must be the same"
                f" version: pip install {pins}")
    return None


def validate_battery(*, seed: int = 0, cases_per_category: int = DEFAULT_CASES,
                     categories: list[str] | None = None, jobs: int = 1,
                     report_dir: str | os.PathLike[str] = "validation-report",
                     progress: bool = True, pictures: bool = True,
                     out: Any = None, without_occt: bool = False,
                     width: int | None = None) -> int:
    """Run the battery, print the summary, write the report; the exit code.

    0 when every check passed (OCCT discrepancies and skips do not fail), 1
    otherwise.  An unwritable report folder raises
    :class:`~splinecad.errors.ReportError` before any case is run.  The
    report is written into a staging folder next to ``report_dir`` and
    renamed into place at the end, so an interrupted run leaves no partial
    report (and an older report stays as it was).
    """
    from . import console, occt, report
    from .cases import parse_categories

    stream = out if out is not None else sys.stdout
    staging = report.staging_dir(report_dir)
    try:
        cats = parse_categories(categories)
        t0 = time.perf_counter()
        outcomes = run_battery(cats, cases_per_category, seed, jobs=jobs, progress=progress,
                               no_occt=without_occt)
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
                    f" {len(found['skipped'])} skipped; battery {elapsed:.1f} s with {jobs}"
                    f" job(s), seed {seed}")
        payload: dict[str, Any] = {
            "schema": report.SCHEMA_VERSION, "kind": "battery", "seed": seed,
            "cases_per_category": cases_per_category, "categories": cats, "checks": checks,
            "tolerance": TOL, "jobs": jobs, "seconds": round(elapsed, 3), "passed": passed,
            "headline": headline, "summary": summary, **found, "cases": cases,
            "occ_gaps": occt.missing_from_occ(), "without_occt": bool(without_occt),
        }
        payload["discrepancy_kinds"] = report.discrepancy_section(cases, seed, staging)
        problems: list[str] = []
        pics: list[dict[str, Any]] = []
        if pictures:
            pics, problems = report.make_pictures(cases, seed, checks, TOL, payload)
        payload["picture_problems"] = problems
        report.write_json(staging, {k: v for k, v in payload.items() if k != "viewer_curves"})
        report.write_html(staging, payload, pics)
        folder = report.publish(staging, report_dir)
    except BaseException:
        report.discard(staging)
        raise
    console.print_summary(payload, folder, stream=stream, width=width)
    return 0 if passed else 1
