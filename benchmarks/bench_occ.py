"""splinecad vs OpenCASCADE: evaluation speed and STEP round-trip error.

Run: ``python benchmarks/bench_occ.py`` (or through ``benchmarks/run.py``).

1. Evaluation speed on a 3D cubic with 1000 control points (clamped uniform):
   splinecad's vectorized evaluation at 1,000,000 parameters against OCCT's
   ``Geom_BSplineCurve.D0`` and ``BSplCLib.D0_s`` (raw arrays) called in a
   Python loop (timed on 100,000 parameters and scaled by 10, which is what
   a Python user of OCP pays).  Agreement is checked first.
2. Accuracy by degree: D0..D3 of random clamped curves against 60-digit
   arithmetic (the oracle of tests/test_occ.py), relative to each
   derivative's control-polygon scale, for OCCT and splinecad.
3. STEP round trip: random curves (open, rational, closed, magnitudes from
   1e-3 to 1e3, a few extreme values) written with ``precision="exact"``
   (splinecad) and ``precision="occt"`` (OCCT's default 12-digit writer), read
   back with OCCT's plain ``STEPControl_Reader``; the largest relative change
   of a knot, pole or weight and how many curves came back bit for bit.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from _timing import median_time  # noqa: E402  (benchmarks/ is on sys.path)

from splinecad import BSplineCurve, knots, occ, step

REPEATS = 5
N_OCCT = 100_000


def evaluation_rows() -> list[tuple[str, float, str]]:
    from OCP.BSplCLib import BSplCLib
    from OCP.gp import gp_Pnt

    rng = np.random.default_rng(0)
    c = BSplineCurve(rng.uniform(-1, 1, (1000, 3)), knots.clamped_uniform(1000, 3), 3)
    g = occ.to_occ(c)
    t_all = np.linspace(0, 1, 1_000_000)
    t_occ = t_all[:: len(t_all) // N_OCCT][:N_OCCT].tolist()
    pnt = gp_Pnt()

    def occ_value() -> None:
        for u in t_occ:
            g.D0(u, pnt)

    poles, flat = g.Poles(), g.KnotSequence()

    def bsplclib() -> None:
        for u in t_occ:
            BSplCLib.D0_s(u, 0, 3, False, poles, None, flat, None, pnt)

    # agreement first
    sample = np.array(t_occ[:2000])
    ours = c(sample)
    theirs = occ.occ_derivatives(g, sample, 0)[:, 0]
    err = float(np.abs(ours - theirs).max() / c.size)
    if not err <= 1e-12:
        raise AssertionError(f"splinecad and OCCT differ by {err:.2e} relative")
    scale = len(t_all) / N_OCCT
    t_ours = median_time(lambda: c(t_all))
    t_d1 = median_time(lambda: c.derivatives(t_all, 1))
    t_occt = median_time(occ_value, 3) * scale
    t_bspl = median_time(bsplclib, 3) * scale
    return [
        ("splinecad curve(t), 1e6 parameters", t_ours, "1"),
        ("splinecad derivatives(t, 1), 1e6", t_d1, f"{t_d1 / t_ours:.2f}"),
        ("OCCT Geom_BSplineCurve.D0 loop (x10 of 1e5)", t_occt, f"{t_occt / t_ours:.0f}"),
        ("OCCT BSplCLib.D0_s loop (x10 of 1e5)", t_bspl, f"{t_bspl / t_ours:.0f}"),
        (f"max |splinecad - OCCT| / size (2000 pts): {err:.1e}", float("nan"), ""),
    ]


def _round_trip_curves() -> list[BSplineCurve]:
    rng = np.random.default_rng(1)
    out: list[BSplineCurve] = []
    for i in range(30):
        p = int(rng.integers(1, 8))
        n = int(rng.integers(p + 1, p + 12))
        mag = 10.0 ** rng.uniform(-3, 3)
        pts = rng.uniform(-1, 1, (n, 3)) * mag
        w = rng.uniform(0.3, 3.0, n) if i % 3 == 1 else None
        if i % 3 == 2:
            out.append(BSplineCurve.closed(pts, p, knots=np.sort(rng.uniform(0, 7, n + 1)),
                                           weights=w))
        else:
            kv = np.concatenate([[0.0] * (p + 1), np.sort(rng.uniform(0, 1, n - p - 1)),
                                 [1.0] * (p + 1)]) * rng.uniform(0.1, 10)
            out.append(BSplineCurve(pts, kv, p, weights=w))
    out.append(BSplineCurve([[1e-120, 1e150, -0.0], [1 / 3, -5e-324, 2.0],
                             [-1.2345678901234567e-100, 1.0, 1e-310], [4.0, 0.0, 0.0]],
                            knots.clamped_uniform(4, 3), 3, weights=[1, 1 / 3, 2 / 7, 1]))
    return out


def _rel_change(a: np.ndarray, b: np.ndarray) -> float:
    scale = np.maximum(np.abs(a), np.finfo(float).tiny)
    return float((np.abs(a - b) / scale).max())


def step_rows() -> list[tuple[str, float, str]]:
    from OCP.STEPControl import STEPControl_Reader

    curves = _round_trip_curves()
    expected = [BSplineCurve(c.control_points, c.knots, c.degree, weights=c.weights)
                for c in curves]  # STEP stores closed curves un-periodized
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for precision in ("exact", "occt"):
            worst = 0.0
            worst_size = 0.0
            exact = 0
            t0 = time.perf_counter()
            for i, c in enumerate(curves):
                path = step.write_step(c, Path(tmp) / f"{precision}{i}.step",
                                       precision=precision)  # type: ignore[arg-type]
                reader = STEPControl_Reader()
                reader.ReadFile(str(path))
                reader.TransferRoots()
                (rec,) = occ.bspline_edges(reader.OneShape())
                b, e = rec.curve, expected[i]
                if b.control_points.shape != e.control_points.shape:
                    worst = float("inf")
                    continue
                changes = [_rel_change(e.knots, b.knots),
                           _rel_change(e.control_points, b.control_points)]
                if e.weights is not None and b.weights is not None:
                    changes.append(_rel_change(e.weights, b.weights))
                worst = max(worst, *changes)
                worst_size = max(worst_size, float(
                    np.abs(e.control_points - b.control_points).max() / e.size))
                same = (e.knots.tobytes() == b.knots.tobytes()
                        and e.control_points.tobytes() == b.control_points.tobytes())
                exact += int(same)
            dt = time.perf_counter() - t0
            rows.append((f"STEP {precision:>5}: max rel. change of knot/pole/weight = {worst:.2e},"
                         f" of poles / curve size = {worst_size:.2e},"
                         f" bit-exact {exact}/{len(curves)}", dt / len(curves),
                         "per curve (write+read)"))
    return rows


def accuracy_rows() -> list[tuple[str, float, str]]:
    """Worst D0..D3 error / derivative scale vs 60-digit arithmetic, by degree."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    try:
        from test_occ import derivative_scales, exact_derivatives
    except ImportError:
        return []
    rng = np.random.default_rng(7)
    rows = []
    for p in (3, 10, 15, 20, 25):
        worst_occ = worst_ours = 0.0
        for _ in range(3):
            n = p + 6
            kv = np.concatenate([[0.0] * (p + 1), np.sort(rng.uniform(0, 1, n - p - 1)),
                                 [1.0] * (p + 1)])
            c = BSplineCurve(rng.uniform(-1, 1, (n, 3)), kv, p)
            t = rng.uniform(0, 1, 6)
            s = np.array(derivative_scales(c, 3))
            ex = np.array([exact_derivatives(c, float(x), 3) for x in t])
            worst_occ = max(worst_occ, float(
                (np.abs(occ.occ_derivatives(c, t, 3) - ex).max(axis=(0, 2)) / s).max()))
            worst_ours = max(worst_ours, float(
                (np.abs(c.derivatives(t, 3) - ex).max(axis=(0, 2)) / s).max()))
        rows.append((f"degree {p:2d}: max D0..D3 error / scale vs 60 digits:"
                     f" OCCT {worst_occ:.1e}, splinecad {worst_ours:.1e}", float("nan"), ""))
    return rows


def main() -> None:
    rows = evaluation_rows() + accuracy_rows() + step_rows()
    width = max(len(r[0]) for r in rows)
    print(f"{'case':<{width}}  {'seconds':>10}  ratio")
    for name, seconds, ratio in rows:
        sec = "" if seconds != seconds else f"{seconds:10.4f}"
        print(f"{name:<{width}}  {sec:>10}  {ratio}")


if __name__ == "__main__":
    main()
