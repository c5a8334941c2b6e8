"""Generators of malformed inputs: every public function, one bad argument at a time.

Each template is a call with named slots; a case keeps every slot valid but
one, which gets a value that the documented contract refuses (NaN, inf, None,
strings, complex, ragged, wrong shape, wrong length, out of range, out of the
domain, decreasing knots, bad enum strings).  The expected outcome is a
:class:`~splinecad.errors.SplineError` whose message names the argument.
"""

from __future__ import annotations

from dataclasses import dataclass

from .cases import Case
from .values import Rng

NAN = "math.nan"
INF = "math.inf"

ARR2 = ["None", "'abc'", "[[0.0, 1.0], [2.0]]",
        f"[[0.0, 0.0], [1.0, {NAN}], [2.0, 1.0], [3.0, 0.0]]",
        f"[[0.0, 0.0], [1.0, {INF}], [2.0, 1.0], [3.0, 0.0]]", "np.zeros((4, 2)) + 1j",
        "np.zeros((4, 2, 2))", "[1.0, 2.0, 3.0, 4.0]", "{'a': 1}",
        "np.array([[0, 'x'], [1, 2]], dtype=object)"]
ARR1 = ["None", "'abc'", "[[0.0, 1.0], [2.0]]", f"[0.0, {NAN}, 1.0]", f"[0.0, {INF}]",
        "np.zeros(3) + 1j", "np.zeros((2, 2))", "{'a': 1}"]
INT = ["-1", "2.5", "'3'", "None", NAN, "1j", "[2]"]
SCALAR = [NAN, INF, "None", "'0.5'", "0.5 + 0j", "object()"]
ENUM = ["'LEFT'", "None", "3", "''"]
TOL = ["'x'", "-1.0", "0.0", NAN, INF, "None"]
CURVE = ["'x'", "None", "3", "np.zeros(3)"]

#: base curves (valid) the method templates run on
BASES = [
    "c = BSplineCurve([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]], "
    "[0, 0, 0, 0, 1, 1, 1, 1], 3)",
    "c = BSplineCurve([[0.0], [1.0], [3.0], [2.0], [5.0]], [0, 0, 0, 0.5, 0.7, 1, 1, 1], 2, "
    "weights=[1.0, 2.0, 0.5, 1.0, 3.0])",
    "c = BSplineCurve.closed([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]], 2)",
    "c = BSplineCurve([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 1.0], [4.0, 0.0, 2.0], "
    "[5.0, 1.0, 0.0]], [-2, -1, 0, 1, 2, 3, 4, 5], 2)",
]


@dataclass
class Template:
    function: str
    call: str                      # with {slot} placeholders
    slots: dict[str, tuple[str, list[str], tuple[str, ...]]]  # slot: (valid, bad values, names)
    pre: tuple[str, ...] = ()
    uses_curve: bool = False
    bases: tuple[int, ...] = (0, 1, 2, 3)


def _t(function: str, call: str, uses_curve: bool = False, pre: tuple[str, ...] = (),
       bases: tuple[int, ...] = (0, 1, 2, 3),
       **slots: tuple[str, list[str], tuple[str, ...]]) -> Template:
    return Template(function, call, slots, pre, uses_curve, bases)


#: values that are bad only on an open curve (a closed one wraps parameters)
OUT_OF_DOMAIN = {"5.0", "-1e300", "[5.0]", "[-3.0, 0.5]", "-7.0", "[0.2, math.nan]"}


PTS = "[[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]]"
TEMPLATES = [
    _t("BSplineCurve", "BSplineCurve({P}, {K}, {p}, weights={W})",
       P=(PTS, ARR2 + ["[[0.0, 0.0]]", "np.zeros((4, 0))"], ("control_points",)),
       K=("[0, 0, 0, 0, 1, 1, 1, 1]", ARR1 + ["[0, 0, 0, 0, 1, 1, 1]", "[0, 0, 0, 0, 1, 1, 1, 0.5]",
                                              "[0, 0, 0, 0, 0, 1, 1, 1]",
                                              "[1, 1, 1, 1, 1, 1, 1, 1]",
                                              "[0, 0, 0, 0, 5e-324, 1, 1, 1]"], ("knots",)),
       p=("3", INT + ["0", "True", "10"], ("degree",)),
       W=("None", ARR1 + ["[1.0, -1.0, 1.0, 1.0]", "[1.0, 0.0, 1.0, 1.0]", "[1.0, 1.0]",
                          "[1.0, 1.0, 1.0, math.nan]"], ("weights",))),
    _t("BSplineCurve.closed", "BSplineCurve.closed({P}, {p}, knots={K}, weights={W})",
       P=(PTS, ARR2, ("control_points",)),
       p=("2", INT + ["0", "5"], ("degree",)),
       K=("None", ARR1 + ["[]", "[0, 1, 2, 3]", "[0, 0, 1, 2, 3, 4]", "[0, 1, 2, 3, 3.5, 2]",
                          "[0, 0, 0, 1, 2, 2, 2]"], ("knots",)),
       W=("None", ARR1 + ["[1.0, -2.0, 1.0, 1.0]"], ("weights",))),
    _t("BSplineCurve.derivatives", "c.derivatives({t}, {n}, side={side})", True,
       t=("0.5", SCALAR + ["[0.2, math.nan]", "5.0", "-1e300"], ("t",)),
       n=("2", ["-1", "2.5", "None", "'2'"], ("n",)),
       side=("'right'", ENUM, ("side",))),
    _t("BSplineCurve.__call__", "c({t})", True,
       t=("0.5", SCALAR + ["[[0.1], [0.2, 0.3]]", "5.0", "np.array(['a'])"], ("t",))),
    _t("BSplineCurve.insert_knot", "c.insert_knot({u}, {times})", True,
       u=("0.5", SCALAR + ["5.0", "[0.5]"], ("u",)),
       times=("1", ["-1", "2.5", "'1'", "None", "10"], ("times", "time(s)"))),
    _t("BSplineCurve.refine", "c.refine({v})", True,
       v=("[0.25, 0.75]", ARR1 + ["[5.0]", "[-3.0, 0.5]"], ("new_knots",))),
    _t("BSplineCurve.elevate_degree", "c.elevate_degree({times})", True,
       times=("1", ["-1", "2.5", "'1'", "None", "1j"], ("times",))),
    _t("BSplineCurve.split", "c.split({u})", True,
       u=("0.5", SCALAR + ["[0.2, 0.4]", "np.array([0.2, 0.4])", "5.0", "-7.0"], ("u",))),
    _t("BSplineCurve.transformed", "c.transformed({A})", True, bases=(0, 1, 2),
       A=("np.eye(2)", ["None", "'abc'", "np.eye(5)", f"[[1.0, {NAN}], [0.0, 1.0]]",
                        "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]]", "np.ones(2)",
                        "np.eye(2) + 1j", "[[1.0, 0.0], [1.0]]"], ("matrix",))),
    _t("continuity_at", "continuity_at(c, {u}, tol={tol})", True,
       u=("0.5", SCALAR + ["[0.5]", "5.0"], ("u",)),
       tol=("1e-9", TOL, ("tol",))),
    _t("join_continuity", "join_continuity(c, {b})", True,
       b=("c", CURVE, ("b",))),
    _t("continuity_report", "continuity.continuity_report({curve})",
       curve=("c", CURVE, ("curve",)), pre=(BASES[0],)),
    _t("knots.uniform", "knots.uniform({n}, {p}, {dom})",
       n=("5", INT + ["math.inf", "0"], ("n_control",)),
       p=("2", INT + ["0"], ("degree",)),
       dom=("(0.0, 1.0)", ["None", "(0.0, 1.0, 2.0)", "(1.0, 0.0)", f"({NAN}, 1.0)", "'ab'",
                           "(0.0, math.inf)", "(1e16, 1e16 + 2)"], ("domain",))),
    _t("knots.clamped_uniform", "knots.clamped_uniform({n}, {p}, {dom})",
       n=("5", INT + ["math.inf", "0"], ("n_control",)),
       p=("2", INT + ["0"], ("degree",)),
       dom=("(0.0, 1.0)", ["None", "(0.0, 1.0, 2.0)", "(1.0, 0.0)", f"({NAN}, 1.0)", "'ab'",
                           "(1e16, 1e16 + 2)"], ("domain",))),
    _t("knots.clamped_from_parameters", "knots.clamped_from_parameters({t}, {p})",
       t=("[0.0, 1.0, 2.0, 3.0]", ARR1 + ["[0.0, 2.0, 1.0, 3.0]", "[0.0, 1.0]"], ("parameters",)),
       p=("2", INT + ["0"], ("degree",))),
    _t("knots.from_multiplicities", "knots.from_multiplicities({d}, {m})",
       d=("[0.0, 1.0]", ARR1 + ["[1.0, 0.0]"], ("distinct",)),
       m=("[2, 2]", ["[2.5, 2]", "['a', 'b']", "[0, 1]", "[2]", "None", "[-1, 2]"], ("mults",))),
    _t("knots.find_span", "knots.find_span({K}, {p}, {u}, side={side})",
       K=("[0, 0, 0, 1, 2, 2, 2]", ARR1 + ["[2, 2, 2, 1, 0, 0, 0]"], ("knots",)),
       p=("2", INT + ["0"], ("degree",)),
       u=("[0.5]", ["'abc'", f"[{NAN}]", "None", "[1j]"], ("u",)),
       side=("'right'", ENUM, ("side",))),
    _t("knots.greville", "knots.greville({K}, {p})",
       K=("[0, 0, 0, 1, 2, 2, 2]", ARR1 + ["[2, 2, 2, 1, 0, 0, 0]"], ("knots",)),
       p=("2", INT + ["0", "9"], ("degree",))),
    _t("knots.multiplicities", "knots.multiplicities({K})",
       K=("[0, 0, 1, 2, 2]", ARR1, ("knots",))),
    _t("basis.cox_de_boor", "basis.cox_de_boor({K}, {i}, {p}, {t}, side={side})",
       K=("[0, 0, 0, 1, 2, 2, 2]", ARR1, ("knots",)),
       i=("1", INT + ["9"], ("i",)),
       p=("2", INT + ["0", "2.7"], ("degree",)),
       t=("0.5", SCALAR, ("t",)),
       side=("'right'", ENUM, ("side",))),
    _t("basis.basis_functions", "basis.basis_functions({K}, {p}, {s}, {u})",
       K=("[0, 0, 0, 1, 2, 2, 2]", ARR1, ("knots",)),
       p=("2", INT + ["0"], ("degree",)),
       s=("[2]", ["[-1]", "[9]", "None", "'a'", "[2.5]"], ("span",)),
       u=("[0.5]", ["'abc'", f"[{NAN}]", "None"], ("u",))),
    _t("basis.basis_function_derivatives",
       "basis.basis_function_derivatives({K}, {p}, {s}, {u}, {n})",
       K=("[0, 0, 0, 1, 2, 2, 2]", ARR1, ("knots",)),
       p=("2", INT + ["0"], ("degree",)),
       s=("[2]", ["[-1]", "[9]", "None"], ("span",)),
       u=("[0.5]", ["'abc'", f"[{NAN}]", "None"], ("u",)),
       n=("1", ["-1", "2.5", "None"], ("n",))),
    _t("basis.design_matrix", "basis.design_matrix({K}, {p}, {u}, nu={nu}, side={side})",
       K=("[0, 0, 0, 1, 2, 2, 2]", ARR1 + ["[2, 2, 2, 1, 0, 0, 0]"], ("knots",)),
       p=("2", INT + ["0"], ("degree",)),
       u=("[0.5]", [v for v in ARR1 if "zeros((2, 2))" not in v] + ["[5.0]"], ("u",)),
       nu=("0", ["-1", "2.5", "None"], ("nu",)),
       side=("'right'", ENUM, ("side",))),
    _t("BezierCurve", "BezierCurve({P}, weights={W}, interval={iv})",
       P=(PTS, ARR2 + ["[[0.0, 0.0]]"], ("control_points", "control points")),
       W=("None", ARR1 + ["[1.0, -1.0, 1.0, 1.0]", "[1.0, 1.0]"], ("weights",)),
       iv=("(0.0, 1.0)", ["(1.0, 0.0)", "(0.0,)", "None", "'ab'", f"(0.0, {NAN})",
                          f"(0.0, {INF})"], ("interval",))),
    _t("BezierCurve.subdivide", "z.subdivide({t})", pre=(f"z = BezierCurve({PTS})",),
       t=("0.5", SCALAR + ["0.0", "1.0", "[0.5]", "np.array([0.2, 0.4])"], ("t",))),
    _t("BezierCurve.derivatives", "z.derivatives({t}, {n})", pre=(f"z = BezierCurve({PTS})",),
       t=("0.5", SCALAR + ["5.0"], ("t",)),
       n=("1", ["-1", "2.5", "None"], ("n",))),
    _t("BezierCurve.reparametrized", "z.reparametrized({iv})", pre=(f"z = BezierCurve({PTS})",),
       iv=("(0.0, 2.0)", ["(1.0, 0.0)", "None", "'ab'", f"(0.0, {NAN})"], ("interval",))),
    _t("BezierCurve.from_bspline", "BezierCurve.from_bspline({curve})", pre=(BASES[0],),
       curve=("c", CURVE + ["c.insert_knot(0.5)"], ("curve",))),
    _t("bezier.join", "bezier.join({a}, {b}, {kind}, ratio={r})",
       pre=(f"z = BezierCurve({PTS})", "z2 = BezierCurve([[5.0, 5.0], [6.0, 0.0]])"),
       a=("z", CURVE, ("first", "BezierCurve")),
       b=("z2", CURVE + ["BezierCurve([[0.0], [1.0]])"], ("second", "BezierCurve", "dim")),
       kind=("'G1'", ["'G2'", "None", "3"], ("continuity",)),
       r=("None", ["-1.0", NAN, "'x'", "0.0"], ("ratio",))),
    _t("hermite.blending_functions", "hermite.blending_functions({t}, {t0}, {t1}, n={n})",
       t=("[0.5]", [v for v in ARR1 if "zeros((2, 2))" not in v], ("t",)),
       t0=("0.0", SCALAR + ["2.0"], ("t0",)),
       t1=("1.0", SCALAR + ["-1.0"], ("t1",)), n=("0", ["-1", "2.5", "None"], ("n",))),
    _t("hermite.HermiteSegment", "hermite.HermiteSegment({p0}, [1.0, 1.0], [0.0, 1.0], [1.0, 0.0],"
       " t0={t0}, t1={t1})",
       p0=("[0.0, 0.0]", ARR1 + ["[0.0, 0.0, 0.0]"], ("p0",)), t0=("0.0", SCALAR, ("t0",)),
       t1=("1.0", SCALAR + ["0.0"], ("t1",))),
    _t("hermite_spline", "hermite_spline({X}, {T}, {t})",
       X=("[[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]", ARR2 + ["[[0.0, 0.0]]"], ("points",)),
       T=("[[1.0, 1.0], [1.0, 0.0], [1.0, -1.0]]", ARR2 + ["[[1.0, 1.0]]"], ("tangents",)),
       t=("[0.0, 1.0, 2.0]", ARR1 + ["[0.0, 2.0, 1.0]", "[0.0, 1.0]", "[0.0, 0.0, 1.0]",
                                     "[0.0, 5e-324, 1e-323]"], ("parameters",))),
    _t("cardinal_spline", "cardinal_spline({X}, {c}, parameters={par})",
       X=(PTS, ARR2 + ["[[0.0, 0.0]]", "[[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]"], ("points",)),
       c=("0.0", SCALAR + ["2.0", "-3.0"], ("tension",)),
       par=("None", ["'bogus'", "[0.0, 2.0, 1.0, 3.0]", "[0.0, 1.0]", f"[0.0, 1.0, {NAN}, 3.0]",
                     "[0.0, 5e-324, 1e-323, 1.5e-323]"], ("parameters",))),
    _t("interpolate_cubic", "interpolate_cubic({X}, parameters={par}, end={end})",
       X=(PTS, ARR2 + ["[[0.0, 0.0]]", "[[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]"], ("points",)),
       par=("'chord'", ["'bogus'", "[0.0, 2.0, 1.0, 3.0]", "[0.0, 1.0]", f"[0.0, 1.0, {NAN}, 3.0]",
                        "[0.0, 5e-324, 1e-323, 1.5e-323]"], ("parameters",)),
       end=("'natural'", ["'bogus'", "'clamped'", "None", "('natural',)", "3"],
            ("end", "tangents"))),
    _t("interpolate.point_parameters", "interpolate.point_parameters({X}, {m})",
       X=(PTS, ARR2 + ["[[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]"], ("points",)),
       m=("'chord'", ["'bogus'", "None", "3"], ("method", "parameters"))),
    _t("step.read_step", "step.read_step({path})",
       path=("'/nonexistent/x.step'", ["None", "123", "'/nonexistent/x.step'", "'/'", "b'\\x00'"],
             ("path", "STEP file"))),
    _t("step.write_step", "step.write_step({curves}, {path})", pre=(BASES[0],),
       curves=("[c]", ["'x'", "None", "[None]", "[3]"], ("curves_or_shapes", "curves")),
       path=("'/tmp/splinecad-fuzz-w.step'", ["None", "123", "'/nonexistent-dir/x.step'"],
             ("path",))),
    _t("occ.to_occ", "occ.to_occ({curve})", curve=("c", CURVE, ("curve",)), pre=(BASES[0],)),
    _t("occ.from_occ", "occ.from_occ({g})", g=("None", CURVE, ("curve_or_edge", "curve")),),
    _t("plot.plot_basis", "plot.plot_basis({K}, {p})",
       K=("[0, 0, 0, 1, 2, 2, 2]", ARR1 + ["[2, 2, 2, 1, 0, 0, 0]"], ("knots",)),
       p=("2", INT + ["0"], ("degree",))),
]


def bad_case(rng: Rng) -> Case:
    """One template with exactly one slot replaced by a malformed value."""
    tpl = TEMPLATES[int(rng.integers(len(TEMPLATES)))]
    names = list(tpl.slots)
    bad = names[int(rng.integers(len(names)))]
    valid, bads, argnames = tpl.slots[bad]
    bads = [v for v in bads if v != valid]
    value = bads[int(rng.integers(len(bads)))]
    filled = {k: (value if k == bad else v[0]) for k, v in tpl.slots.items()}
    pre = list(tpl.pre)
    if tpl.uses_curve:
        base = int(tpl.bases[int(rng.integers(len(tpl.bases)))])
        if base == 2 and value in OUT_OF_DOMAIN:
            base = 0
        pre = [BASES[base]] + pre
    expr = tpl.call.format(**filled)
    return Case("bad-args", tpl.function, {}, pre, expr, "error", None,
                {"slot": bad, "value": value}, argnames)
