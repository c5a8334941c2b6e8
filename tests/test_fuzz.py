"""The fuzz suite (validation/fuzz): its referee, its runner, and a short slice of it (CI).

The slice runs a few hundred generated inputs of every family in one worker
process.  A finding fails the test unless it is one of the open items of
issue 10 / issue 9 listed in ``KNOWN_OPEN`` (kind, function, signature
prefix, the item it waits for); those make their kind's test xfail with the
item named, so nothing is excluded silently.  Once the fixes land on main,
the entries stop matching and the kinds pass.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from splinecad import BSplineCurve, knots
from splinecad.validation.fuzz import run
from splinecad.validation.fuzz.cases import Case
from splinecad.validation.fuzz.exact import EPS, compare, reference
from splinecad.validation.fuzz.generators import generate
from splinecad.validation.fuzz.oracles import derivatives as derivatives_oracle
from splinecad.validation.fuzz.oracles import operation as operation_oracle
from splinecad.validation.fuzz.report import deduplicate
from splinecad.validation.fuzz.worker import FAILURE_KINDS, base_namespace, run_case, run_isolated

SLICE_SEED = 20261215
SLICE_INPUTS = 300

#: (kind, function prefix, signature prefix, the open item it waits for): what the
#: held-out runs still find after the issue-10 fixes.  Empty since the run on seed
#: 97804 (README, Reliability): its elevate_degree refusals are fixed and it found no
#: STEP crash or STEP wrong result (the open issue-9 entries were dropped with it)
KNOWN_OPEN: list[tuple[str, str, str, str]] = []


def known_item(f: dict) -> str | None:
    """The open item a finding waits for, or None for a new finding."""
    for kind, fn, sig, item in KNOWN_OPEN:
        if f["kind"] == kind and f["function"].startswith(fn) and f["signature"].startswith(sig):
            return item
    return None


@pytest.fixture(scope="module")
def fuzz_slice():
    return run(SLICE_INPUTS, seed=SLICE_SEED, jobs=1, input_limit=30.0)


@pytest.mark.parametrize("kind", FAILURE_KINDS)
def test_slice_finds_nothing_new(fuzz_slice, kind: str) -> None:
    found = [f for f in fuzz_slice.findings if f["kind"] == kind]
    new = [g for g in deduplicate([f for f in found if known_item(f) is None])]
    assert not new, "new fuzz findings:\n" + "\n\n".join(
        f"[{g['kind']}] {g['function']}: {g['signature']} ({g['detail']})\n{g['code']}"
        for g in new[:5])
    items = sorted({known_item(f) or "" for f in found})
    if items:
        pytest.xfail(f"{len(found)} {kind} finding(s) waiting for: " + "; ".join(items))


def test_slice_runs_every_family(fuzz_slice) -> None:
    assert fuzz_slice.inputs == SLICE_INPUTS
    assert {"eval", "ops", "families", "bad-args", "occ", "step-mutation"} <= set(
        fuzz_slice.outcomes)
    passed = sum(o.get("passed", 0) for o in fuzz_slice.outcomes.values())
    rejected = fuzz_slice.outcomes["bad-args"].get("rejected", 0)
    assert passed > SLICE_INPUTS // 3 and rejected > 0


# -- the referee ------------------------------------------------------------------------
def test_reference_is_exact_on_a_known_cubic() -> None:
    c = BSplineCurve([[0.0], [1.0], [3.0], [2.0]], knots.clamped_uniform(4, 3), 3)
    ref = reference(c, 0.5, 4)
    # the Bezier cubic at 1/2 and its derivatives, by hand
    assert [float(v[0]) for v in ref.value] == [1.75, 3.0, -6.0, -24.0, 0.0]
    assert all(float(b[0]) < 1e-13 * (1 + abs(float(v[0]))) for b, v in zip(ref.bound, ref.value))


def test_compare_flags_errors_beyond_the_bound_and_only_those() -> None:
    rng = np.random.default_rng(0)
    p = 4
    pts = rng.uniform(-1, 1, (9, 2))
    c = BSplineCurve(pts + 1e6, knots.clamped_uniform(9, p), p)
    d = c.derivatives(0.37, 3)
    ref = reference(c, 0.37, 3)
    assert compare(d, ref)[0] is None
    worse = d.copy()
    worse[2, 1] += 1e3 * float(ref.bound[2][1]) + 1e-9 * abs(worse[2, 1])
    assert compare(worse, ref)[0] == "wrong"
    worse = d.copy()
    worse[1, 0] = math.nan
    assert compare(worse, ref)[0] == "nonfinite"
    # a derivative's bound follows the differenced control points, not the curve's
    # distance to the origin (the points' own rounding enters D0 only)
    near = reference(BSplineCurve(pts, c.knots, p), 0.37, 3)
    assert float(ref.bound[0][0]) > 1e5 * float(near.bound[0][0])
    for k in (1, 2, 3):
        assert 0.5 < float(ref.bound[k][0] / near.bound[k][0]) < 2.0
        assert float(ref.bound[k][0]) < 1e3 * EPS * float(abs(ref.value[k][0]) + 1)


def test_oracle_reports_a_wrong_derivative() -> None:
    c = BSplineCurve([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]],
                     knots.clamped_uniform(4, 3), 3)
    t = np.array([0.25, 0.5])
    good = c.derivatives(t, 2)
    ns = {"c": c, "t": t, "result": good, "_expr": "c.derivatives(t, 2)"}
    args = {"n": 2, "side": "right", "wrap": False}
    assert derivatives_oracle(ns, args) == []
    bad = good.copy()
    bad[1, 2, 1] += 1e-10 * np.abs(good).max()
    problems = derivatives_oracle(dict(ns, result=bad), args)
    assert problems and problems[0][0] == "wrong-result" and problems[0][1].startswith("D2")


def test_reversal_of_a_closed_curve_with_an_ulp_wide_span() -> None:
    # seed 61843 input 80384: a closed degree-1 curve crossing 6.3e5 in a span one ulp
    # (5.6e-17) wide; its reflection a + b - k rounds that span to 1.1e-16, so pointwise
    # comparison at the same parameter was 4.2e5 off. The reversal is the exact
    # reflection of the data (up to the knots' rounding), which the oracle now checks.
    p = [[833401.6239851435], [-416700.81199257175], [-0.0], [-208350.40599628587],
         [-416700.81199257175], [-416700.81199257175]]
    k = [0.0, 0.3014447754875713, 0.30144477548757137, 0.5453773488539567,
         0.5453773488539568, 0.9742777519618434, 1.0]
    c = BSplineCurve.closed(p, 1, knots=k)
    ns = {"c": c, "result": c.reversed(), "_seed": 61843, "_index": 80384}
    assert operation_oracle(ns, {"op": "reversed"}) == []
    # a "reversal" that is not one still fails: the curve itself, and the curve
    # reversed twice (the same data as c, not its reflection)
    assert operation_oracle(dict(ns, result=c.transformed([[-1.0]])), {"op": "reversed"})
    assert operation_oracle(dict(ns, result=c.reversed().reversed()), {"op": "reversed"})


# -- cases, reproducers and isolation -----------------------------------------------------
def test_inputs_are_reproducible_and_reproducers_run() -> None:
    base = base_namespace()
    for index in range(40):
        a, b = generate(7, index), generate(7, index)
        assert a.code() == b.code()
        if a.isolate or a.family in ("step", "occ", "threads"):
            continue
        ns: dict = {}
        try:
            exec(compile(a.code().replace("print(result)", ""), "<repro>", "exec"), ns)
        except Exception as exc:  # a reproducer may raise: then run_case reports the same
            outcome, found = run_case(a, base)
            assert outcome in ("rejected", "refused", "failed"), (exc, a.code())


def test_bad_input_outcomes_are_classified() -> None:
    base = base_namespace()
    refused = Case("bad-args", "knots.clamped_uniform", {}, [],
                   "knots.clamped_uniform(2, 3)", "error", argname=("n_control",))
    assert run_case(refused, base) == ("rejected", [])
    escaped = Case("bad-args", "int", {}, [], "int('x')", "error")
    outcome, found = run_case(escaped, base)
    assert outcome == "failed" and found[0]["kind"] == "escaped-exception"
    accepted = Case("bad-args", "abs", {}, [], "abs(-1)", "error")
    assert run_case(accepted, base)[1][0]["kind"] == "accepted-bad-input"


def test_isolated_crash_and_hang_are_caught() -> None:
    base = base_namespace()
    crash = Case("selftest", "os.abort", {}, ["import os"], "os.abort()", "ok", isolate=True)
    outcome, found = run_isolated(crash, base, 20.0)
    assert found[0]["kind"] == "crash" and "SIGABRT" in found[0]["signature"]
    hang = Case("selftest", "time.sleep", {}, ["import time"], "time.sleep(60)", "ok",
                isolate=True)
    outcome, found = run_isolated(hang, base, 1.0)
    assert found[0]["kind"] == "hang"


def test_runner_survives_a_dying_worker_and_a_hang() -> None:
    res = run(2, seed=1, jobs=1, only=["selftest_crash"], input_limit=10.0)
    assert [f["kind"] for f in res.findings] == ["crash", "crash"] and res.restarts == 2
    res = run(1, seed=1, jobs=1, only=["selftest_hang"], input_limit=2.0)
    assert [f["kind"] for f in res.findings] == ["hang"] and res.inputs == 1
