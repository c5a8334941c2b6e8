"""Running one input: build, call, judge; in-process or in a forked child.

A worker process imports everything once, compiles the kernels (numba) once
and then runs many inputs.  Inputs that can kill a process (``isolate``:
OCCT's STEP reader on mutated text, VTK renders) run in a forked child of the
worker with their own time limit, so a SIGSEGV there costs a fork, not a
worker restart.
"""

from __future__ import annotations

import copy
import faulthandler
import os
import pickle
import re
import select
import signal
import tempfile
import time
import warnings
from typing import Any

import numpy as np

from .cases import Case
from .oracles import ORACLES

CRASH = "crash"
HANG = "hang"
ESCAPED = "escaped-exception"
ACCEPTED = "accepted-bad-input"
WRONG = "wrong-result"
NONFINITE = "nonfinite"
UNCLEAR = "unclear-message"
#: every kind that counts as a failure (UNCLEAR is reported, not counted)
FAILURE_KINDS = (CRASH, HANG, ESCAPED, ACCEPTED, WRONG, NONFINITE)


def base_namespace() -> dict[str, Any]:
    """Every name a case may use (the reproducers import the same)."""
    import math

    import splinecad
    from splinecad import basis, bezier, continuity, hermite, interpolate, knots, occ, plot, step
    from splinecad.bezier import BezierCurve
    from splinecad.cardinal import cardinal_spline
    from splinecad.continuity import continuity_at, join_continuity
    from splinecad.hermite import hermite_spline
    from splinecad.interpolate import interpolate_cubic

    from .helpers import mutate_step, threaded_first_call

    return {
        "np": np, "math": math, "pickle": pickle, "tempfile": tempfile,
        "BSplineCurve": splinecad.BSplineCurve, "BezierCurve": BezierCurve, "bezier": bezier,
        "knots": knots, "basis": basis, "hermite": hermite, "hermite_spline": hermite_spline,
        "cardinal_spline": cardinal_spline, "interpolate_cubic": interpolate_cubic,
        "interpolate": interpolate, "continuity_at": continuity_at,
        "join_continuity": join_continuity, "continuity": continuity, "occ": occ,
        "step": step, "plot": plot, "mutate_step": mutate_step,
        "threaded_first_call": threaded_first_call,
    }


def warm_up(ns: dict[str, Any]) -> None:
    """Compile every kernel once (polynomial/rational, Horner/de Boor, points/derivatives)."""
    bs = ns["BSplineCurve"]
    for p in (3, 7):
        k = ns["knots"].clamped_uniform(p + 3, p)
        pts = np.linspace(0, 1, 2 * (p + 3)).reshape(p + 3, 2)
        for w in (None, np.ones(p + 3)):
            c = bs(pts, k, p, weights=w)
            c(np.linspace(0, 1, 5))
            c.derivatives(0.3, 2)
            c.derivatives(1.0, 2, side="left")
            c.elevate_degree(1)


def _signature(exc: BaseException) -> str:
    msg = re.sub(r"[-+]?\d[\d.eE+-]*", "#", str(exc).splitlines()[0] if str(exc) else "")
    msg = re.sub(r"'[^']*'", "'…'", msg)
    return f"{type(exc).__module__}.{type(exc).__name__}: {msg[:70]}"


def _snapshot(values: dict[str, Any]) -> dict[str, Any]:
    return {k: copy.deepcopy(v) for k, v in values.items()}


def _changed(a: Any, b: Any) -> bool:
    try:
        if isinstance(a, np.ndarray):
            return not (a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))
        return bool(a != b) and not (isinstance(a, float) and a != a)
    except Exception:
        return False


def run_case(case: Case, base: dict[str, Any]) -> tuple[str, list[dict[str, Any]]]:
    """Run ``case`` in this process: ``(outcome, findings)``.

    Outcomes: ``passed`` (result checked), ``refused`` (a SplineError where
    refusing is allowed), ``rejected`` (malformed input correctly refused),
    ``failed`` (at least one finding).
    """
    from splinecad.errors import SplineError

    ns = dict(base)
    ns.update(_snapshot(case.values))
    ns["_seed"], ns["_index"], ns["_expr"] = case.seed, case.index, case.expr
    before = _snapshot(case.values)
    problems: list[tuple[str, str, str]] = []
    outcome = "passed"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with np.errstate(all="ignore"):
                for stmt in case.pre:
                    exec(stmt, ns)
                ns["result"] = eval(case.expr, ns)
    except SplineError as exc:
        if case.expect == "ok":
            problems.append((WRONG, f"refuses a valid input: {type(exc).__name__}",
                             str(exc)[:300]))
        elif case.expect == "error":
            outcome = "rejected"
            text = str(exc)
            shown = str(case.args.get("value", "")).strip("'\"")
            if case.argname and not any(name in text for name in case.argname) and not (
                    len(shown) > 3 and shown in text):
                problems.append((UNCLEAR, f"message does not name {case.argname[0]!r}"
                                 f" (slot {case.args.get('slot')})", text[:300]))
        else:
            outcome = "refused"
    except RecursionError as exc:
        problems.append((ESCAPED, _signature(exc), "recursion"))
    except Exception as exc:
        problems.append((ESCAPED, _signature(exc), f"{type(exc).__name__}: {str(exc)[:300]}"))
    else:
        if case.expect == "error":
            problems.append((ACCEPTED, f"accepts {case.args.get('slot')} = "
                             f"{_value_class(case.args.get('value', ''))}",
                             f"returned {_short(ns['result'])}"))
        elif case.oracle:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    with np.errstate(all="ignore"):
                        problems.extend(ORACLES[case.oracle](ns, case.args))
            except Exception as exc:  # the result broke the oracle: report, do not die
                problems.append((WRONG, f"result unusable: {_signature(exc)}",
                                 f"{type(exc).__name__}: {str(exc)[:300]}"))
    for k, v in before.items():
        if _changed(v, ns.get(k, v)):
            problems.append((WRONG, "modifies its input", f"{k} changed"))
    findings = [finding(case, kind, sig, detail) for kind, sig, detail in problems]
    if any(f["kind"] in FAILURE_KINDS for f in findings):
        outcome = "failed"
    return outcome, findings


def _value_class(value: str) -> str:
    return value if len(value) <= 40 else value[:37] + "..."


def _short(x: Any) -> str:
    s = repr(x)
    return s if len(s) < 120 else s[:117] + "..."


def finding(case: Case, kind: str, signature: str, detail: str) -> dict[str, Any]:
    return {"kind": kind, "function": case.function, "signature": signature, "detail": detail,
            "family": case.family, "index": case.index, "seed": case.seed, "code": case.code()}


def run_isolated(case: Case, base: dict[str, Any], limit: float) -> tuple[str, list[dict]]:
    """Run ``case`` in a forked child: a signal death is a crash, ``limit`` seconds a hang."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child
        os.close(r)
        faulthandler.disable()  # its death is the finding; no traceback dump on stderr
        try:
            res = run_case(case, base)
            data = pickle.dumps(res)
        except BaseException as exc:  # pragma: no cover - last resort
            data = pickle.dumps(("failed", [finding(case, ESCAPED, _signature(exc), str(exc))]))
        with os.fdopen(w, "wb") as fh:
            fh.write(data)
        os._exit(0)
    os.close(w)
    chunks = []
    deadline = time.monotonic() + limit
    with os.fdopen(r, "rb") as fh:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                return "failed", [finding(case, HANG, f"no answer in {limit:g} s",
                                          "killed (isolated child)")]
            ready, _, _ = select.select([fh], [], [], min(left, 1.0))
            if ready:
                chunk = os.read(fh.fileno(), 1 << 20)
                if not chunk:
                    break
                chunks.append(chunk)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        sig = signal.Signals(os.WTERMSIG(status)).name
        return "failed", [finding(case, CRASH, f"killed by {sig}", "isolated child died")]
    try:
        return pickle.loads(b"".join(chunks))
    except Exception:
        return "failed", [finding(case, CRASH, f"child exited with status {status}",
                                  "no result from the isolated child")]


def worker_main(conn: Any, seed: int, only: list[str] | None, state: Any,
                isolated_limit: float, tmp: str) -> None:
    """Serve batches of input indices from ``conn`` until it sends None."""
    from .generators import generate

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C stops the parent, which stops us
    os.makedirs(tmp, exist_ok=True)
    tempfile.tempdir = tmp
    # OCCT's STEP reader prints its diagnostics on the C-level stdout: silence it
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    state[0] = -1.0
    base = base_namespace()
    warm_up(base)
    conn.send(("ready", os.getpid()))
    onlyset = set(only) if only else None
    while True:
        msg = conn.recv()
        if msg is None:
            break
        batch_id, indices = msg
        findings: list[dict] = []
        outcomes: dict[str, dict[str, int]] = {}
        for index in indices:
            case = generate(seed, index, onlyset)
            state[1] = time.time()
            state[0] = float(index)
            cpu = time.process_time()
            if case.isolate:
                outcome, found = run_isolated(case, base, isolated_limit)
            else:
                outcome, found = run_case(case, base)
            state[0] = -1.0
            findings.extend(found)
            fam = outcomes.setdefault(case.family, {})
            fam[outcome] = fam.get(outcome, 0) + 1
            fam["cpu_us"] = fam.get("cpu_us", 0) + int(1e6 * (time.process_time() - cpu))
        _clean(tmp)
        conn.send(("done", batch_id, outcomes, findings))


def _clean(tmp: str) -> None:
    import shutil

    for name in os.listdir(tmp):
        shutil.rmtree(os.path.join(tmp, name), ignore_errors=True)
