"""cadquery and build123d plugins: real parts from splinecad curves, valid and measured.

Oracles: OCCT's BRepCheck_Analyzer for validity; for the swept tube the exact
volume of a tube, pi r^2 L (L the spine's length, by Gauss-Legendre quadrature
of splinecad's derivative), and for the revolved part Pappus' theorem.
"""

from __future__ import annotations

import numpy as np
import pytest

from splinecad import BSplineCurve, knots

cq = pytest.importorskip("cadquery")
bd = pytest.importorskip("build123d")
from splinecad import build123d as sbd  # noqa: E402
from splinecad import cadquery as scq  # noqa: E402
from splinecad import occ  # noqa: E402


def _valid(shape: object) -> bool:
    from OCP.BRepCheck import BRepCheck_Analyzer

    return bool(BRepCheck_Analyzer(getattr(shape, "wrapped", shape)).IsValid())


def _volume(shape: object) -> float:
    """Volume by OCCT's adaptive Gauss integration to 1e-10 relative (not the default)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(getattr(shape, "wrapped", shape), props, 1e-10)
    return float(props.Mass())


def _length(c: BSplineCurve) -> float:
    x, w = np.polynomial.legendre.leggauss(16)
    a, b = c.domain
    k = np.unique(np.concatenate([[a, b], c.knots[(c.knots > a) & (c.knots < b)]]))
    total = 0.0
    for lo, hi in zip(k[:-1], k[1:], strict=True):
        t = (hi - lo) / 2 * x + (hi + lo) / 2
        speed = np.linalg.norm(c.derivatives(t, 1)[:, 1], axis=1)
        total += (hi - lo) / 2 * float(w @ speed)
    return total


def _spine() -> BSplineCurve:
    """A closed, C2 spine: the periodic interpolating cubic through a wavy ring."""
    s = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    pts = np.stack([40 * np.cos(s), 30 * np.sin(s), 6 * np.sin(2 * s)], axis=1)
    try:
        from splinecad import interpolate_cubic

        return interpolate_cubic(pts, end="periodic")
    except (ImportError, AttributeError):  # before the families issue landed
        return BSplineCurve.closed(pts, 3)


def test_cadquery_tube_swept_along_a_periodic_c2_spline() -> None:
    spine = _spine()
    assert spine.is_periodic
    r = 2.0
    path = scq.to_cq_wire(spine)
    p0, d0 = spine.derivatives(spine.domain[0], 1)
    plane = cq.Plane(origin=tuple(p0), xDir=tuple(np.cross(d0, [0, 0, 1.0])),
                     normal=tuple(d0))
    # a Frenet sweep: OCCT's corrected-Frenet (default) sweep along this closed spine
    # gives a solid that BRepCheck_Analyzer rejects
    tube = cq.Workplane(plane).circle(r).sweep(cq.Workplane().add(path), isFrenet=True)
    solid = tube.val()
    assert _valid(solid)
    volume = _volume(solid)
    exact = np.pi * r**2 * _length(spine)
    assert volume > 0
    assert abs(volume - exact) <= 1e-3 * exact
    # the spine comes back from the sweep's path bit for bit; the tube's edges all import
    assert scq.from_cadquery(path) == spine
    assert len(scq.cadquery_curves(tube)) >= 1


def test_cadquery_workplane_plugin_and_loft() -> None:
    ring = np.array([[10, 0], [7, 7], [0, 10], [-7, 7], [-10, 0], [-7, -7], [0, -10],
                     [7, -7]], dtype=float)
    profiles = [BSplineCurve.closed(ring * s, 3) for s in (1.0, 0.6, 0.9)]
    wp = cq.Workplane("XY")
    for i, prof in enumerate(profiles):
        wp = wp.workplane(offset=0 if i == 0 else 15).bspline(prof, makeWire=True)
    loft = wp.loft(ruled=False)
    solid = loft.val()
    assert _valid(solid)
    assert solid.Volume() > 0
    wires = [scq.to_cq_wire(p) for p in profiles]
    assert all(w.IsClosed() for w in wires)


def test_cadquery_round_trip_and_chain() -> None:
    c = BSplineCurve([[0, 0], [10, 5], [20, -5], [30, 0]], knots.clamped_uniform(4, 3), 3,
                     weights=[1, 2, 0.5, 1])
    assert scq.from_cadquery(scq.to_cq_edge(c), dim=2) == c
    wp = cq.Workplane("XY").bspline(c)
    assert scq.from_cadquery(wp, dim=2) == c
    # an open curve closed with a line, then extruded: a valid solid
    solid = (cq.Workplane("XY").bspline(c).lineTo(0, 0).close().extrude(3)).val()
    assert _valid(solid) and solid.Volume() > 0
    moved = cq.Workplane("XZ").bspline(c)
    back = scq.from_cadquery(moved)
    assert np.abs(back(0.5)[[0, 2]] - c(0.5) * [1, 1]).max() < 1e-12
    with pytest.raises(Exception, match="exactly one"):
        scq.from_cadquery(cq.Workplane().box(1, 1, 1))


def test_build123d_revolved_part_from_a_profile() -> None:
    # profile in the XZ plane, x > 0, from the axis out and back
    prof = BSplineCurve([[0, 0, 0], [12, 0, 0], [6, 0, 10], [14, 0, 20], [0, 0, 24]],
                        knots.clamped_uniform(5, 3), 3)
    with bd.BuildPart() as part:
        with bd.BuildLine() as outline:
            sbd.BSplineLine(prof)
            bd.Line((0, 0, 24), (0, 0, 0))
        bd.revolve(bd.Face(bd.Wire(outline.edges())), axis=bd.Axis.Z)
    solid = part.part
    assert _valid(solid)
    # Pappus: V = 2 pi * (area of the profile) * (x of its centroid), by Green's theorem
    t = np.linspace(0, 1, 200001)
    xz = prof(t)[:, [0, 2]]
    x, z = xz[:, 0], xz[:, 1]
    dz = np.gradient(z, t)
    pappus = abs(np.pi * np.trapezoid(x**2 * dz, t))  # V = pi * integral x^2 dz
    volume = _volume(solid)
    assert volume > 0
    assert abs(volume - pappus) <= 1e-8 * pappus
    assert any(rec.curve == prof for rec in sbd.build123d_curves(solid))


def test_build123d_algebra_mode_loft() -> None:
    ring = np.array([[8, 0], [0, 8], [-8, 0], [0, -8]], dtype=float)
    faces = []
    for z, s in ((0.0, 1.0), (10.0, 0.5), (20.0, 1.2)):
        edge = sbd.to_b3d_edge(BSplineCurve.closed(ring * s, 3))
        faces.append(bd.Face(bd.Wire([edge])).moved(bd.Location((0, 0, z))))
    solid = bd.loft(faces)
    assert _valid(solid) and solid.volume > 0
    c = BSplineCurve.closed(ring, 2, weights=[1, 2, 1, 2])
    edge = sbd.to_b3d_edge(c)
    assert sbd.from_build123d(edge, dim=2) == c
    both = edge + sbd.to_b3d_edge(BSplineCurve([[20, 0], [30, 5], [40, 0]],
                                               knots.clamped_uniform(3, 2), 2))
    assert len(sbd.build123d_curves(both)) == 2


def test_plugins_refuse_non_shapes() -> None:
    from splinecad.errors import InputTypeError

    with pytest.raises(InputTypeError):
        scq.from_cadquery(3.0)
    with pytest.raises(InputTypeError):
        sbd.from_build123d(None)
    with pytest.raises(InputTypeError):
        scq.to_cq_edge(None)  # type: ignore[arg-type]
    assert occ.MAX_DEGREE == 25
