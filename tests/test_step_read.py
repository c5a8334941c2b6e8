"""read_step on corrupted STEP files: a clear error naming the entity, no crash, nothing lost.

The reproducers of ../shared/repro (repro_step_read_segfault.py,
repro_step_exact_knots_merged.py, repro_step_short_domain_lost.py) as tests, the
corruptions of the issue applied to a real corpus file (entity #1144 of
occt__bug27693_cornetta-step.stp) and to a file written here, and a generated set of
edits (truncations, deleted and duplicated lines, changed delimiters) run in a child
process so that a crash fails the test instead of killing pytest.  The oracle for
"nothing lost" is the file before the edit: every other curve comes back bit for bit.
Set SPLINECAD_STEP_EDITS=N for a larger generated set (default: a small CI slice).
"""

from __future__ import annotations

import json
import os
import pathlib
import re
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from splinecad import BSplineCurve, knots
from splinecad.errors import DomainError, SplineError, StepFileError

pytest.importorskip("OCP")
from splinecad import step  # noqa: E402
from splinecad.step_syntax import scan  # noqa: E402

CORNETTA = "occt__bug27693_cornetta-step.stp"


def _two_curves() -> list[BSplineCurve]:
    c1 = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], knots.clamped_uniform(4, 3), 3)
    c2 = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0], [5, 1, 1]],
                      knots.clamped_uniform(5, 2), 2, weights=[1, 2, 1, 2, 1])
    return [c1, c2]


def _bspline_statement(text: str, degree: int) -> str:
    m = re.search(rf"#\d+ = B_SPLINE_CURVE_WITH_KNOTS\('',{degree},.*?;", text, re.S)
    assert m is not None
    return m.group()


def _run(code: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout,
                          env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})


# -- the crash edits (repro_step_read_segfault.py) ----------------------------------------
def test_crash_edits_give_step_file_error_naming_the_entity(tmp_path: Path) -> None:
    """'(' before the knot list removed; the entity's first line duplicated: both used to
    kill the process in TransferRoots.  Run in a child process (a crash fails here)."""
    text = step.write_step(_two_curves(), tmp_path / "ok.step").read_text()
    stmt = _bspline_statement(text, 3)
    eid = int(stmt[1:stmt.index(" ")])
    first = stmt.splitlines(keepends=True)[0]
    variants = {"paren": text.replace(stmt, stmt.replace("(4,4),(", "(4,4),", 1)),
                "dup": text.replace(first, first + first, 1)}
    for name, body in variants.items():
        assert body != text
        (tmp_path / f"{name}.step").write_text(body)
    res = _run(f"""
        import json
        from pathlib import Path
        from splinecad import step
        from splinecad.errors import StepFileError
        out = {{}}
        for name in ("paren", "dup"):
            path = Path({str(tmp_path)!r}) / (name + ".step")
            try:
                step.read_step(path)
                raised = None
            except StepFileError as exc:
                raised = str(exc)
            col = step.read_step(path, errors="collect")
            out[name] = [raised, [p.entity for p in col.problems], len(col.curves),
                         [c.entity for c in col.curves]]
        print(json.dumps(out))
    """)
    assert res.returncode == 0, res.stderr[-3000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    for name, (raised, entities, n_curves, kept) in out.items():
        assert raised is not None and f"#{eid}" in raised and "ok.step" not in raised, name
        assert str(tmp_path / f"{name}.step") in raised
        assert eid in entities, (name, entities)
        assert n_curves == 1 and eid not in kept, name  # the other curve is not lost


def test_cli_survives_the_crash_edit(tmp_path: Path) -> None:
    text = step.write_step(_two_curves(), tmp_path / "ok.step").read_text()
    stmt = _bspline_statement(text, 3)
    bad = tmp_path / "bad.step"
    bad.write_text(text.replace(stmt, stmt.replace("(4,4),(", "(4,4),", 1)))
    res = _run(f"""
        import sys
        from splinecad.cli import main
        sys.exit(main(["validate", {str(bad)!r}, "--report", {str(tmp_path / "rep")!r},
                       "--no-progress"]))
    """)
    assert res.returncode not in (0, -11), res.stderr[-2000:]
    assert "#" + stmt[1:stmt.index(" ")] in res.stdout


# -- the corruptions of the issue ----------------------------------------------------------
def _edits(stmt: str, knot: str, first_knots: str, degree: str) -> dict[str, tuple[str, str]]:
    """name -> (edited statement, what the message must say)."""
    return {
        "letters in a knot": (stmt.replace(knot, knot[:-6] + "AB" + knot[-4:], 1), "syntax"),
        "two decimal points": (stmt.replace(knot, knot[:3] + "." + knot[3:], 1), "syntax"),
        "decreasing knot": (stmt.replace(knot, "-99.5", 1), "knots must increase"),
        "multiplicity 4 -> 5": (stmt.replace(first_knots, "(5," + first_knots[3:], 1),
                                "multiplicity 5"),
        "degree 0": (stmt.replace(degree, "('',0,", 1), "degree 0"),
        "degree 40": (stmt.replace(degree, "('',40,", 1), "degree 40"),
        "1.E+400": (stmt.replace(knot, "1.E+400", 1), "not a finite number"),
        "NAN": (stmt.replace(knot, "NAN", 1), "not a finite number"),
        "'(' removed": (stmt.replace(".F.,(4,", ".F.,4,", 1), "syntax"),
    }


def test_corruptions_of_a_corpus_file(step_corpus: list[Path], tmp_path: Path) -> None:
    """Entity #1144 of the cornetta file: each corruption names #1144, raises, and with
    errors='collect' every other curve of the file comes back bit for bit."""
    src = next((p for p in step_corpus if p.name == CORNETTA), None)
    if src is None:
        pytest.skip(f"{CORNETTA} not in the corpus")
    text = src.read_text(encoding="latin-1")
    stmt = text[text.index("#1144=B_SPLINE"):]
    stmt = stmt[: stmt.index(";") + 1]
    good = {r.entity: r.curve for r in step.read_step(src)}
    assert 1144 in good and len(good) > 100
    model = scan(text)
    for name, (edited, says) in _edits(stmt, "-7.05956363784271", "(4,1,1,1,1,1,",
                                       "('',3,").items():
        assert edited != stmt, name
        path = tmp_path / f"{name}.stp"
        path.write_text(text.replace(stmt, edited), encoding="latin-1")
        with pytest.raises(StepFileError) as info:
            step.read_step(path)
        msg = str(info.value)
        assert "#1144" in msg and str(path) in msg and says in msg, (name, msg)
        res = step.read_step(path, errors="collect")
        assert [p.entity for p in res.problems if p.kind != "affected"] == [1144], \
            (name, res.problems)
        # the other curves of the faces #1144 bounds are named (OCCT heals those faces),
        # and still come back; so are those faces when not on a plane (a seam OCCT adds
        # to them may change)
        affected = [p for p in res.problems if p.kind == "affected"]
        faces = {e.id for e in model.entities.values() if "ADVANCED_FACE" in e.parts}
        assert affected and all("#1144" in p.reason and (p.entity in good or p.entity in faces)
                                for p in affected)
        assert not res.isolated
        back = {r.entity: r.curve for r in res.curves}
        assert set(back) == set(good) - {1144}, name
        assert all(back[k] == good[k] for k in back), name


def test_corruptions_of_a_written_file(tmp_path: Path) -> None:
    """The same corruptions on a file written here (no corpus needed)."""
    curves = _two_curves()
    text = step.write_step(curves, tmp_path / "ok.step").read_text()
    stmt = _bspline_statement(text, 3)
    eid = int(stmt[1:stmt.index(" ")])
    knot = re.findall(r"[-+]?\d\.\d*E[-+]\d+", stmt)[-1]  # the last knot (its only reals)
    for name, (edited, says) in _edits(stmt, knot, "(4,4)", "('',3,").items():
        if edited == stmt:
            continue
        path = tmp_path / "bad.step"
        path.write_text(text.replace(stmt, edited))
        with pytest.raises(StepFileError, match=f"#{eid}") as info:
            step.read_step(path)
        assert says in str(info.value), (name, str(info.value))
        assert info.value.path == str(path) and info.value.problems
        res = step.read_step(path, errors="collect")
        assert eid in {p.entity for p in res.problems}, name
        assert [r.curve.degree for r in res.curves] == [2], name


def test_one_untransferable_entity_does_not_empty_the_file(tmp_path: Path) -> None:
    """OCCT's TransferRoots transfers nothing when one entity is bad: the placeholder
    repair keeps the others."""
    text = step.write_step(_two_curves(), tmp_path / "ok.step").read_text()
    stmt = _bspline_statement(text, 3)
    path = tmp_path / "mult.step"
    path.write_text(text.replace(stmt, stmt.replace("(4,4)", "(5,4)", 1)))
    res = step.read_step(path, errors="collect")
    assert len(res.curves) == 1 and res.curves[0].curve.degree == 2
    assert res.problems[0].kind == "bspline" and "multiplicit" in res.problems[0].reason


def test_structure_problems(tmp_path: Path) -> None:
    path = tmp_path / "t.step"
    path.write_text("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=CARTESIAN_POINT('',(0.,0.,0.));\n")
    res = step.read_step(path, errors="collect")
    reasons = " ".join(p.reason for p in res.problems)
    assert "ENDSEC" in reasons and "END-ISO-10303-21" in reasons
    path.write_text("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=LINE('',#2,#3);\nENDSEC;\n"
                    "END-ISO-10303-21;\n")
    with pytest.raises(StepFileError, match="#1.*#2, #3"):
        step.read_step(path)
    with pytest.raises(SplineError, match="errors"):
        step.read_step(path, errors="ignore")  # type: ignore[arg-type]


def test_scan_finds_the_problems() -> None:
    body = ("ISO-10303-21;HEADER;ENDSEC;DATA;#1=CARTESIAN_POINT('a;b',(0.,1.E+400,2.));"
            "#2=CARTESIAN_POINT('',(1.0.,2.,3.));#3=FOO(#1,'it''s');#3=BAR();"
            "/* a comment ; */#4=(A(1)B((2,3)));#5=X(1,,2);ENDSEC;END-ISO-10303-21;")
    m = scan(body)
    got = {(p.entity, p.kind) for p in m.problems}
    assert got == {(1, "value"), (2, "syntax"), (3, "syntax"), (5, "syntax")}, m.problems
    assert m.entities[3].params("FOO")[1] == "it's"
    assert m.entities[4].types == ("A", "B")


# -- generated edits ---------------------------------------------------------------------
def _edit_run(files: list[Path], n: int, out: Path) -> list[dict]:  # type: ignore[type-arg]
    """splinecad.validation.step_edits in a fresh process (it forks one child per edit)."""
    res = subprocess.run([sys.executable, "-m", "splinecad.validation.step_edits", "--edits",
                          str(n), "--json", str(out), *map(str, files)], capture_output=True,
                         text=True, timeout=3600,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert out.exists(), res.stdout[-2000:] + res.stderr[-3000:]
    return list(json.loads(out.read_text()))


def _judge_rows(rows: list[dict]) -> None:  # type: ignore[type-arg]
    bad = [r for r in rows if r["outcome"] in ("crash", "hang", "escaped", "unnamed-error")]
    assert not bad, bad[:5]
    for r in rows:
        if r["kind"] == "retype":  # a clean error naming the entity, or a legal retyping
            assert r["lost"] == [], r
        elif r["outcome"] == "changed":
            raise AssertionError(f"an edit changed the curves without an error: {r}")


def test_generated_edits_never_crash_or_hang(tmp_path: Path) -> None:
    """Truncations, deleted and duplicated lines, changed delimiters and retyped references
    of a written file, each read in its own child with a time limit: no crash, no hang, a
    StepFileError naming the file (and the retyped entity) or the same curves bit for bit;
    with errors='collect' no curve lost without a problem naming it.
    SPLINECAD_STEP_EDITS=N runs N edits (default: a CI slice of 15)."""
    step.write_step(_two_curves(), tmp_path / "ok.step")
    n = int(os.environ.get("SPLINECAD_STEP_EDITS", "15"))
    rows = _edit_run([tmp_path / "ok.step"], n, tmp_path / "rows.json")
    assert len(rows) == n
    _judge_rows(rows)
    assert {r["kind"] for r in rows} == {"trunc", "del", "dup", "delim", "retype"}


def test_generated_edits_of_a_corpus_file(step_corpus: list[Path], tmp_path: Path) -> None:
    """The same on a real file with topology (edges, faces, pcurves): retyped references
    there reach OCCT's topology transfer."""
    src = next((p for p in step_corpus if p.name == "occt-screw.step"), None)
    if src is None:
        pytest.skip("occt-screw.step not in the corpus")
    n = max(5, int(os.environ.get("SPLINECAD_STEP_EDITS", "5")) // 2)
    _judge_rows(_edit_run([src], n, tmp_path / "rows.json"))


# -- round trips (repro_step_exact_knots_merged.py, repro_step_short_domain_lost.py) -------
def test_knots_six_ulps_apart_near_1e220_stay_distinct(tmp_path: Path) -> None:
    kn = [0.0] * 6 + [1.7327494812798457e+220, 1.7327494812798465e+220] + [2.3e222] * 6
    c = BSplineCurve(np.random.default_rng(0).uniform(-1, 1, (8, 3)), kn, 5)
    (back,) = step.read_step(step.write_step(c, tmp_path / "k.step"))
    assert back.curve == c
    assert back.curve.knots[6] != back.curve.knots[7]


def test_values_sharing_a_16_digit_form_stay_distinct(tmp_path: Path) -> None:
    """Poles and weights too, at both ends of the double range."""
    big = np.nextafter(1.7327494812798457e+220, np.inf)
    tiny = 1.2345678901234567e-150
    pts = np.array([[big, 1.0, 2.0], [np.nextafter(big, np.inf), tiny, 0.0],
                    [np.nextafter(tiny, 1.0), 3.0, 4.0], [5.0, 6.0, 7.0]])
    c = BSplineCurve(pts, knots.clamped_uniform(4, 3), 3, weights=[1.0, 2.0, 3.0, 1.0])
    (back,) = step.read_step(step.write_step(c, tmp_path / "p.step"))
    assert np.array_equal(back.curve.control_points, pts)


def test_short_domain_is_refused_not_lost(tmp_path: Path) -> None:
    ctrl = [[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]]
    ok = BSplineCurve(ctrl, knots.clamped_uniform(4, 3, (0.0, 1e-9)), 3)
    assert len(step.read_step(step.write_step([ok], tmp_path / "ok.step"))) == 1
    for a, length in ((0.0, 1e-12), (0.0, 5e-10), (1000.0, 1e-9)):
        c = BSplineCurve(ctrl, knots.clamped_uniform(4, 3, (a, a + length)), 3)
        with pytest.raises(DomainError, match=r"curves_or_shapes\[1\].*parametric confusion"):
            step.write_step([ok, c], tmp_path / "short.step")
    assert not (tmp_path / "short.step").exists()


# -- the corpus: clean, named --------------------------------------------------------------
def test_corpus_reads_clean_with_entities(step_corpus: list[Path]) -> None:
    for path in step_corpus:
        res = step.read_step(path, errors="collect")
        assert res.problems == [] and not res.isolated, (path.name, res.problems[:3])
        text = pathlib.Path(path).read_text(encoding="latin-1")
        if "EDGE_CURVE" in text:
            named = [r for r in res.curves if r.entity is not None]
            assert named, path.name
            for r in named:
                assert re.search(rf"(?m)^#{r.entity}\s*=", text), (path.name, r.entity)
            assert any(r.edge_entity is not None and r.same_sense is not None
                       and r.solid is not None for r in res.curves), path.name


def test_face_boundary_curves_are_named(step_corpus: list[Path]) -> None:
    """occt__trj4 has no EDGE_CURVE: its faces are CURVE_BOUNDED_SURFACEs bounded by
    SURFACE_CURVEs on (quasi-uniform and rational) B-spline curves.  Every curve is named by
    its entity, whose control points (read here from the file by the scan) are the curve's,
    and by the chain of entities that puts it in a face."""
    from splinecad.step_syntax import bspline_data

    src = next((p for p in step_corpus if p.name.startswith("occt__trj4")), None)
    if src is None:
        pytest.skip("occt__trj4 not in the corpus")
    model = scan(src.read_bytes())
    res = step.read_step(src, errors="collect", periodic=False)  # (as the file has them)
    assert res.problems == [] and len(res.curves) > 200
    for r in res.curves:
        assert r.entity is not None and r.via, r
        data = bspline_data(model, model.entities[r.entity])
        poles = np.asarray(data.poles)
        if r.curve.is_periodic:  # OCCT's SetPeriodic on a closed curve keeps a subset
            rows = {tuple(p) for p in poles}
            assert all(tuple(p) in rows for p in r.curve.control_points), r.entity
        else:
            assert np.array_equal(poles, r.curve.control_points), r.entity
        assert data.degree == r.curve.degree
        first = r.via.split(" < ")[0]
        assert re.fullmatch(r"#\d+ (SURFACE_CURVE|TRIMMED_CURVE|GEOMETRIC_CURVE_SET)", first), r.via
        user = model.entities[int(first.split()[0][1:])]
        assert r.entity in user.refs


# -- every record names where it comes from -----------------------------------------------
_CLOSED_SURFACES = {"CYLINDRICAL_SURFACE", "CONICAL_SURFACE", "SPHERICAL_SURFACE",
                    "TOROIDAL_SURFACE", "SURFACE_OF_REVOLUTION", "B_SPLINE_SURFACE_WITH_KNOTS",
                    "DEGENERATE_TOROIDAL_SURFACE"}


def test_every_record_names_its_entity(step_corpus: list[Path]) -> None:
    """Each record names its B-spline curve entity, or (a curve OCCT made: the seam its
    healing adds to a face on a closed surface, 44 degree-1 lines in the piattello file) the
    face it was made on, with the surface and how, in ``via``; an edge OCCT split names
    its EDGE_CURVE."""
    made = 0
    for path in step_corpus:
        model = scan(path.read_bytes())
        res = step.read_step(path, errors="collect", periodic=False)
        assert res.problems == [], path.name
        for r in res.curves:
            assert r.entity is not None or r.made_from is not None, (path.name, r)
            if r.made_from is None:
                continue
            made += 1
            face = model.entities[r.made_from]
            assert {"ADVANCED_FACE", "FACE_SURFACE"} & set(face.parts), (path.name, r)
            assert r.via is not None and f"#{r.made_from} " in r.via, r.via
            if r.via.startswith("a seam"):
                surf = next(model.entities[x] for x in face.refs
                            if model.entities[x].types[0] in _CLOSED_SURFACES)
                assert f"#{surf.id} {surf.types[0]}" in r.via, r.via
                assert r.solid is not None, r
            if r.edge_entity is not None:
                assert r.edge_entity in model.entities
    assert made >= 44 or not any(p.name.startswith("occt__bug27453") for p in step_corpus)


def test_converted_records_name_their_entity(step_corpus: list[Path]) -> None:
    src = next((p for p in step_corpus if p.name == "occt-screw.step"), None)
    if src is None:
        pytest.skip("occt-screw.step not in the corpus")
    model = scan(src.read_bytes())
    res = step.read_step(src, errors="collect", convert=True)
    conv = [r for r in res.curves if r.converted]
    assert conv and res.problems == []
    for r in conv:
        assert r.entity is None and r.made_from is not None and r.edge_entity is not None
        kind = model.entities[r.made_from].types[0]
        assert not model.entities[r.made_from].is_bspline_curve()
        assert r.via == f"converted from #{r.made_from} {kind}"


# -- corruptions OCCT's parser reads differently from the scan ---------------------------
def _compare(src: Path, edited: Path) -> tuple[Any, dict[str, list[str]]]:
    from splinecad.validation.step_edits import compare_read, fingerprints

    col, _, diff = compare_read(fingerprints(step.read_step(src)), edited)
    return col, diff


def test_statements_merged_or_defined_twice_lose_no_unnamed_curve(step_corpus: list[Path],
                                                                   tmp_path: Path) -> None:
    """A ';' turned into ',' merges two statements for the scan while OCCT's parser reads
    both; an id defined twice with other values: OCCT's entities no longer line up with the
    file's by position.  Each gives a StepFileError naming the entity; with
    errors='collect' every record (curve, EDGE_CURVE, range, bit for bit) of the clean file
    comes back or is named."""
    src = next((p for p in step_corpus if p.name == "occt-screw.step"), None)
    if src is None:
        pytest.skip("occt-screw.step not in the corpus")
    text = src.read_text(encoding="latin-1")
    model = scan(text)
    pts = [e for e in model.entities.values() if e.types == ("CARTESIAN_POINT",)]
    merged = pts[len(pts) // 2]
    end = merged.end - 1
    assert text[end] == ";"
    twice = pts[len(pts) // 3]
    stmt = text[twice.start:twice.end]
    other = re.sub(r"\(([^()]*)\)\s*\)\s*;$", "(1.5,2.5,3.5));", stmt.strip())
    assert other != stmt.strip()
    cases = {merged.id: text[:end] + "," + text[end + 1:],
             twice.id: text[:twice.end] + "\n" + other + text[twice.end:]}
    for eid, body in cases.items():
        path = tmp_path / f"e{eid}.step"
        path.write_text(body, encoding="latin-1")
        with pytest.raises(StepFileError, match=f"#{eid}"):
            step.read_step(path)
        col, diff = _compare(src, path)
        assert eid in {p.entity for p in col.problems}
        assert diff["lost"] == [], (eid, diff["lost"][:5], col.problems[:5])
        kept = [r for r in col.curves if r.edge_entity is not None]
        assert kept, eid  # the records keep their EDGE_CURVE ids
