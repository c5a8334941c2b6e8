"""Wrongly typed references in STEP files: named before OCCT sees them, never a crash.

OCCT's parser keeps a null for a reference of the wrong type and its transfer then drops
shapes silently or dereferences the null (SIGSEGV: a LINE whose vector is a point, a
B-spline on a DIRECTION).  Each case here is a file that passes the syntax scan; read_step
must raise a StepFileError naming the file, the entity and the reason, and
``errors="collect"`` must give back every other curve bit for bit (a curve that depends on
the corrupted entity may be left out, but then a problem names it).  The reads run in a
child process, so a crash fails the test instead of killing pytest.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from splinecad import BSplineCurve, knots
from splinecad.step_syntax import scan
from splinecad.step_types import allowed, attributes_of, check_types

SCREW = "occt-screw.step"


def _scan(data: str):  # type: ignore[no-untyped-def]
    return scan("ISO-10303-21;HEADER;ENDSEC;DATA;" + data + "ENDSEC;END-ISO-10303-21;")


# -- the table ---------------------------------------------------------------------------
def test_attributes_follow_the_supertypes() -> None:
    assert attributes_of("EDGE_CURVE") == ("name", "edge_start:VERTEX", "edge_end:VERTEX",
                                           "edge_geometry:CURVE", "same_sense")
    assert attributes_of("ADVANCED_FACE") == ("name", "bounds:*FACE_BOUND",
                                              "face_geometry:SURFACE", "same_sense")
    assert attributes_of("EDGE_LOOP") == ("name", "edge_list:*ORIENTED_EDGE")
    assert {"SEAM_CURVE", "BOUNDED_SURFACE_CURVE", "QUASI_UNIFORM_CURVE", "PCURVE",
            "OUTER_BOUNDARY_CURVE"} <= allowed("CURVE")
    assert "CARTESIAN_POINT" not in allowed("CURVE") and "EDGE_CURVE" not in allowed("CURVE")
    assert allowed("axis2_placement") == {"AXIS2_PLACEMENT_2D", "AXIS2_PLACEMENT_3D"}


def test_check_types_names_entity_attribute_and_types() -> None:
    m = _scan("#1=CARTESIAN_POINT('',(0.,0.,0.));#2=VERTEX_POINT('',#1);"
              "#3=EDGE_CURVE('',#2,#1,#1,.T.);#4=ORIENTED_EDGE('',*,*,#3,.T.);"
              "#5=EDGE_LOOP('',(#4,#3));#6=VERTEX_POINT('',$);#7=LINE('',#1,7.);"
              "#8=SEAM_CURVE('',#7,(#7),.PCURVE_S1.);#9=EDGE_CURVE('',#2,#2,#8,.T.);"
              "#10=FOO_CURVE('',#1);#11=EDGE_CURVE('',#2,#2,#10,.T.);"
              "#12=(CURVE()B_SPLINE_CURVE(1,(#1,#1),.UNSPECIFIED.,.F.,.F.)"
              "B_SPLINE_CURVE_WITH_KNOTS((2,2),(0.,1.),.UNSPECIFIED.)REPRESENTATION_ITEM(''));")
    got = sorted((p.entity, p.reason) for p in check_types(m))
    assert got == [
        (3, "EDGE_CURVE: edge_end is #1, a CARTESIAN_POINT, not a vertex"),
        (3, "EDGE_CURVE: edge_geometry is #1, a CARTESIAN_POINT, not a curve"),
        (5, "EDGE_LOOP: edge_list[1] is #3, an EDGE_CURVE, not an oriented_edge"),
        (6, "VERTEX_POINT: vertex_geometry is $, not a reference to a point"),
        (7, "LINE: dir is 7.0, not a reference to a vector"),
        (8, "SEAM_CURVE: associated_geometry[0] is #7, a LINE, not a pcurve_or_surface"),
        (12, "complex entity (CURVE B_SPLINE_CURVE B_SPLINE_CURVE_WITH_KNOTS"
             " REPRESENTATION_ITEM) lacks the parts BOUNDED_CURVE,"
             " GEOMETRIC_REPRESENTATION_ITEM its other parts need"),
    ], got
    # '*' (derived) is accepted, a SEAM_CURVE is a curve, an unknown type is left to OCCT
    assert all(p.entity not in (4, 9, 10, 11) for p in m.problems)


def test_pcurve_representation_holds_one_curve() -> None:
    m = _scan("#1=CARTESIAN_POINT('',(0.,0.));#2=DIRECTION('',(1.,0.));"
              "#3=AXIS2_PLACEMENT_2D('',#1,#2);#4=(GEOMETRIC_REPRESENTATION_CONTEXT(2)"
              "PARAMETRIC_REPRESENTATION_CONTEXT()REPRESENTATION_CONTEXT('',''));"
              "#5=DEFINITIONAL_REPRESENTATION('',(#3),#4);#6=PLANE('',#9);#7=PCURVE('',#6,#5);"
              "#8=CARTESIAN_POINT('',(0.,0.,0.));#9=AXIS2_PLACEMENT_3D('',#8,$,$);")
    (p,) = check_types(m)
    assert p.entity == 5 and "AXIS2_PLACEMENT_2D, not a curve" in p.reason
    assert "PCURVE #7" in p.reason


# -- corrupted files, read in a child --------------------------------------------------------
_CHILD = """
import json, sys
from pathlib import Path
from splinecad import step
from splinecad.errors import StepFileError
clean_path, paths = sys.argv[1], sys.argv[2:]
clean = {(r.entity, r.edge_entity): r for r in step.read_step(clean_path)}
out = []
for path in paths:
    try:
        step.read_step(path)
        raised = None
    except StepFileError as exc:
        raised = str(exc)
    col = step.read_step(path, errors="collect")
    named = {p.entity for p in col.problems if p.entity is not None}
    back = {(r.entity, r.edge_entity): r for r in col.curves}
    same = [k for k, r in back.items() if k in clean and r.curve == clean[k].curve
            and r.first == clean[k].first and r.last == clean[k].last]
    lost = [k for k in clean if k not in same and not (set(x for x in k if x) & named)]
    extra = [k for k, r in back.items() if k not in clean
             and not (r.made_from is not None and r.made_from in named)]
    out.append([raised, [p.entity for p in col.problems], lost, extra, len(same)])
print(json.dumps(out))
"""


def _read_in_child(clean: Path, paths: list[Path]) -> list[list]:  # type: ignore[type-arg]
    res = subprocess.run([sys.executable, "-c", textwrap.dedent(_CHILD), str(clean),
                          *map(str, paths)], capture_output=True, text=True, timeout=1800,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert res.returncode == 0, res.stderr[-3000:]
    return list(json.loads(res.stdout.strip().splitlines()[-1]))


def _retyped(text: str, eid: int, k: int, target: int) -> str:
    """``text`` with the k-th reference inside entity #eid pointed at #target."""
    m = scan(text)
    e = m.entities[eid]
    stmt = text[e.start:e.end]
    hit = list(re.finditer(r"#(\d+)", stmt))[1:][k]
    return text[:e.start] + stmt[:hit.start()] + f"#{target}" + stmt[hit.end():] + text[e.end:]


def _check(outcomes: list[list], cases: list[tuple[str, int, str]],  # type: ignore[type-arg]
           paths: list[Path]) -> None:
    for (name, eid, says), path, (raised, entities, lost, extra, _) in zip(cases, paths,
                                                                            outcomes):
        assert raised is not None, name
        assert str(path) in raised and f"#{eid}" in raised and says in raised, (name, raised)
        assert entities and entities[0] == eid, (name, entities)
        assert lost == [] and extra == [], (name, lost, extra)


def test_wrong_reference_types_in_a_corpus_file(step_corpus: list[Path],
                                                tmp_path: Path) -> None:
    src = next((p for p in step_corpus if p.name == SCREW), None)
    if src is None:
        pytest.skip(f"{SCREW} not in the corpus")
    text = src.read_text(encoding="latin-1")
    m = scan(text)

    def one(kind: str) -> int:
        ids = [e.id for e in m.entities.values() if e.types == (kind,)]
        return ids[len(ids) // 2]

    point, direction, vertex, line = (one(t) for t in ("CARTESIAN_POINT", "DIRECTION",
                                                      "VERTEX_POINT", "LINE"))
    face, surf_curve = one("ADVANCED_FACE"), one("SURFACE_CURVE")
    spline = next(e.id for e in m.entities.values() if e.types == ("B_SPLINE_CURVE_WITH_KNOTS",))
    cases = [  # (name, entity, k-th reference, target, what the message says)
        ("EDGE_CURVE on a point", one("EDGE_CURVE"), 2, point, "not a curve"),
        ("EDGE_CURVE start on a LINE", one("EDGE_CURVE"), 0, line, "not a vertex"),
        ("control point a DIRECTION", spline, 1, direction, "is a DIRECTION"),
        ("control point a VERTEX_POINT", spline, 1, vertex, "is a VERTEX_POINT"),
        ("face bound a LINE", face, 0, line, "not a face_bound"),
        ("face surface a point", face, -1, point, "not a surface"),
        ("PCURVE on a point", one("PCURVE"), 1, point, "not a definitional_representation"),
        ("SURFACE_CURVE 3-D curve a vertex", surf_curve, 0, vertex, "not a curve"),
        ("SURFACE_CURVE pcurve a LINE", surf_curve, 1, line, "not a pcurve_or_surface"),
        ("ORIENTED_EDGE on a vertex", one("ORIENTED_EDGE"), 0, vertex, "not an edge"),
        ("VERTEX_POINT on a DIRECTION", vertex, 0, direction, "not a point"),
        ("LINE vector a point (SIGSEGV)", line, 1, point, "not a vector"),
        ("VECTOR direction a point (SIGSEGV)", one("VECTOR"), 0, point, "not a direction"),
        ("placement axis a point", one("AXIS2_PLACEMENT_3D"), 1, point, "not a direction"),
        ("pcurve curve a placement (SIGSEGV)", one("DEFINITIONAL_REPRESENTATION"), 0,
         one("AXIS2_PLACEMENT_3D"), "must hold one curve"),
        ("shell face a loop", one("CLOSED_SHELL"), 0, one("EDGE_LOOP"), "not a face"),
    ]
    paths = []
    for i, (_, eid, k, target, _) in enumerate(cases):
        n = len(m.entities[eid].refs)
        path = tmp_path / f"case{i}.step"
        path.write_text(_retyped(text, eid, k % n, target), encoding="latin-1")
        paths.append(path)
    outcomes = _read_in_child(src, paths)
    _check(outcomes, [(c[0], c[1], c[4]) for c in cases], paths)


def _two_curves() -> list[BSplineCurve]:
    c1 = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], knots.clamped_uniform(4, 3), 3)
    c2 = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0], [5, 1, 1]],
                      knots.clamped_uniform(5, 2), 2, weights=[1, 2, 1, 2, 1])
    return [c1, c2]


def test_wrong_types_and_missing_parts_in_a_written_file(tmp_path: Path) -> None:
    """No corpus needed: a trimmed curve on a point, a curve set holding a DIRECTION, and the
    rational (complex) B-spline without its CURVE part."""
    from splinecad import step

    clean = step.write_step(_two_curves(), tmp_path / "ok.step")
    text = clean.read_text()
    m = scan(text)
    trims = [e.id for e in m.entities.values() if e.types == ("TRIMMED_CURVE",)]
    sets = [e.id for e in m.entities.values() if e.types == ("GEOMETRIC_CURVE_SET",)]
    point = next(e.id for e in m.entities.values() if e.types == ("CARTESIAN_POINT",))
    direction = next(e.id for e in m.entities.values() if e.types == ("DIRECTION",))
    rational = next(e for e in m.entities.values() if "RATIONAL_B_SPLINE_CURVE" in e.parts)
    stmt = text[rational.start:rational.end]
    bodies = {
        "trimmed curve on a point": (trims[0], _retyped(text, trims[0], 0, point),
                                     "not a curve"),
        "curve set holds a DIRECTION": (sets[1], _retyped(text, sets[1], 0, direction),
                                        "not a geometric_set_select"),
        "complex without CURVE": (rational.id, text.replace(stmt, stmt.replace(" CURVE() ",
                                                                                " ", 1)),
                                  "lacks the part CURVE"),
    }
    paths = []
    for i, (_, body, _) in enumerate(bodies.values()):
        assert body != text
        paths.append(tmp_path / f"w{i}.step")
        paths[-1].write_text(body)
    outcomes = _read_in_child(clean, paths)
    cases = [(name, eid, says) for name, (eid, _, says) in bodies.items()]
    for (name, eid, says), path, (raised, entities, lost, extra, same) in zip(cases, paths,
                                                                              outcomes):
        assert raised is not None and str(path) in raised, name
        assert f"#{eid}" in raised and says in raised, (name, raised)
        assert entities[0] == eid and lost == [] and extra == [], (name, entities, lost)
        assert same == 1, name  # the other curve, bit for bit


def test_occt_parser_failure_never_reaches_the_transfer(tmp_path: Path) -> None:
    """A complex B-spline without RATIONAL_B_SPLINE_CURVE is a valid instance the scan
    accepts, but OCCT's parser does not recognize the combination: read_step names it from
    OCCT's check list and never runs the transfer in this process on such a file."""
    from splinecad import step
    from splinecad.errors import StepFileError

    text = step.write_step(_two_curves(), tmp_path / "ok.step").read_text()
    m = scan(text)
    rational = next(e for e in m.entities.values() if "RATIONAL_B_SPLINE_CURVE" in e.parts)
    stmt = text[rational.start:rational.end]
    cut = re.sub(r"RATIONAL_B_SPLINE_CURVE\(\([^)]*\)\)", "", stmt)
    assert cut != stmt
    path = tmp_path / "nr.step"
    path.write_text(text.replace(stmt, cut))
    user = next(e.id for e in m.entities.values() if rational.id in e.refs)
    with pytest.raises(StepFileError, match=f"#{user}: occt: OpenCASCADE's parser"):
        step.read_step(path)  # (OCCT names the entity that refers to the one it refused)
    res = step.read_step(path, errors="collect")
    assert res.isolated and res.problems[0].entity == user
    assert [r.curve.degree for r in res.curves] == [3]


def test_unknown_type_where_a_closed_type_belongs() -> None:
    """A VECTOR whose orientation is a PRESENTATION_LAYER_ASSIGNMENT (a type this table does
    not know) killed OCCT's transfer (SIGSEGV, generated retyping of the Voron file): every
    subtype of a direction is known, so it is reported; an unknown type where a curve
    belongs (an open type: newer APs add curves) is still left to OCCT."""
    m = _scan("#1=CARTESIAN_POINT('',(0.,0.,0.));#2=PRESENTATION_LAYER_ASSIGNMENT('','',(#1));"
              "#3=VECTOR('',#2,1.);#4=LINE('',#1,#3);#5=VERTEX_POINT('',#1);"
              "#6=FOO_CURVE('',#1);#7=EDGE_CURVE('',#5,#5,#6,.T.);#8=VERTEX_POINT('',#2);")
    got = sorted((p.entity, p.reason) for p in check_types(m))
    assert got == [
        (3, "VECTOR: orientation is #2, a PRESENTATION_LAYER_ASSIGNMENT, not a direction"),
    ], got
