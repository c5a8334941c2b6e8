"""STEP export and import: bit-exact round trips, OCCT's plain reader, bad files.

Oracles: OCCT's own ``STEPControl_Reader`` (independent of splinecad's reader)
and the original doubles (compared bit for bit).
"""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from splinecad import BSplineCurve, knots
from splinecad import strategies as sst
from splinecad.errors import InputTypeError, SplineError, StepError, StepFileError

pytest.importorskip("OCP")
from test_occ import _check_agreement, _params, curves  # noqa: E402

from splinecad import occ, step  # noqa: E402

EXTREMES = [1e-120, 1e150, -0.0, 1 / 3, -1 / 3, 5e-324, -1e-310, 2.2250738585072014e-308,
            -1.2345678901234567e-100, 1.7976931348623157e308, 9.999999999999999e-99,
            -1e-98, 1e99, 123.456789012345678, 0.1]


def _bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


def _same_bits(a: BSplineCurve, b: BSplineCurve) -> bool:
    wa = b"" if a.weights is None else _bits(a.weights)
    wb = b"" if b.weights is None else _bits(b.weights)
    return (a.degree == b.degree and _bits(a.knots) == _bits(b.knots)
            and _bits(a.control_points) == _bits(b.control_points) and wa == wb)


def _as3d(c: BSplineCurve) -> BSplineCurve:
    return c if c.dim == 3 else occ.from_occ(occ.to_occ(c))


def _occt_plain_read(path: Path) -> list[BSplineCurve]:
    """Read with OCCT's STEPControl_Reader only (no splinecad reader code)."""
    from OCP.STEPControl import STEPControl_Reader

    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)).name == "IFSelect_RetDone"
    reader.TransferRoots()
    return [rec.curve for rec in occ.bspline_edges(reader.OneShape())]


def _extreme_curve() -> BSplineCurve:
    vals = np.array(EXTREMES + [7.0] * (3 * 6 - len(EXTREMES)))
    pts = vals[:18].reshape(6, 3)
    return BSplineCurve(pts, [0, 0, 0, 0, 1 / 3, 2 / 3, 1, 1, 1, 1], 3,
                        weights=[1, 1 / 3, 2 / 7, 1e-7, 3.0, 1])


def test_extreme_values_in_a_subprocess(tmp_path: Path) -> None:
    """3-digit exponents, -0.0, denormals: no abort, bit-exact through OCCT's reader."""
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from test_step import _extreme_curve, _occt_plain_read, _same_bits
        from splinecad import step
        c = _extreme_curve()
        path = step.write_step(c, {str(tmp_path / "x.step")!r})
        (ours,) = step.read_step(path)
        (plain,) = _occt_plain_read(path)
        print("OK", _same_bits(ours.curve, c), _same_bits(plain, c))
    """)
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "OK True True" in res.stdout


def test_extreme_values_signs_survive(tmp_path: Path) -> None:
    c = _extreme_curve()
    (back,) = step.read_step(step.write_step(c, tmp_path / "x.step"))
    assert np.array_equal(np.signbit(back.curve.control_points), np.signbit(c.control_points))
    assert _same_bits(back.curve, c)


@st.composite
def wild_curves(draw: st.DrawFn) -> BSplineCurve:
    """Curves with values spread over the whole double range (and exact knots)."""
    c = draw(curves(max_degree=8))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    ctrl = np.asarray(c.periodic_control_points)
    if draw(st.booleans()):
        ctrl = ctrl * 10.0 ** rng.integers(-300, 300, size=ctrl.shape[0])[:, None]
    if c.is_periodic:
        assert c.periodic_knots is not None
        return BSplineCurve.closed(ctrl, c.degree, knots=c.periodic_knots,
                                   weights=c.periodic_weights)
    return BSplineCurve(ctrl, c.knots, c.degree, weights=c.weights)


@given(wild_curves())
def test_round_trip_is_bit_exact(tmp_path_factory: pytest.TempPathFactory,
                                 c: BSplineCurve) -> None:
    path = step.write_step(c, tmp_path_factory.mktemp("rt") / "c.step")
    (rec,) = step.read_step(path)
    c = _as3d(c)  # STEP holds 3-D curves: 2-D ones are written in z = 0
    assert rec.curve == c and rec.curve.is_periodic == c.is_periodic
    assert _same_bits(rec.curve, c)
    (plain,) = _occt_plain_read(path)  # un-periodized by STEP, else identical
    expect = BSplineCurve(c.control_points, c.knots, c.degree, weights=c.weights)
    assert _same_bits(plain, expect)


SCALES = st.sampled_from([1e-12, 1.0, 1e12])


def _check_both_readers(path: Path, c: BSplineCurve) -> None:
    """read_step (both modes) and OCCT's plain reader give ``c``'s arrays bit for bit."""
    c = _as3d(c)
    w = c.periodic_weights if c.is_periodic else c.weights
    if w is not None and (w == w[0]).all():  # OCCT holds these as non-rational (occ notes)
        c = (BSplineCurve.closed(c.periodic_control_points, c.degree, knots=c.periodic_knots)
             if c.is_periodic else BSplineCurve(c.control_points, c.knots, c.degree))
    for periodic in (True, False):
        (rec,) = step.read_step(path, periodic=periodic)
        assert _same_bits(rec.curve, c), periodic
        if periodic or not c.is_periodic:
            assert rec.curve.is_periodic == c.is_periodic, periodic
    (plain,) = _occt_plain_read(path)
    assert _same_bits(plain, c)
    if not c.is_periodic:
        assert not plain.is_periodic


@st.composite
def closed_loops(draw: st.DrawFn) -> BSplineCurve:
    """Clamped (open) curves whose two ends coincide, at any scale."""
    c = draw(sst.curves(degree=st.integers(1, 6), dim=st.sampled_from([2, 3]),
                        rational=st.booleans(),
                        kind=draw(st.sampled_from(["clamped", "clamped_uniform"]))))
    ctrl = c.control_points * draw(SCALES)
    ctrl[-1] = ctrl[0]
    return BSplineCurve(ctrl, c.knots, c.degree, weights=c.weights)


@given(closed_loops())
def test_closed_clamped_loop_round_trip(tmp_path_factory: pytest.TempPathFactory,
                                        c: BSplineCurve) -> None:
    """OCCT's reader would make these periodic (fewer poles): written closed_curve = .F."""
    path = step.write_step(c, tmp_path_factory.mktemp("loop") / "c.step")
    _check_both_readers(path, c)


@given(sst.closed_curves(degree=st.integers(1, 6), dim=st.sampled_from([2, 3]),
                         rational=st.booleans(), seam_multiplicity=st.integers(1, 6)),
       SCALES)
def test_periodic_round_trip(tmp_path_factory: pytest.TempPathFactory, c: BSplineCurve,
                             scale: float) -> None:
    """Periodic curves come back periodic, bit for bit, at every seam multiplicity and scale;
    OCCT's plain reader gives the same arrays (periodic unless it cannot tell)."""
    assert c.periodic_knots is not None
    c = BSplineCurve.closed(c.periodic_control_points * scale, c.degree,
                            knots=c.periodic_knots, weights=c.periodic_weights)
    path = step.write_step(c, tmp_path_factory.mktemp("per") / "c.step")
    _check_both_readers(path, c)


def _closed_flags(path: Path) -> list[str]:
    text = path.read_text()
    return re.findall(r"B_SPLINE_CURVE(?:_WITH_KNOTS)?\((?:'[^']*',)?\d+,\([#\d,\s]*\),\s*"
                      r"\.\w+\.,\s*(\.[TFU]\.)", text)


def test_closed_curve_flag_is_the_periodicity(tmp_path: Path) -> None:
    """The STEP file itself: .F. for a clamped loop and a tiny open curve, .T. for a
    periodic curve; OCCT's default writer says .T. for all three."""
    loop = BSplineCurve([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]],
                        knots.clamped_uniform(5, 3), 3)
    tiny = BSplineCurve(np.array([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]]) * 1e-10,
                        knots.clamped_uniform(4, 3), 3)
    per = BSplineCurve.closed([[1, 0], [0, 1], [-1, 0], [0, -1], [0.5, 0.5]], 3,
                              weights=[1, 2, 1, 2, 1])
    for c, flag in ((loop, ".F."), (tiny, ".F."), (per, ".T.")):
        exact = step.write_step(c, tmp_path / "e.step")
        assert _closed_flags(exact) == [flag]
        plain = step.write_step(c, tmp_path / "o.step", precision="occt")
        assert _closed_flags(plain) == [flag]
        (rec,) = step.read_step(plain)
        assert rec.curve.n_control == c.n_control  # no poles dropped
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    for c in (loop, tiny, per):
        w = STEPControl_Writer()
        w.Transfer(occ.to_edge(c), STEPControl_AsIs)
        w.Write(str(tmp_path / "occt.step"))
        assert _closed_flags(tmp_path / "occt.step") == [".T."]


def test_reads_occt_unperiodized_curves(tmp_path: Path) -> None:
    """A periodic curve (seam multiplicity 2) far from the origin, written by OCCT's own
    writer (with 17 digits): OCCT's reader returns it un-periodized, read_step makes it
    the closed curve again, bit for bit."""
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    rng = np.random.default_rng(7)
    c = BSplineCurve.closed(rng.uniform(-1, 1, (7, 3)) * 1e12, 3,
                            knots=[0, 0, 0.2, 0.3, 0.5, 0.6, 0.8, 1, 1])
    w = STEPControl_Writer()
    w.Transfer(occ.to_edge(c), STEPControl_AsIs)
    path = tmp_path / "occt.step"
    path.write_bytes(step._exact_text(w.Model(), []))
    (plain,) = _occt_plain_read(path)
    assert not plain.is_periodic and plain.n_control == 7 + 3 + 1 - 2  # OCCT's layout
    (rec,) = step.read_step(path)
    assert rec.curve.is_periodic and _same_bits(rec.curve, c)
    (raw,) = step.read_step(path, periodic=False)
    assert _same_bits(raw.curve, plain)


def test_solid_on_a_closed_clamped_loop(tmp_path: Path) -> None:
    """A prism on a rational clamped loop: the file reads back as a valid solid whose edge
    curves are the written ones (the faces' pcurves keep OCCT's flags)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec
    from OCP.STEPControl import STEPControl_Reader

    loop = BSplineCurve([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0.3, 1.2, 0], [0, 0, 0]],
                        knots.clamped_uniform(5, 3), 3, weights=[1, 2, 1, 3, 1])
    face = BRepBuilderAPI_MakeFace(BRepBuilderAPI_MakeWire(occ.to_edge(loop)).Wire(), True)
    solid = BRepPrimAPI_MakePrism(face.Face(), gp_Vec(0, 0, 1)).Shape()
    src = [rec.curve for rec in occ.bspline_edges(solid)]
    assert len(src) == 2 and not any(c.is_periodic for c in src)
    path = step.write_step(solid, tmp_path / "prism.step")
    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)).name == "IFSelect_RetDone"
    reader.TransferRoots()
    assert BRepCheck_Analyzer(reader.OneShape()).IsValid()
    for got in (_occt_plain_read(path), [rec.curve for rec in step.read_step(path)]):
        assert len(got) == 2
        for c in src:
            assert any(_same_bits(g, c) and not g.is_periodic for g in got)


def test_several_curves_and_shapes(tmp_path: Path) -> None:
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox

    rng = np.random.default_rng(5)
    cs = [BSplineCurve(rng.uniform(-1, 1, (6, 3)), knots.clamped_uniform(6, 3), 3),
          BSplineCurve.closed(rng.uniform(-1, 1, (5, 2)), 2),
          BSplineCurve(rng.uniform(-1, 1, (4, 3)), knots.uniform(4, 2), 2,
                       weights=rng.uniform(0.5, 2, 4))]
    box = BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape()
    path = step.write_step([*cs, box], tmp_path / "mix.step")
    recs = step.read_step(path)
    assert len(recs) == 3
    got = [r.curve for r in recs]
    for c in cs:
        want = _as3d(c)
        assert any(_same_bits(g, want) and g.is_periodic == c.is_periodic for g in got)
    assert len(step.read_step(path, convert=True)) == 3 + 12  # the box's 12 lines


def test_occt_precision_loses_digits(tmp_path: Path) -> None:
    c = BSplineCurve([[0, 0, 0], [1 / 3, 2 / 3, 1 / 7], [123.456789012345678, 1, 0],
                      [4, 0, 0]], knots.clamped_uniform(4, 3), 3)
    (rec,) = step.read_step(step.write_step(c, tmp_path / "o.step", precision="occt"))
    err = np.abs(rec.curve.control_points - c.control_points).max()
    assert 0 < err <= 1e-11 * np.abs(c.control_points).max()
    (exact,) = step.read_step(step.write_step(c, tmp_path / "e.step"))
    assert _same_bits(exact.curve, c)


def test_wrapped_shapes_are_accepted(tmp_path: Path) -> None:
    cq = pytest.importorskip("cadquery")
    c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], knots.clamped_uniform(4, 3), 3)
    edge = cq.Edge(occ.to_edge(c))
    (rec,) = step.read_step(step.write_step(edge, tmp_path / "w.step"))
    assert _same_bits(rec.curve, c)


# -- bad input -----------------------------------------------------------------------------
def _bad_files(folder: Path) -> dict[str, Path]:
    good = step.write_step(BSplineCurve(np.eye(4, 3), knots.clamped_uniform(4, 3), 3),
                           folder / "good.step").read_bytes()
    files = {
        "empty": b"",
        "garbled": b"this is not a step file\n",
        "truncated": good[: len(good) // 2],
        "binary": bytes(np.random.default_rng(0).integers(0, 256, 3000, dtype=np.uint8)),
        "header_only": b"ISO-10303-21;\nHEADER;\n",
        "nan": good.replace(b"1.0000000000000000E+00", b"NAN"),
    }
    out = {}
    for name, data in files.items():
        out[name] = folder / f"{name}.step"
        out[name].write_bytes(data)
    return out


def test_bad_files_in_a_subprocess(tmp_path: Path) -> None:
    """Each bad file through read_step in a fresh process: a clean error, never a crash."""
    _bad_files(tmp_path)
    script = textwrap.dedent(f"""
        import sys
        from pathlib import Path
        from splinecad import step
        from splinecad.errors import StepFileError
        for name in sys.argv[1:]:
            try:
                step.read_step(Path({str(tmp_path)!r}) / (name + ".step"))
            except StepFileError as exc:
                print(name, "StepFileError")
            else:
                print(name, "empty" if not step.read_step(
                    Path({str(tmp_path)!r}) / (name + ".step")) else "curves")
    """)
    names = ["empty", "garbled", "truncated", "binary", "header_only", "nan"]
    res = subprocess.run([sys.executable, "-c", script, *names], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    for name in names[:-1]:
        assert f"{name} StepFileError" in res.stdout, res.stdout
    assert "nan StepFileError" in res.stdout or "nan empty" in res.stdout, res.stdout


def test_bad_files(tmp_path: Path) -> None:
    for name, path in _bad_files(tmp_path).items():
        if name == "nan":  # OCCT drops the unreadable entities: an error or no curves
            try:
                assert step.read_step(path) == []
            except StepFileError:
                pass
            continue
        with pytest.raises(StepFileError):
            step.read_step(path)
    with pytest.raises(StepFileError, match="does not exist"):
        step.read_step(tmp_path / "missing.step")
    with pytest.raises(StepFileError, match="not a file"):
        step.read_step(tmp_path)


def test_file_without_bspline_curves(tmp_path: Path) -> None:
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox

    path = step.write_step(BRepPrimAPI_MakeBox(1.0, 1.0, 1.0).Shape(), tmp_path / "box.step")
    assert step.read_step(path) == []


def test_unwritable_targets_leave_nothing(tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    c = BSplineCurve(np.eye(4, 3), knots.clamped_uniform(4, 3), 3)
    (tmp_path / "afile").write_text("x")
    with pytest.raises(StepError, match="does not exist"):
        step.write_step(c, tmp_path / "afile" / "c.step")
    with pytest.raises(StepError, match="does not exist"):
        step.write_step(c, tmp_path / "no" / "such" / "c.step")
    with pytest.raises(StepError, match="folder"):
        step.write_step(c, tmp_path)

    def boom(*args: object) -> bytes:
        raise OSError("disk full")

    target = tmp_path / "half.step"
    target.write_text("old content")
    monkeypatch.setattr(step, "_exact_text", boom)
    with pytest.raises(OSError, match="disk full"):
        step.write_step(c, target)
    assert target.read_text() == "old content"  # untouched, and no temp file left
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "half.step"]


def test_bad_arguments(tmp_path: Path) -> None:
    c = BSplineCurve(np.eye(4, 3), knots.clamped_uniform(4, 3), 3)
    with pytest.raises(SplineError, match="precision"):
        step.write_step(c, tmp_path / "c.step", precision="fast")  # type: ignore[arg-type]
    for bad in ([], [None], 3.0, "curve.step"):
        with pytest.raises(InputTypeError):
            step.write_step(bad, tmp_path / "c.step")
    assert list(tmp_path.iterdir()) == []


# -- the shared corpus ---------------------------------------------------------------------
def test_corpus_curves_agree_with_occt(step_corpus: list[Path]) -> None:
    """Every B-spline edge curve of the corpus: points and first derivatives."""
    rng = np.random.default_rng(0)
    total = 0
    for path in step_corpus:
        for rec in step.read_step(path):
            _check_agreement(rec.curve, _params(rec.curve, rng), orders=(0, 1))
            total += 1
    assert total > 0


def test_corpus_higher_derivatives_agree_with_occt(step_corpus: list[Path]) -> None:
    """D2 and D3 of every corpus curve: where splinecad and OCCT differ by more than
    rounding of the derivative's natural scale (the span's differenced control points
    with their knot factors, not the curve's size), exact arithmetic decides.

    splinecad must then be within its own bound (a few ulps of the natural scale) or
    no farther from the exact value than twice OCCT's error; OCCT's own error is
    reported, not asserted.  (Compared with the curve's size instead, this test
    failed on a degree-4 curve of kicadStepUpMod__led0603.step where both sides'
    D3 exceeded that bound and OCCT's was the farther from the exact value.)
    """
    from splinecad.validation import accuracy as acc

    rng = np.random.default_rng(0)
    tally = acc.Tally(3)
    occt_off = 0
    for path in step_corpus:
        for i, rec in enumerate(step.read_step(path)):
            c = rec.curve
            t = _params(c, rng)
            ours = c.derivatives(t, 3)
            theirs = occ.occ_derivatives(c, t, 3)
            diff = np.abs(ours - theirs).max(axis=-1)[:, 2:]
            size = np.abs(ours).max(axis=-1)[:, 2:]  # |D^k| <= its natural scale
            for j in np.flatnonzero((diff > 2 * acc.FLOOR_ULPS * acc.EPS * size).any(axis=1)):
                u = float(t[j])
                sc = acc.natural_scales(c, u, 3)
                if (diff[j] <= 2 * acc.FLOOR_ULPS * acc.EPS * sc[2:]).all():
                    continue
                before = len(tally.failures)
                acc.compare(c, [(u, "right")], 3, tally, f"{path.name}#{i}")
                assert len(tally.failures) == before, tally.failures[before:]
                occt_off += 1
    assert tally.ratio[2] <= acc.FACTOR and tally.ratio[3] <= acc.FACTOR
    print(f"{occt_off} points where splinecad and OCCT differ beyond rounding;"
          f" OCCT's worst error there: {tally.occt_ulps[2]:.0f} (D2),"
          f" {tally.occt_ulps[3]:.0f} (D3) ulps of the natural scale")


def test_corpus_kernel_agreement_within_bounds(step_corpus: list[Path]) -> None:
    """D0..D3 within the sum of the two kernels' rounding bounds, which come from each
    span's differenced control points (a fixed 1e-12 of the size fails D3 on good
    curves); beyond them exact arithmetic must show splinecad within its own bound."""
    from splinecad.validation.audit_curve import kernel_agreement
    from splinecad.validation.tolerance import derivative_bounds

    total = 0
    for path in step_corpus:
        for rec in step.read_step(path, periodic=False):
            res = kernel_agreement(rec.curve)
            assert res["status"] != "fail", (path.name, rec.entity, res["detail"])
            total += 1
    assert total > 1000
    # the bound is not vacuous: far below the derivatives themselves
    c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], knots.clamped_uniform(4, 3), 3)
    u = np.linspace(0, 1, 7)
    bound = derivative_bounds(c, u, 3)
    assert (bound < 1e-13 * np.linalg.norm(c.derivatives(u, 3), axis=-1).max(axis=0)).all()


def test_corpus_round_trip(step_corpus: list[Path], tmp_path: Path) -> None:
    for i, path in enumerate(step_corpus):
        curves_in = [rec.curve for rec in step.read_step(path)]
        if not curves_in:
            continue
        out = step.write_step(curves_in, tmp_path / f"{i}.step")
        back = [rec.curve for rec in step.read_step(out)]
        assert len(back) == len(curves_in)
        for c in curves_in:
            assert any(_same_bits(c, b) for b in back)
