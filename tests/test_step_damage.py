"""read_step on damaged files of our own making: what OCCT heals, drops or cannot tell apart
is named, and every record of the clean file comes back or is named.

The oracle for "nothing lost" is the file before the damage (``_compare``): each record of
the clean read (curve entity, EDGE_CURVE, made-from entity, range, exact data) must come
back bit for bit, be named by a problem, or have all its entities gone from the edited
file.  Found by ``python -m splinecad.validation.step_edits`` on the shared corpus
(benchmarks/README.md): equal boundary curves of two surfaces given to one entity, seams
on faces OCCT heals, truncated files (no curve came back), pcurve-only edges.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

from splinecad import BSplineCurve, knots
from splinecad.errors import StepFileError

pytest.importorskip("OCP")
from splinecad import step  # noqa: E402
from splinecad.step_syntax import scan  # noqa: E402


def _compare(src: Path, edited: Path) -> tuple[Any, dict[str, list[str]]]:
    from splinecad.validation.step_edits import compare_read, fingerprints

    col, _, diff = compare_read(fingerprints(step.read_step(src)), edited)
    return col, diff


def _without(text: str, eid: int) -> str:
    e = scan(text).entities[eid]
    return text[:e.start] + text[e.end:]


def _three() -> list[BSplineCurve]:
    return [BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]],
                         knots.clamped_uniform(4, 3), 3),
            BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0], [5, 1, 1]],
                         knots.clamped_uniform(5, 2), 2, weights=[1, 2, 1, 2, 1]),
            BSplineCurve([[0, 0, 1], [1, 3, 0], [3, 2, 1], [5, 0, 0]],
                         knots.clamped_uniform(4, 2), 2)]


def test_equal_curves_keep_their_own_entities(tmp_path: Path) -> None:
    """Two entities with the same data (two surfaces' boundaries along one line): each
    record goes to its own entity, so losing one use names the entity it had (before, both
    records went to the first entity, and the loss of the second was no one's)."""
    c = _three()[0]
    src = step.write_step([c, c], tmp_path / "twin.step")
    recs = step.read_step(src)
    ids = sorted(r.entity for r in recs)
    assert len(ids) == 2 and ids[0] != ids[1], ids
    text = src.read_text()
    model = scan(text)
    second = max(ids)
    (trim,) = [e.id for e in model.entities.values() if second in e.refs]
    bad = tmp_path / "bad.step"
    bad.write_text(_without(text, trim))
    with pytest.raises(StepFileError, match=f"#{trim}"):
        step.read_step(bad)
    col, diff = _compare(src, bad)
    assert diff["lost"] == [], (diff, col.problems)
    assert [r.entity for r in col.curves] == [min(ids)]
    assert second in {p.entity for p in col.problems}
    # the first one's user malformed (a ',' turned into '='): the scan cannot parse it, so
    # the record left is the second's, and the first is named (OCCT's was matched by data)
    (trim1,) = [e for e in model.entities.values() if min(ids) in e.refs]
    stmt = text[trim1.start:trim1.end]
    broken = tmp_path / "broken.step"
    at = [i for i, ch in enumerate(stmt) if ch == ","][1]
    broken.write_text(text.replace(stmt, stmt[:at] + "=" + stmt[at + 1:], 1))
    assert trim1.id in scan(broken.read_text()).broken
    col, diff = _compare(src, broken)
    assert diff["lost"] == [], (diff, col.problems)
    assert [r.entity for r in col.curves] == [second], col.curves


@pytest.mark.parametrize("where", ["mid-entity", "mid-string", "mid-number",
                                   "before ENDSEC", "before END-ISO", "mid END-ISO"])
def test_truncated_file(tmp_path: Path, where: str) -> None:
    """A file cut anywhere: StepFileError naming the file, the last complete statement or
    the cut, and the reason; errors='collect' gives back every curve whose entities are
    complete (the cut text is closed after the last complete statement for OCCT), and
    names or loses with its entities every other one."""
    src = step.write_step(_three(), tmp_path / "three.step")
    text = src.read_text()
    model = scan(text)
    third = max(e.id for e in model.entities.values() if e.is_bspline_curve())
    cut = {"mid-entity": model.entities[third].start + 12,
           "mid-string": text.rindex("'Context #1'") + 4,
           "mid-number": text.rindex("CARTESIAN_POINT('',(") + 22,
           "before ENDSEC": text.rindex("ENDSEC;"),
           "before END-ISO": text.rindex("END-ISO"),
           "mid END-ISO": len(text) - 5}[where]
    path = tmp_path / "cut.step"
    path.write_text(text[:cut])
    with pytest.raises(StepFileError) as info:
        step.read_step(path)
    msg = str(info.value)
    assert str(path) in msg and "truncated" in msg, msg
    if where not in ("before END-ISO", "mid END-ISO"):
        last = re.search(r"the last complete statement is #(\d+) (\w+)", msg)
        assert last is not None, msg
        stmt = model.entities[int(last.group(1))]
        assert stmt.end <= cut and last.group(2) == stmt.types[0]
        assert f"the file ends at offset {cut}" in msg
    col, diff = _compare(src, path)
    assert diff["lost"] == [], (diff, col.problems)
    complete = {e.id for e in model.entities.values() if e.is_bspline_curve()
                and e.end <= cut and all(model.entities[r].end <= cut for r in e.refs)}
    back = {r.entity for r in col.curves}
    if where == "mid-entity":
        assert back == complete and third not in back and len(back) == 2
    else:
        assert back == complete and len(back) == 3, (back, col.problems)
    good = {r.entity: r.curve for r in step.read_step(src)}
    assert all(r.curve == good[r.entity] for r in col.curves)


_PCURVE_ONLY = """ISO-10303-21;
HEADER;
FILE_DESCRIPTION(('an edge with only a pcurve'),'2;1');
FILE_NAME('pc.step','2026-12-15T00:00:00',(''),(''),'','','');
FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));
ENDSEC;
DATA;
#1=APPLICATION_CONTEXT('core data for automotive mechanical design processes');
#2=PRODUCT_CONTEXT('',#1,'mechanical');
#3=PRODUCT('p','p','',(#2));
#4=PRODUCT_DEFINITION_FORMATION('','',#3);
#5=PRODUCT_DEFINITION_CONTEXT('part definition',#1,'design');
#6=PRODUCT_DEFINITION('design','',#4,#5);
#7=PRODUCT_DEFINITION_SHAPE('','',#6);
#8=SHAPE_DEFINITION_REPRESENTATION(#7,#9);
#9=MANIFOLD_SURFACE_SHAPE_REPRESENTATION('',(#10,#50),#20);
#10=AXIS2_PLACEMENT_3D('',#11,#12,#13);
#11=CARTESIAN_POINT('',(0.,0.,0.));
#12=DIRECTION('',(0.,0.,1.));
#13=DIRECTION('',(1.,0.,0.));
#20=(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#24))
GLOBAL_UNIT_ASSIGNED_CONTEXT((#21,#22,#23))REPRESENTATION_CONTEXT('',''));
#21=(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.));
#22=(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.));
#23=(NAMED_UNIT(*)SI_UNIT($,.STERADIAN.)SOLID_ANGLE_UNIT());
#24=UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#21,'distance_accuracy_value','');
#25=(GEOMETRIC_REPRESENTATION_CONTEXT(2)PARAMETRIC_REPRESENTATION_CONTEXT()
REPRESENTATION_CONTEXT('2D',''));
#30=PLANE('',#10);
#31=CARTESIAN_POINT('',(0.,0.));
#32=CARTESIAN_POINT('',(0.5,1.));
#33=CARTESIAN_POINT('',(1.,0.));
#34=B_SPLINE_CURVE_WITH_KNOTS('',2,(#31,#32,#33),.UNSPECIFIED.,.F.,.F.,(3,3),(0.,1.),
.UNSPECIFIED.);
#35=DEFINITIONAL_REPRESENTATION('',(#34),#25);
#36=PCURVE('',#30,#35);
#40=CARTESIAN_POINT('',(0.,0.,0.));
#41=CARTESIAN_POINT('',(1.,0.,0.));
#42=VERTEX_POINT('',#40);
#43=VERTEX_POINT('',#41);
#44=EDGE_CURVE('',#42,#43,#36,.T.);
#45=DIRECTION('',(-1.,0.,0.));
#46=VECTOR('',#45,1.);
#47=LINE('',#41,#46);
#48=EDGE_CURVE('',#43,#42,#47,.T.);
#49=ORIENTED_EDGE('',*,*,#44,.T.);
#51=ORIENTED_EDGE('',*,*,#48,.T.);
#52=EDGE_LOOP('',(#49,#51));
#53=FACE_OUTER_BOUND('',#52,.T.);
#54=ADVANCED_FACE('',(#53),#30,.T.);
#55=OPEN_SHELL('',(#54));
#50=SHELL_BASED_SURFACE_MODEL('',(#55));
ENDSEC;
END-ISO-10303-21;
"""


def test_pcurve_only_edge_is_a_record_or_named(tmp_path: Path) -> None:
    """An EDGE_CURVE whose geometry is a PCURVE (a 2-D B-spline on a plane, no 3-D curve):
    OCCT's transfer drops this edge without a word; read_step names it (the 2-D curve
    entity and its EDGE_CURVE), never a silent drop."""
    path = tmp_path / "pc.step"
    path.write_text(_PCURVE_ONLY)
    res = step.read_step(path, errors="collect")
    recs = [r for r in res.curves if r.edge_entity == 44]
    if recs:  # (an OCCT that builds the 3-D curve: the record names the 2-D entity)
        assert recs[0].entity == 34 and "PCURVE" in (recs[0].via or "")
        return
    hits = [p for p in res.problems if p.entity == 34]
    assert hits and hits[0].kind == "transfer" and "EDGE_CURVE #44" in hits[0].reason \
        and "pcurve" in hits[0].reason, res.problems
    with pytest.raises(StepFileError, match="#34.*EDGE_CURVE #44 has only a pcurve"):
        step.read_step(path)


def test_faces_holding_a_malformed_entity_name_their_seam(tmp_path: Path) -> None:
    """A face on a closed surface (a cylinder) that holds a malformed entity is named: the
    seam OCCT's healing adds to such a face may go missing, and no entity of the file is
    the seam's own (before, a lost seam was no one's); a face on a plane has no seam to
    lose."""
    cq = pytest.importorskip("cadquery")
    src = tmp_path / "cyl.step"
    cq.exporters.export(cq.Workplane().circle(1).extrude(2), str(src))
    text = src.read_text()
    model = scan(text)
    vertex = next(e for e in model.entities.values() if "VERTEX_POINT" in e.parts)
    (point,) = vertex.refs
    bad = tmp_path / "bad.step"
    bad.write_text(_without(text, point))
    col, diff = _compare(src, bad)
    assert diff["lost"] == []
    faces = {e.id: e for e in model.entities.values() if "ADVANCED_FACE" in e.parts}
    seams = {p.entity for p in col.problems if p.kind == "affected" and "seam" in p.reason}
    on_cyl = {f for f, e in faces.items()
              if any("CYLINDRICAL_SURFACE" in model.entities[r].parts for r in e.refs)}
    assert on_cyl and on_cyl <= seams, (on_cyl, col.problems)
    assert not seams - on_cyl  # (the two planes: no seam)


def test_edges_of_a_shell_missing_a_face_are_named(tmp_path: Path) -> None:
    """A closed shell one of whose faces is gone (deleted, cut off, or not transferred by
    OCCT): OCCT heals the shell that is left as a whole, and the ranges of the edges of its
    other faces may change (by an ulp on the corpus: trj6 with one point of a surface
    deleted).  Every record of that shell is named."""
    cq = pytest.importorskip("cadquery")
    src = tmp_path / "spline.step"
    shape = cq.Workplane().spline([(0, 0), (1, 1), (2, 0.5)], includeCurrent=False).close()
    cq.exporters.export(shape.extrude(1), str(src))
    text = src.read_text()
    model = scan(text)
    recs = step.read_step(src)
    assert len(recs) >= 2 and all(r.edge_entity is not None for r in recs)
    (shell,) = [e for e in model.entities.values() if "CLOSED_SHELL" in e.parts]
    on = {r.edge_entity for r in recs}
    # a face none of whose edges is a B-spline record: the records stay, their shell is gapped
    face = next(f for f in shell.refs if not on & _face_edges(model, f))
    bad = tmp_path / "bad.step"
    bad.write_text(_without(text, face))
    col, diff = _compare(src, bad)
    assert diff["lost"] == [], (diff, col.problems)
    named = {p.entity: p.reason for p in col.problems if p.kind == "affected"}
    for r in col.curves:
        assert r.edge_entity in named or r.entity in named, (r, col.problems)
    gapped = [why for why in named.values() if f"whose face #{face}" in why]
    assert gapped, col.problems


def _face_edges(model: Any, face: int) -> set[int]:
    from splinecad.step_match import face_edges

    return face_edges(model, face)


def test_loose_match_needs_the_same_values_or_a_unit() -> None:
    """A curve matched by its poles: the same values, or the values times one length unit
    (OCCT converts inches or metres); a curve only ulps away is another one (trj4: a
    segment OCCT's healing made beside an entity took that entity's id)."""
    from splinecad.step_match import match_loose, scan_curves

    text = ("ISO-10303-21;HEADER;ENDSEC;DATA;#1=CARTESIAN_POINT('',(4.7,-0.9,0.05));"
            "#2=CARTESIAN_POINT('',(4.6,-0.9,0.05));"
            "#3=QUASI_UNIFORM_CURVE('',1,(#1,#2),.UNSPECIFIED.,.F.,.U.);ENDSEC;"
            "END-ISO-10303-21;")
    loose = scan_curves(scan(text), {})
    pts = [[4.7, -0.9, 0.05], [4.6, -0.9, 0.05]]
    same = BSplineCurve(pts, [0, 0, 1, 1], 1)
    inch = BSplineCurve([[25.4 * x for x in p] for p in pts], [0, 0, 1, 1], 1)
    near = BSplineCurve([[4.700000000000001, -0.9, 0.05], [4.6, -0.9, 0.05]], [0, 0, 1, 1], 1)
    assert match_loose(same, loose) == [3]
    assert match_loose(inch, loose) == [3]
    assert match_loose(near, loose) == []


def test_edge_used_by_a_malformed_statement_is_named(tmp_path: Path) -> None:
    """An ORIENTED_EDGE the scan cannot parse: the face using it loses that edge in OCCT's
    transfer (healed), the other face keeps it, with a range that may change (kicad led0603,
    a '(' turned into ','): the record of its EDGE_CURVE is named."""
    cq = pytest.importorskip("cadquery")
    src = tmp_path / "spline.step"
    shape = cq.Workplane().spline([(0, 0), (1, 1), (2, 0.5)], includeCurrent=False).close()
    cq.exporters.export(shape.extrude(1), str(src))
    text = src.read_text()
    model = scan(text)
    recs = step.read_step(src)
    edge = recs[0].edge_entity
    users = [e for e in model.entities.values() if "ORIENTED_EDGE" in e.parts
             and edge in e.refs]
    stmt = text[users[0].start:users[0].end]
    bad = tmp_path / "bad.step"
    bad.write_text(text.replace(stmt, stmt.replace("ORIENTED_EDGE(", "ORIENTED_EDGE,", 1), 1))
    assert users[0].id in scan(bad.read_text()).broken
    col, diff = _compare(src, bad)
    assert diff["lost"] == [], (diff, col.problems)
    assert edge in {p.entity for p in col.problems} or recs[0].entity in {
        p.entity for p in col.problems}


def test_edges_of_a_representation_without_its_context_are_named(tmp_path: Path) -> None:
    """The context of a shape representation (its units and uncertainty) gone, e.g. cut off
    at the end of the file (kicad led0603): OCCT reads the shape with its default precision
    and the ranges of its edges change in the last digits.  Each of its records is named."""
    cq = pytest.importorskip("cadquery")
    src = tmp_path / "spline.step"
    shape = cq.Workplane().spline([(0, 0), (1, 1), (2, 0.5)], includeCurrent=False).close()
    cq.exporters.export(shape.extrude(1), str(src))
    text = src.read_text()
    model = scan(text)
    (rep,) = [e for e in model.entities.values()
              if "ADVANCED_BREP_SHAPE_REPRESENTATION" in e.parts]
    ctx = int(rep.parts["ADVANCED_BREP_SHAPE_REPRESENTATION"][-1])
    bad = tmp_path / "bad.step"
    bad.write_text(_without(text, ctx))
    col, diff = _compare(src, bad)
    assert diff["lost"] == [], (diff, col.problems)
    why = {p.entity: p.reason for p in col.problems}
    assert col.curves
    for r in col.curves:
        assert f"context #{ctx}" in why.get(r.edge_entity, why.get(r.entity, "")), col.problems
