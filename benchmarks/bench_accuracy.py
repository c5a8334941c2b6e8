"""Accuracy table: splinecad vs OCCT vs exact arithmetic, per derivative order D0..D3.

Run: ``PYTHONPATH=$PWD .venv/bin/python benchmarks/run.py accuracy`` (or this file).

Curves: every B-spline edge curve of the shared STEP corpus
(``../shared/corpus/step``, skipped when absent), the battery's cases
(``validation.cases``, seed 0), and a stress group built like the situations
where evaluation loses accuracy (short spans next to long ones, curves far
from the origin, coordinates scaled by 2^k, weights 1e6 apart).

Parameters (:func:`validation.accuracy.sample_parameters`): every knot from
both sides, random parameters in the shortest spans and their neighbours, and
parameters a few ulps inside each end of those spans.  At each one the exact
value comes from rational arithmetic on the same float data, and the table
prints, per source and order, the worst of

* ``ours/OCCT``: splinecad's error / max(OCCT's error, 4 ulps of the natural
  scale) -- issue 8's criterion is that this stays <= 2;
* splinecad's and OCCT's worst errors in ulps (2^-52) of the natural scale S_k
  (the span's k-th differenced control points with their knot factors);
* ``ours/tol``: splinecad's (Euclidean) error / the checks' condition-aware
  tolerance (:func:`validation.tolerance.derivative_bounds`), <= 1 when the
  evaluation is within what the validation suite allows;
* the ``ours/OCCT`` ratio for the per-span power-basis (Horner) form splinecad
  used before for degree <= 5 (``benchmarks/_power_basis.py``).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from _power_basis import PowerBasis  # noqa: E402  (benchmarks/ is on sys.path)

from splinecad import BSplineCurve
from splinecad.validation import accuracy as acc

ORDERS = 3
ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT.parent / "shared" / "corpus" / "step"
BATTERY_CASES = 8  # per category


def corpus_curves() -> list[tuple[str, BSplineCurve]]:
    if not CORPUS.is_dir():
        return []
    from splinecad import step

    out = []
    for path in sorted(CORPUS.glob("*.st*p")):
        for i, rec in enumerate(step.read_step(path)):
            out.append((f"{path.name}#{i}", rec.curve))
    return out


def battery_curves(seed: int = 0) -> list[tuple[str, BSplineCurve]]:
    from splinecad.validation import cases

    out = []
    for name in cases.case_names(list(cases.CATEGORIES), BATTERY_CASES):
        try:
            out.append((name, cases.make_case(name, seed).curve))
        except cases.CaseUnavailable:
            continue
    return out


def stress_curves(seed: int = 0) -> list[tuple[str, BSplineCurve]]:
    """Short spans next to long ones (as in real files), far offsets, 2^k scales, weights."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(24):
        p = int(rng.integers(2, 9))
        n = int(rng.integers(p + 3, p + 12))
        inner = np.sort(rng.uniform(0, 1, n - p - 1))
        j = int(rng.integers(0, inner.size))
        h = 10.0 ** -rng.uniform(3, 9)
        inner = np.sort(np.concatenate([inner[: j], [inner[j], inner[j] + h], inner[j + 1:]]))
        inner = inner[inner < 1.0][: n - p]
        n = inner.size + p + 1
        kn = np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])
        pts = rng.uniform(-1, 1, (n, 3))
        kind = i % 4
        w = None
        if kind == 1:
            pts = pts + rng.uniform(-1, 1, 3) * 1e5
        elif kind == 2:
            pts = np.ldexp(pts, int(rng.integers(-600, 600)))
        elif kind == 3:
            w = 10.0 ** rng.uniform(-3, 3, n)
        out.append((f"stress/{i} (p={p}, h={h:.0e}, kind={kind})",
                    BSplineCurve(pts, kn, p, weights=w)))
    return out


def _power_errors(curve: BSplineCurve, params: list[tuple[float, str]],
                  tally: acc.Tally) -> None:
    """The old power-basis form's ratio, measured like splinecad's (OCCT as the peer)."""
    acc.compare(curve, params, ORDERS, tally, evaluate=PowerBasis(curve).derivatives)


def measure(curves: list[tuple[str, BSplineCurve]], seed: int = 0
            ) -> tuple[acc.Tally, acc.Tally]:
    rng = np.random.default_rng(seed)
    tally = acc.Tally(ORDERS)
    power = acc.Tally(ORDERS)
    for label, c in curves:
        params = acc.sample_parameters(c, rng, per_span=1, max_spans=6, near=(1,))
        acc.compare(c, params, ORDERS, tally, label)
        if c.degree <= 5:
            _power_errors(c, params, power)
    return tally, power


def main() -> list[dict[str, object]]:
    rows: list[dict[str, object]] = []
    groups = [("corpus", corpus_curves()), ("battery", battery_curves()),
              ("stress", stress_curves())]
    print(f"{'source':8s} {'curves':>6s} {'points':>7s} {'order':>5s} {'ours/OCCT':>10s}"
          f" {'ours ulps':>10s} {'OCCT ulps':>10s} {'ours/tol':>9s} {'old power/OCCT':>15s}"
          "  worst at")
    for name, curves in groups:
        if not curves:
            print(f"{name:8s} (no curves: {CORPUS} not found)")
            continue
        t0 = time.perf_counter()
        tally, power = measure(curves)
        for k in range(ORDERS + 1):
            where = tally.worst[k]
            at = "" if where is None else f"{where[0]} u={where[1]!r} {where[2]}"
            print(f"{name:8s} {len(curves):6d} {tally.points:7d} {'D' + str(k):>5s}"
                  f" {tally.ratio[k]:10.2f} {tally.ours_ulps[k]:10.1f}"
                  f" {tally.occt_ulps[k]:10.1f} {tally.bound_ratio[k]:9.3f}"
                  f" {power.ratio[k]:15.3g}  {at}")
            rows.append(dict(source=name, order=k, ratio=tally.ratio[k],
                             ours_ulps=tally.ours_ulps[k], occt_ulps=tally.occt_ulps[k],
                             power_ratio=power.ratio[k], points=tally.points,
                             tolerance_ratio=tally.bound_ratio[k]))
        print(f"{name:8s} points above {acc.FACTOR:g}x OCCT (and the floor):"
              f" {len(tally.failures)}; old power basis: {len(power.failures)}"
              f"  ({time.perf_counter() - t0:.0f} s)")
    return rows


if __name__ == "__main__":
    main()
