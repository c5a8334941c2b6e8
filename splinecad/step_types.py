"""The entity types a STEP reference may point at (ISO 10303-41/-42/-43, as AP203, AP214 and
AP242 use them), checked in pure Python before OpenCASCADE sees the file.

OCCT's parser notices a reference of the wrong type (an ``EDGE_CURVE`` whose curve is a
``CARTESIAN_POINT``, a ``LINE`` whose direction is a point) only to log a failure and keep a
null in its place; its transfer then drops the shape silently (a ``VERTEX_POINT`` on a
``DIRECTION`` empties the whole file) or dereferences the null and kills the process (a
``LINE`` or ``VECTOR`` on a point).  :func:`check_types` checks every reference of the
geometry, topology, representation and product-structure entities against the schema:

- each attribute's allowed types (:data:`ATTRIBUTES`: own attributes per entity type, with
  the supertypes of :data:`SUPERTYPES`, so ``curve`` accepts every known curve subtype and
  ``axis2_placement`` both placements);
- ``$`` only where the attribute is OPTIONAL, ``*`` (derived) anywhere;
- a complex entity lists all supertypes of its parts (``(B_SPLINE_CURVE_WITH_KNOTS(...)
  ...)`` without ``CURVE()`` is not an instance of any type).

A reference is reported only when every part of the entity it points at is a type known
here (an entity type outside this table, e.g. a newer AP242 curve, is left to OCCT, whose
failures :func:`splinecad.step_read.read_step` also checks), so a real file is never refused
for a gap in the table.

Examples
--------
>>> from splinecad.step_syntax import scan
>>> m = scan("ISO-10303-21;HEADER;ENDSEC;DATA;#1=CARTESIAN_POINT('',(0.,0.,0.));"
...          "#2=DIRECTION('',(1.,0.,0.));#3=VECTOR('',#2,1.);#4=LINE('',#1,#1);"
...          "ENDSEC;END-ISO-10303-21;")
>>> for p in check_types(m):
...     print(p)
#4 (line 1): reference: LINE: dir is #1, a CARTESIAN_POINT, not a vector
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any

from .step_syntax import DERIVED, Entity, Problem, Ref, StepModel, Typed

__all__ = ["SUPERTYPES", "ATTRIBUTES", "SELECTS", "CLOSED", "TypeProblem", "check_types", "allowed",
           "attributes_of"]

#: Entity type -> its direct supertypes (only the types whose references are checked and
#: those they may point at).
SUPERTYPES: dict[str, tuple[str, ...]] = {
    "REPRESENTATION_ITEM": (), "FOUNDED_ITEM": (),
    "GEOMETRIC_REPRESENTATION_ITEM": ("REPRESENTATION_ITEM",),
    "TOPOLOGICAL_REPRESENTATION_ITEM": ("REPRESENTATION_ITEM",),
    # points, directions, placements
    "POINT": ("GEOMETRIC_REPRESENTATION_ITEM",), "CARTESIAN_POINT": ("POINT",),
    "POINT_ON_CURVE": ("POINT",), "POINT_ON_SURFACE": ("POINT",),
    "DEGENERATE_PCURVE": ("POINT",),
    "DIRECTION": ("GEOMETRIC_REPRESENTATION_ITEM",), "VECTOR": ("GEOMETRIC_REPRESENTATION_ITEM",),
    "PLACEMENT": ("GEOMETRIC_REPRESENTATION_ITEM",), "AXIS1_PLACEMENT": ("PLACEMENT",),
    "AXIS2_PLACEMENT_2D": ("PLACEMENT",), "AXIS2_PLACEMENT_3D": ("PLACEMENT",),
    # curves
    "CURVE": ("GEOMETRIC_REPRESENTATION_ITEM",), "LINE": ("CURVE",), "CONIC": ("CURVE",),
    "CIRCLE": ("CONIC",), "ELLIPSE": ("CONIC",), "HYPERBOLA": ("CONIC",), "PARABOLA": ("CONIC",),
    "BOUNDED_CURVE": ("CURVE",), "B_SPLINE_CURVE": ("BOUNDED_CURVE",),
    "B_SPLINE_CURVE_WITH_KNOTS": ("B_SPLINE_CURVE",), "UNIFORM_CURVE": ("B_SPLINE_CURVE",),
    "QUASI_UNIFORM_CURVE": ("B_SPLINE_CURVE",), "BEZIER_CURVE": ("B_SPLINE_CURVE",),
    "RATIONAL_B_SPLINE_CURVE": ("B_SPLINE_CURVE",), "TRIMMED_CURVE": ("BOUNDED_CURVE",),
    "COMPOSITE_CURVE": ("BOUNDED_CURVE",), "COMPOSITE_CURVE_SEGMENT": ("FOUNDED_ITEM",),
    "COMPOSITE_CURVE_ON_SURFACE": ("COMPOSITE_CURVE",),
    "BOUNDARY_CURVE": ("COMPOSITE_CURVE_ON_SURFACE",),
    "OUTER_BOUNDARY_CURVE": ("BOUNDARY_CURVE",), "POLYLINE": ("BOUNDED_CURVE",),
    "PCURVE": ("CURVE",), "BOUNDED_PCURVE": ("PCURVE", "BOUNDED_CURVE"),
    "SURFACE_CURVE": ("CURVE",), "INTERSECTION_CURVE": ("SURFACE_CURVE",),
    "SEAM_CURVE": ("SURFACE_CURVE",), "BOUNDED_SURFACE_CURVE": ("SURFACE_CURVE", "BOUNDED_CURVE"),
    "OFFSET_CURVE_2D": ("CURVE",), "OFFSET_CURVE_3D": ("CURVE",),
    # surfaces
    "SURFACE": ("GEOMETRIC_REPRESENTATION_ITEM",), "ELEMENTARY_SURFACE": ("SURFACE",),
    "PLANE": ("ELEMENTARY_SURFACE",), "CYLINDRICAL_SURFACE": ("ELEMENTARY_SURFACE",),
    "CONICAL_SURFACE": ("ELEMENTARY_SURFACE",), "SPHERICAL_SURFACE": ("ELEMENTARY_SURFACE",),
    "TOROIDAL_SURFACE": ("ELEMENTARY_SURFACE",),
    "DEGENERATE_TOROIDAL_SURFACE": ("TOROIDAL_SURFACE",),
    "SWEPT_SURFACE": ("SURFACE",), "SURFACE_OF_LINEAR_EXTRUSION": ("SWEPT_SURFACE",),
    "SURFACE_OF_REVOLUTION": ("SWEPT_SURFACE",), "BOUNDED_SURFACE": ("SURFACE",),
    "B_SPLINE_SURFACE": ("BOUNDED_SURFACE",),
    "B_SPLINE_SURFACE_WITH_KNOTS": ("B_SPLINE_SURFACE",), "UNIFORM_SURFACE": ("B_SPLINE_SURFACE",),
    "QUASI_UNIFORM_SURFACE": ("B_SPLINE_SURFACE",), "BEZIER_SURFACE": ("B_SPLINE_SURFACE",),
    "RATIONAL_B_SPLINE_SURFACE": ("B_SPLINE_SURFACE",),
    "RECTANGULAR_TRIMMED_SURFACE": ("BOUNDED_SURFACE",),
    "CURVE_BOUNDED_SURFACE": ("BOUNDED_SURFACE",), "OFFSET_SURFACE": ("SURFACE",),
    # topology
    "VERTEX": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "VERTEX_POINT": ("VERTEX", "GEOMETRIC_REPRESENTATION_ITEM"),
    "EDGE": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "EDGE_CURVE": ("EDGE", "GEOMETRIC_REPRESENTATION_ITEM"), "ORIENTED_EDGE": ("EDGE",),
    "SUBEDGE": ("EDGE",), "PATH": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "LOOP": ("TOPOLOGICAL_REPRESENTATION_ITEM",), "EDGE_LOOP": ("LOOP", "PATH"),
    "VERTEX_LOOP": ("LOOP",), "POLY_LOOP": ("LOOP", "GEOMETRIC_REPRESENTATION_ITEM"),
    "FACE_BOUND": ("TOPOLOGICAL_REPRESENTATION_ITEM",), "FACE_OUTER_BOUND": ("FACE_BOUND",),
    "FACE": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "FACE_SURFACE": ("FACE", "GEOMETRIC_REPRESENTATION_ITEM"), "ADVANCED_FACE": ("FACE_SURFACE",),
    "ORIENTED_FACE": ("FACE",), "CONNECTED_FACE_SET": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "CLOSED_SHELL": ("CONNECTED_FACE_SET",), "OPEN_SHELL": ("CONNECTED_FACE_SET",),
    "ORIENTED_CLOSED_SHELL": ("CLOSED_SHELL",), "ORIENTED_OPEN_SHELL": ("OPEN_SHELL",),
    "CONNECTED_EDGE_SET": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "VERTEX_SHELL": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "WIRE_SHELL": ("TOPOLOGICAL_REPRESENTATION_ITEM",),
    "SOLID_MODEL": ("GEOMETRIC_REPRESENTATION_ITEM",), "MANIFOLD_SOLID_BREP": ("SOLID_MODEL",),
    "BREP_WITH_VOIDS": ("MANIFOLD_SOLID_BREP",), "FACETED_BREP": ("MANIFOLD_SOLID_BREP",),
    "SHELL_BASED_SURFACE_MODEL": ("GEOMETRIC_REPRESENTATION_ITEM",),
    "FACE_BASED_SURFACE_MODEL": ("GEOMETRIC_REPRESENTATION_ITEM",),
    "EDGE_BASED_WIREFRAME_MODEL": ("GEOMETRIC_REPRESENTATION_ITEM",),
    "SHELL_BASED_WIREFRAME_MODEL": ("GEOMETRIC_REPRESENTATION_ITEM",),
    "GEOMETRIC_SET": ("GEOMETRIC_REPRESENTATION_ITEM",),
    "GEOMETRIC_CURVE_SET": ("GEOMETRIC_SET",),
    # representations and their contexts
    "REPRESENTATION": (), "SHAPE_REPRESENTATION": ("REPRESENTATION",),
    "DEFINITIONAL_REPRESENTATION": ("REPRESENTATION",),
    "ADVANCED_BREP_SHAPE_REPRESENTATION": ("SHAPE_REPRESENTATION",),
    "MANIFOLD_SURFACE_SHAPE_REPRESENTATION": ("SHAPE_REPRESENTATION",),
    "GEOMETRICALLY_BOUNDED_WIREFRAME_SHAPE_REPRESENTATION": ("SHAPE_REPRESENTATION",),
    "GEOMETRICALLY_BOUNDED_SURFACE_SHAPE_REPRESENTATION": ("SHAPE_REPRESENTATION",),
    "EDGE_BASED_WIREFRAME_SHAPE_REPRESENTATION": ("SHAPE_REPRESENTATION",),
    "FACETED_BREP_SHAPE_REPRESENTATION": ("SHAPE_REPRESENTATION",),
    "REPRESENTATION_CONTEXT": (),
    "GEOMETRIC_REPRESENTATION_CONTEXT": ("REPRESENTATION_CONTEXT",),
    "PARAMETRIC_REPRESENTATION_CONTEXT": ("REPRESENTATION_CONTEXT",),
    "GLOBAL_UNIT_ASSIGNED_CONTEXT": ("REPRESENTATION_CONTEXT",),
    "GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT": ("REPRESENTATION_CONTEXT",),
    "REPRESENTATION_RELATIONSHIP": (),
    "SHAPE_REPRESENTATION_RELATIONSHIP": ("REPRESENTATION_RELATIONSHIP",),
    "REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION": ("REPRESENTATION_RELATIONSHIP",),
    "ITEM_DEFINED_TRANSFORMATION": (), "MAPPED_ITEM": ("REPRESENTATION_ITEM",),
    "REPRESENTATION_MAP": (),
    # product structure
    "PROPERTY_DEFINITION": (), "PRODUCT_DEFINITION_SHAPE": ("PROPERTY_DEFINITION",),
    "PROPERTY_DEFINITION_REPRESENTATION": (),
    "SHAPE_DEFINITION_REPRESENTATION": ("PROPERTY_DEFINITION_REPRESENTATION",),
    "CONTEXT_DEPENDENT_SHAPE_REPRESENTATION": (),
    "PRODUCT_DEFINITION": (), "PRODUCT_DEFINITION_FORMATION": (),
    "PRODUCT_DEFINITION_FORMATION_WITH_SPECIFIED_SOURCE": ("PRODUCT_DEFINITION_FORMATION",),
    "PRODUCT": (), "APPLICATION_CONTEXT": (), "APPLICATION_CONTEXT_ELEMENT": (),
    "PRODUCT_CONTEXT": ("APPLICATION_CONTEXT_ELEMENT",),
    "PRODUCT_DEFINITION_CONTEXT": ("APPLICATION_CONTEXT_ELEMENT",),
    "PRODUCT_DEFINITION_RELATIONSHIP": (),
    "PRODUCT_DEFINITION_USAGE": ("PRODUCT_DEFINITION_RELATIONSHIP",),
    "ASSEMBLY_COMPONENT_USAGE": ("PRODUCT_DEFINITION_USAGE",),
    "NEXT_ASSEMBLY_USAGE_OCCURRENCE": ("ASSEMBLY_COMPONENT_USAGE",),
}

#: Entity type -> its own attributes (those it adds to its supertypes'), each
#: ``"name"`` (not a reference: not checked here) or ``"name:TYPE"`` with TYPE an entity type
#: or a SELECT of :data:`SELECTS`, prefixed by ``?`` (OPTIONAL), ``*`` (a list of) or ``**``
#: (a list of lists).
ATTRIBUTES: dict[str, tuple[str, ...]] = {
    "REPRESENTATION_ITEM": ("name",),
    "CARTESIAN_POINT": ("coordinates",), "DIRECTION": ("direction_ratios",),
    "POINT_ON_CURVE": ("basis_curve:CURVE", "point_parameter"),
    "POINT_ON_SURFACE": ("basis_surface:SURFACE", "point_parameter_u", "point_parameter_v"),
    "DEGENERATE_PCURVE": ("basis_surface:SURFACE",
                          "reference_to_curve:DEFINITIONAL_REPRESENTATION"),
    "VECTOR": ("orientation:DIRECTION", "magnitude"),
    "PLACEMENT": ("location:CARTESIAN_POINT",), "AXIS1_PLACEMENT": ("axis:?DIRECTION",),
    "AXIS2_PLACEMENT_2D": ("ref_direction:?DIRECTION",),
    "AXIS2_PLACEMENT_3D": ("axis:?DIRECTION", "ref_direction:?DIRECTION"),
    "LINE": ("pnt:CARTESIAN_POINT", "dir:VECTOR"), "CONIC": ("position:axis2_placement",),
    "CIRCLE": ("radius",), "ELLIPSE": ("semi_axis_1", "semi_axis_2"),
    "HYPERBOLA": ("semi_axis", "semi_imag_axis"), "PARABOLA": ("focal_dist",),
    "B_SPLINE_CURVE": ("degree", "control_points_list:*CARTESIAN_POINT", "curve_form",
                       "closed_curve", "self_intersect"),
    "B_SPLINE_CURVE_WITH_KNOTS": ("knot_multiplicities", "knots", "knot_spec"),
    "RATIONAL_B_SPLINE_CURVE": ("weights_data",),
    "TRIMMED_CURVE": ("basis_curve:CURVE", "trim_1:*trimming_select",
                      "trim_2:*trimming_select", "sense_agreement", "master_representation"),
    "COMPOSITE_CURVE": ("segments:*COMPOSITE_CURVE_SEGMENT", "self_intersect"),
    "COMPOSITE_CURVE_SEGMENT": ("transition", "same_sense", "parent_curve:CURVE"),
    "POLYLINE": ("points:*CARTESIAN_POINT",),
    "PCURVE": ("basis_surface:SURFACE", "reference_to_curve:DEFINITIONAL_REPRESENTATION"),
    "SURFACE_CURVE": ("curve_3d:CURVE", "associated_geometry:*pcurve_or_surface",
                      "master_representation"),
    "OFFSET_CURVE_2D": ("basis_curve:CURVE", "distance", "self_intersect"),
    "OFFSET_CURVE_3D": ("basis_curve:CURVE", "distance", "self_intersect",
                        "ref_direction:DIRECTION"),
    "ELEMENTARY_SURFACE": ("position:AXIS2_PLACEMENT_3D",),
    "CYLINDRICAL_SURFACE": ("radius",), "CONICAL_SURFACE": ("radius", "semi_angle"),
    "SPHERICAL_SURFACE": ("radius",), "TOROIDAL_SURFACE": ("major_radius", "minor_radius"),
    "DEGENERATE_TOROIDAL_SURFACE": ("select_outer",),
    "SWEPT_SURFACE": ("swept_curve:CURVE",),
    "SURFACE_OF_LINEAR_EXTRUSION": ("extrusion_axis:VECTOR",),
    "SURFACE_OF_REVOLUTION": ("axis_position:AXIS1_PLACEMENT",),
    "B_SPLINE_SURFACE": ("u_degree", "v_degree", "control_points_list:**CARTESIAN_POINT",
                         "surface_form", "u_closed", "v_closed", "self_intersect"),
    "B_SPLINE_SURFACE_WITH_KNOTS": ("u_multiplicities", "v_multiplicities", "u_knots",
                                    "v_knots", "knot_spec"),
    "RATIONAL_B_SPLINE_SURFACE": ("weights_data",),
    "RECTANGULAR_TRIMMED_SURFACE": ("basis_surface:SURFACE", "u1", "u2", "v1", "v2", "usense",
                                    "vsense"),
    "CURVE_BOUNDED_SURFACE": ("basis_surface:SURFACE", "boundaries:*BOUNDARY_CURVE",
                              "implicit_outer"),
    "OFFSET_SURFACE": ("basis_surface:SURFACE", "distance", "self_intersect"),
    "VERTEX_POINT": ("vertex_geometry:POINT",),
    "EDGE": ("edge_start:VERTEX", "edge_end:VERTEX"),
    "EDGE_CURVE": ("edge_geometry:CURVE", "same_sense"),
    "ORIENTED_EDGE": ("edge_element:EDGE", "orientation"), "SUBEDGE": ("parent_edge:EDGE",),
    "PATH": ("edge_list:*ORIENTED_EDGE",), "VERTEX_LOOP": ("loop_vertex:VERTEX",),
    "POLY_LOOP": ("polygon:*CARTESIAN_POINT",),
    "FACE_BOUND": ("bound:LOOP", "orientation"), "FACE": ("bounds:*FACE_BOUND",),
    "FACE_SURFACE": ("face_geometry:SURFACE", "same_sense"),
    "ORIENTED_FACE": ("face_element:FACE", "orientation"),
    "CONNECTED_FACE_SET": ("cfs_faces:*FACE",),
    "ORIENTED_CLOSED_SHELL": ("closed_shell_element:CLOSED_SHELL", "orientation"),
    "ORIENTED_OPEN_SHELL": ("open_shell_element:OPEN_SHELL", "orientation"),
    "CONNECTED_EDGE_SET": ("ces_edges:*EDGE",),
    "VERTEX_SHELL": ("vertex_shell_extent:VERTEX_LOOP",),
    "WIRE_SHELL": ("wire_shell_extent:*LOOP",),
    "MANIFOLD_SOLID_BREP": ("outer:CLOSED_SHELL",),
    "BREP_WITH_VOIDS": ("voids:*ORIENTED_CLOSED_SHELL",),
    "SHELL_BASED_SURFACE_MODEL": ("sbsm_boundary:*shell",),
    "FACE_BASED_SURFACE_MODEL": ("fbsm_faces:*CONNECTED_FACE_SET",),
    "EDGE_BASED_WIREFRAME_MODEL": ("ebwm_boundary:*CONNECTED_EDGE_SET",),
    "SHELL_BASED_WIREFRAME_MODEL": ("sbwm_boundary:*shell",),
    "GEOMETRIC_SET": ("elements:*geometric_set_select",),
    "REPRESENTATION": ("name", "items:*REPRESENTATION_ITEM",
                       "context_of_items:REPRESENTATION_CONTEXT"),
    "REPRESENTATION_CONTEXT": ("context_identifier", "context_type"),
    "GEOMETRIC_REPRESENTATION_CONTEXT": ("coordinate_space_dimension",),
    "GLOBAL_UNIT_ASSIGNED_CONTEXT": ("units",),
    "GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT": ("uncertainty",),
    "REPRESENTATION_RELATIONSHIP": ("name", "description", "rep_1:REPRESENTATION",
                                    "rep_2:REPRESENTATION"),
    "REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION": ("transformation_operator",),
    "ITEM_DEFINED_TRANSFORMATION": ("name", "description",
                                    "transform_item_1:REPRESENTATION_ITEM",
                                    "transform_item_2:REPRESENTATION_ITEM"),
    "MAPPED_ITEM": ("mapping_source:REPRESENTATION_MAP",
                    "mapping_target:REPRESENTATION_ITEM"),
    "REPRESENTATION_MAP": ("mapping_origin:REPRESENTATION_ITEM",
                           "mapped_representation:REPRESENTATION"),
    "PROPERTY_DEFINITION": ("name", "description", "definition"),
    "PROPERTY_DEFINITION_REPRESENTATION": ("definition", "used_representation:REPRESENTATION"),
    "CONTEXT_DEPENDENT_SHAPE_REPRESENTATION": (
        "representation_relation:SHAPE_REPRESENTATION_RELATIONSHIP",
        "represented_product_relation:PRODUCT_DEFINITION_SHAPE"),
    "PRODUCT_DEFINITION": ("id", "description", "formation:PRODUCT_DEFINITION_FORMATION",
                           "frame_of_reference:PRODUCT_DEFINITION_CONTEXT"),
    "PRODUCT_DEFINITION_FORMATION": ("id", "description", "of_product:PRODUCT"),
    "PRODUCT_DEFINITION_FORMATION_WITH_SPECIFIED_SOURCE": ("make_or_buy",),
    "PRODUCT": ("id", "name", "description", "frame_of_reference:*PRODUCT_CONTEXT"),
    "APPLICATION_CONTEXT": ("application",),
    "APPLICATION_CONTEXT_ELEMENT": ("name", "frame_of_reference:APPLICATION_CONTEXT"),
    "PRODUCT_CONTEXT": ("discipline_type",), "PRODUCT_DEFINITION_CONTEXT": ("life_cycle_stage",),
    "PRODUCT_DEFINITION_RELATIONSHIP": ("id", "name", "description",
                                        "relating_product_definition:PRODUCT_DEFINITION",
                                        "related_product_definition:PRODUCT_DEFINITION"),
    "ASSEMBLY_COMPONENT_USAGE": ("reference_designator",),
}

#: SELECT types: name -> the entity types it allows (a typed value such as
#: ``PARAMETER_VALUE(0.)`` is accepted wherever a SELECT is).
SELECTS: dict[str, tuple[str, ...]] = {
    "axis2_placement": ("AXIS2_PLACEMENT_2D", "AXIS2_PLACEMENT_3D"),
    "pcurve_or_surface": ("PCURVE", "SURFACE"),
    "trimming_select": ("CARTESIAN_POINT",),
    "shell": ("VERTEX_SHELL", "WIRE_SHELL", "OPEN_SHELL", "CLOSED_SHELL"),
    "geometric_set_select": ("POINT", "CURVE", "SURFACE"),
}


#: Attribute types whose every subtype is in :data:`SUPERTYPES` (AP203/AP214/AP242 add none):
#: a reference of such a type to an entity of a type this table does not know (a
#: presentation layer where a direction belongs) is wrong too.  Open ones (``CURVE``,
#: ``SURFACE``, ``REPRESENTATION_ITEM``, ...) leave unknown types to OCCT's parser.
CLOSED = frozenset({"CARTESIAN_POINT", "DIRECTION", "VECTOR", "AXIS1_PLACEMENT",
                    "AXIS2_PLACEMENT_3D", "axis2_placement", "VERTEX", "EDGE", "ORIENTED_EDGE",
                    "LOOP", "FACE_BOUND", "COMPOSITE_CURVE_SEGMENT", "CLOSED_SHELL"})


@cache
def _ancestors(name: str) -> frozenset[str]:
    out = {name}
    for s in SUPERTYPES.get(name, ()):
        out |= _ancestors(s)
    return frozenset(out)


@cache
def allowed(kind: str) -> frozenset[str]:
    """The known entity types an attribute of type ``kind`` (entity or SELECT) accepts."""
    roots = SELECTS.get(kind, (kind,))
    return frozenset(t for t in SUPERTYPES if _ancestors(t) & set(roots))


@cache
def attributes_of(name: str) -> tuple[str, ...]:
    """All attributes of a simple instance of ``name``: the supertypes' first (depth first,
    in the order the schema lists them, each once), then its own."""
    seen: set[str] = set()
    out: list[str] = []

    def visit(t: str) -> None:
        if t in seen:
            return
        seen.add(t)
        for s in SUPERTYPES.get(t, ()):
            visit(s)
        out.extend(ATTRIBUTES.get(t, ()))

    visit(name)
    return tuple(out)


@dataclass(frozen=True)
class TypeProblem(Problem):
    """A reference of the wrong type (or a missing one, or a complex entity that is not an
    instance): ``part`` the entity type holding the attribute, ``index`` its position in that
    part's parameters, ``item`` the list position (None for a single reference),
    ``expected`` the type the schema asks for (None: the entity itself is incomplete)."""

    part: str = ""
    index: int = -1
    item: int | None = None
    expected: str | None = None
    optional: bool = False


def _kind_label(kind: str) -> str:
    return kind.lower()


def check_types(model: StepModel, skip: frozenset[int] | set[int] = frozenset()
                ) -> list[TypeProblem]:
    """Check the references of every entity of a known type (except the ids in ``skip``);
    the problems are also added to ``model.problems``."""
    out: list[TypeProblem] = []
    ents = model.entities
    for e in ents.values():
        if e.id in skip:
            continue
        if e.complex:
            missing = _missing_parts(e)
            if missing:
                out.append(_problem(model, e, "", -1, None, None,
                                    f"complex entity ({' '.join(e.types)}) lacks the"
                                    f" part{'s' if len(missing) > 1 else ''}"
                                    f" {', '.join(missing)} its other parts need"))
                continue
            for part, vals in e.parts.items():
                _check_part(model, e, part, vals, _checks(part, False), out)
        else:
            (part, vals), = e.parts.items()
            checks = _checks(part, True)
            if checks:
                _check_part(model, e, part, vals, checks, out)
    _check_pcurves(model, skip, out)
    model.problems.extend(out)
    return out


def _check_pcurves(model: StepModel, skip: frozenset[int] | set[int],
                   out: list[TypeProblem]) -> None:
    """ISO 10303-42 ``pcurve`` WR1: its ``reference_to_curve`` holds exactly one item, a
    curve (OCCT reads that item as the 2-D curve and crashes on anything else)."""
    done: set[int] = set()
    for kind in ("PCURVE", "DEGENERATE_PCURVE"):
        for pc in model.of_type(kind):
            vals = pc.parts[kind]
            at = 1 if pc.complex else 2
            ref = vals[at] if len(vals) > at else None
            rep = model.entities.get(int(ref)) if isinstance(ref, Ref) else None
            if rep is None or rep.id in skip or rep.id in done:
                continue
            part = next((t for t in ("REPRESENTATION", "DEFINITIONAL_REPRESENTATION")
                         if t in rep.parts and len(rep.parts[t]) == 3), None)
            if part is None:
                continue
            items = rep.parts[part][1]
            if not isinstance(items, list):
                continue  # reported by the attribute check
            done.add(rep.id)
            label = rep.types[0] if not rep.complex else part
            if len(items) != 1:
                out.append(_problem(model, rep, "", -1, None, None,
                                    f"{label}: holds {len(items)} items; the representation"
                                    f" of {kind} #{pc.id} must hold exactly one curve"))
                continue
            why = _check_value(model, items[0], "CURVE", False)
            if why:
                out.append(_problem(model, rep, part, 1, 0, "CURVE",
                                    f"{label}: items[0] {why} (the representation of"
                                    f" {kind} #{pc.id} must hold one curve)"))


def _missing_parts(e: Entity) -> list[str]:
    have = set(e.parts)
    need: set[str] = set()
    for p in have:
        if p in SUPERTYPES:
            need |= _ancestors(p)
    return sorted(need - have)


def _problem(model: StepModel, e: Entity, part: str, index: int, item: int | None,
             expected: str | None, reason: str, optional: bool = False) -> TypeProblem:
    return TypeProblem(e.id, "reference", reason, model.line_of(e.start), part, index, item,
                       expected, optional)


_Check = tuple[int, int, str, str, bool, int]  # index, count, name, kind, optional, depth


@cache
def _checks(name: str, simple: bool) -> tuple[_Check, ...]:
    """The reference attributes of ``name`` to check, with the parameter count they need
    (all attributes of a simple instance, or the part's own in a complex one)."""
    specs = attributes_of(name) if simple else ATTRIBUTES.get(name, ())
    if name not in SUPERTYPES:
        return ()
    out = []
    for index, spec in enumerate(specs):
        attr, _, kind = spec.partition(":")
        if not kind:
            continue
        optional = kind.startswith("?")
        kind = kind.lstrip("?")
        depth = len(kind) - len(kind.lstrip("*"))
        out.append((index, len(specs), attr, kind.lstrip("*"), optional, depth))
    return tuple(out)


def _check_part(model: StepModel, e: Entity, part: str, vals: list[Any],
                checks: tuple[_Check, ...], out: list[TypeProblem]) -> None:
    if not checks or len(vals) != checks[0][1]:
        return  # nothing to check, or a parameter count OCCT's parser reports itself
    label = e.types[0] if not e.complex else part
    for index, _, name, kind, optional, depth in checks:
        v = vals[index]
        if v is DERIVED:
            continue
        if depth == 0:
            why = _check_value(model, v, kind, optional)
            if why:
                out.append(_problem(model, e, part, index, None, kind,
                                    f"{label}: {name} {why}", optional))
            continue
        if v is None and optional:
            continue
        items = _flatten(v, depth)
        if items is None:
            out.append(_problem(model, e, part, index, None, kind,
                                f"{label}: {name} is {_show(v)}, not a list of"
                                f" {_kind_label(kind)} references"))
            continue
        for k, item in enumerate(items):
            why = _check_value(model, item, kind, False)
            if why:
                out.append(_problem(model, e, part, index, k, kind,
                                    f"{label}: {name}[{k}] {why}"))


def _flatten(v: Any, depth: int) -> list[Any] | None:
    if not isinstance(v, list):
        return None
    if depth == 1:
        return v
    out: list[Any] = []
    for row in v:
        sub = _flatten(row, depth - 1)
        if sub is None:
            return None
        out.extend(sub)
    return out


def _show(v: Any) -> str:
    if v is None:
        return "$"
    if isinstance(v, Ref):
        return f"#{int(v)}"
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _check_value(model: StepModel, v: Any, kind: str, optional: bool) -> str | None:
    """Why ``v`` is not a reference to a ``kind`` (None when it is, or cannot be judged)."""
    if v is DERIVED or (v is None and optional):
        return None
    if isinstance(v, Typed) and kind in SELECTS:
        return None
    if not isinstance(v, Ref):
        return f"is {_show(v)}, not a reference to {_article(kind)}"
    target = model.entities.get(int(v))
    if target is None:
        return None  # undefined or malformed: reported by the scan
    parts = target.types
    if any(p in allowed(kind) for p in parts):
        return None
    if not all(p in SUPERTYPES for p in parts) and kind not in CLOSED:
        return None  # a type this table does not know: left to OCCT's parser
    what = parts[0] if len(parts) == 1 else "(" + " ".join(parts) + ")"
    return f"is #{target.id}, {_article(what, upper=True)}, not {_article(kind)}"


def _article(kind: str, upper: bool = False) -> str:
    word = kind if upper else _kind_label(kind)
    return ("an " if word[:1].lower() in "aeiou(" else "a ") + word
