"""Triangulation of the polygons of Inventor/VRML face sets (tampbt.kautham.inventor).

Random simple polygons on an integer grid, laid into a random plane in 3D, are
triangulated; the triangles are then checked in the polygon's own integer coordinates,
exactly: each one turns as the polygon does, lies inside it, overlaps no other, and
together they have the polygon's area. Convex polygons keep the fan the reader always
made; degenerate faces are dropped with a defect in the converter's warnings.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tampbt.kautham.inventor import (
    read_inventor_text,
    triangulate_polygon,
    triangulate_polygons,
)
from tampbt.kautham.models import convert_urdf
from tampbt.kautham.vrml import read_vrml_text

Point = tuple[int, int]


# ------------------------------------------------------------------ exact 2D oracle

def orient(o: Point, a: Point, b: Point) -> int:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def twice_area(poly: list[Point]) -> int:
    return sum(orient((0, 0), poly[i], poly[(i + 1) % len(poly)]) for i in range(len(poly)))


def on_segment(p: Point, a: Point, b: Point) -> bool:
    return (orient(a, b, p) == 0 and min(a[0], b[0]) <= p[0] <= max(a[0], b[0])
            and min(a[1], b[1]) <= p[1] <= max(a[1], b[1]))


def segments_meet(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether closed segments ab and cd share a point."""
    d1, d2, d3, d4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    return (on_segment(c, a, b) or on_segment(d, a, b) or on_segment(a, c, d)
            or on_segment(b, c, d))


def segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether segments ab and cd cross at a point inside both (not touching)."""
    return (orient(a, b, c) * orient(a, b, d) < 0) and (orient(c, d, a) * orient(c, d, b) < 0)


def is_simple(poly: list[Point]) -> bool:
    """Distinct points; edges that are not neighbours share no point; neighbours only
    their common end (no edge doubling back over the previous one)."""
    n = len(poly)
    if n < 3 or len(set(poly)) != n or twice_area(poly) == 0:
        return False
    edges = [(poly[i], poly[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        a, b = edges[i]
        c = edges[(i + 1) % n][1]
        if orient(a, b, c) == 0 and (on_segment(c, a, b) or on_segment(a, b, c)):
            return False  # doubles back along its own line
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if segments_meet(*edges[i], *edges[j]):
                return False
    return True


def inside(p: tuple[Fraction, Fraction], poly: list[Point]) -> bool:
    """Whether ``p`` (not on the boundary) is inside: crossings of a ray towards +x."""
    x, y = p
    count = 0
    for i in range(len(poly)):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % len(poly)]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * Fraction(x2 - x1, y2 - y1):
            count += 1
    return count % 2 == 1


def separated(t: list[Point], u: list[Point]) -> bool:
    """Whether counterclockwise triangles t and u have disjoint interiors (an edge line of
    one leaves the other wholly on its outer side)."""
    for a, b in ((t, u), (u, t)):
        for k in range(3):
            if all(orient(a[k], a[(k + 1) % 3], q) <= 0 for q in b):
                return True
    return False


def check_tiling(poly: list[Point], tris: list[tuple[int, int, int]]) -> None:
    """The triangles (indices into ``poly``) tile the simple polygon ``poly``."""
    sign = 1 if twice_area(poly) > 0 else -1
    corners = [[poly[i] for i in tri] for tri in tris]
    for tri in corners:
        assert sign * orient(*tri) > 0, (poly, tris)  # winds as the polygon, has area
        centre = (Fraction(sum(p[0] for p in tri), 3), Fraction(sum(p[1] for p in tri), 3))
        assert inside(centre, poly), (poly, tri)
        for k in range(3):
            for i in range(len(poly)):
                assert not segments_cross(tri[k], tri[(k + 1) % 3], poly[i],
                                          poly[(i + 1) % len(poly)]), (poly, tri)
    ccw = [tri if sign > 0 else tri[::-1] for tri in corners]
    for i in range(len(ccw)):
        for j in range(i + 1, len(ccw)):
            assert separated(ccw[i], ccw[j]), (poly, tris[i], tris[j])
    assert sum(abs(orient(*tri)) for tri in corners) == abs(twice_area(poly))


# ------------------------------------------------------------------ random polygons

def untangle(points: list[Point], order: list[int]) -> list[Point]:
    """2-opt: while two edges meet, reverse the stretch between them (a crossing pair is
    replaced by a shorter one); random points become a random simple polygon, mostly."""
    n = len(order)
    for _ in range(200):
        for i in range(n):
            for j in range(i + 2, n):
                if i == 0 and j == n - 1:
                    continue
                a, b = points[order[i]], points[order[i + 1]]
                c, d = points[order[j]], points[order[(j + 1) % n]]
                if segments_meet(a, b, c, d):
                    order[i + 1:j + 1] = order[i + 1:j + 1][::-1]
                    break
            else:
                continue
            break
        else:
            break
    return [points[k] for k in order]


@st.composite
def simple_polygons(draw: st.DrawFn) -> list[Point]:
    """Simple polygons with 3 to 11 corners on a grid: a coarse grid gives many collinear
    points (straight corners, edges in line with distant corners), a fine one few."""
    half = draw(st.sampled_from([2, 4, 50, 1000]))
    coord = st.integers(-half, half)
    points = draw(st.lists(st.tuples(coord, coord), min_size=3, max_size=11, unique=True))
    order = draw(st.permutations(range(len(points))))
    poly = untangle(points, list(order))
    if draw(st.booleans()):  # a straight corner: a point in the middle of an edge
        k = draw(st.integers(0, len(poly) - 1))
        a, b = poly[k], poly[(k + 1) % len(poly)]
        mid = (a[0] + b[0], a[1] + b[1])
        poly = [(2 * x, 2 * y) for x, y in poly]
        poly.insert(k + 1, mid)
    assume(is_simple(poly))
    return poly


@st.composite
def planes(draw: st.DrawFn) -> np.ndarray:
    """A 4x4 map of the grid's (x, y, 0) into a random plane: rotation, scale, shift."""
    unit = st.floats(-1.0, 1.0)
    q = np.array([draw(unit) for _ in range(4)])
    assume(np.linalg.norm(q) > 0.1)
    w, x, y, z = q / np.linalg.norm(q)
    rotation = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    out = np.eye(4)
    out[:3, :3] = rotation * draw(st.sampled_from([0.001, 0.01, 1.0, 40.0]))
    out[:3, 3] = [draw(st.floats(-100.0, 100.0)) for _ in range(3)]
    return out


def lay(poly: list[Point], plane: np.ndarray, shuffle: list[int]) -> tuple[np.ndarray,
                                                                           list[int]]:
    """The polygon's points in 3D, stored in ``shuffle``'s order, and its index list."""
    flat = np.array([[x, y, 0.0, 1.0] for x, y in poly]) @ plane.T
    points = np.zeros((len(poly), 3))
    for k, where in enumerate(shuffle):
        points[where] = flat[k, :3]
    return points, list(shuffle)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(simple_polygons(), planes(), st.data())
def test_random_simple_polygons_are_tiled(poly: list[Point], plane: np.ndarray,
                                          data: st.DataObject) -> None:
    shuffle = data.draw(st.permutations(range(len(poly))))
    points, index = lay(poly, plane, list(shuffle))
    result = triangulate_polygon(points, index)
    assert result.defect is None
    assert triangulate_polygons(points, [index, index[::-1]]) == [
        result, triangulate_polygon(points, index[::-1])]  # the batch decides alike
    back = {where: k for k, where in enumerate(index)}
    check_tiling(poly, [tuple(back[i] for i in tri) for tri in result.triangles])


def convex_hull(points: list[Point]) -> list[Point]:
    """Counterclockwise strictly convex hull (Andrew's monotone chain)."""
    pts = sorted(set(points))
    lower: list[Point] = []
    upper: list[Point] = []
    for chain, seq in ((lower, pts), (upper, pts[::-1])):
        for p in seq:
            while len(chain) >= 2 and orient(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
    return lower[:-1] + upper[:-1]


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.integers(-1000, 1000), st.integers(-1000, 1000)), min_size=3,
                max_size=12, unique=True), planes(), st.integers(0, 11), st.booleans())
def test_convex_polygons_keep_the_fan(points: list[Point], plane: np.ndarray, turn: int,
                                      clockwise: bool) -> None:
    """A strictly convex polygon is fanned from its first point, as the reader did before
    it could triangulate other polygons: the converted models of convex faces are kept."""
    hull = convex_hull(points)
    assume(len(hull) >= 3)
    hull = hull[turn % len(hull):] + hull[:turn % len(hull)]
    if clockwise:
        hull = hull[::-1]
    pts, index = lay(hull, plane, list(range(len(hull))))
    result = triangulate_polygon(pts, index)
    assert result.defect is None
    assert result.triangles == [(0, k, k + 1) for k in range(1, len(hull) - 1)]
    check_tiling(hull, result.triangles)


# ------------------------------------------------------------------ defects

SQUARE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [3, 0, 0]], float)


@pytest.mark.parametrize(("polygon", "triangles", "defect"), [
    ([0, 1, 2, 3, 0], [(0, 1, 2), (0, 2, 3)], None),          # closed by repeating the first
    ([0, 0, 1, 1, 2, 3], [(0, 1, 2), (0, 2, 3)], None),       # repeated indices
    ([0, 1], [], "fewer than 3 distinct points (2)"),
    ([2, 2, 2, 2], [], "fewer than 3 distinct points (1)"),
    ([0, 1, 4], [], "no area (its points are on one line)"),
    ([0, 1, 4, 5], [], "no area (its points are on one line, or its loops cancel)"),
    ([0, 2, 1, 3], [],                                         # a bow tie: its loops cancel
     "no area (its points are on one line, or its loops cancel)"),
])
def test_degenerate_polygons(polygon: list[int], triangles: list[tuple[int, int, int]],
                             defect: str | None) -> None:
    result = triangulate_polygon(SQUARE, polygon)
    assert (result.triangles, result.defect) == (triangles, defect)


def test_crossing_and_non_planar_polygons_are_reported() -> None:
    # a bow tie with unequal loops: edges cross; triangulated, reported
    pts = np.array([[0, 0, 0], [4, 4, 0], [4, 0, 0], [0, 2, 0]], float)
    result = triangulate_polygon(pts, [0, 1, 2, 3])
    assert result.triangles and result.defect is not None and "edges cross" in result.defect
    # a quadrilateral folded along its diagonal: projected onto its best-fit plane
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0.3], [0, 1, 0]], float)
    result = triangulate_polygon(pts, [0, 1, 2, 3])
    assert result.triangles == [(0, 1, 2), (0, 2, 3)]
    assert result.defect is not None and result.defect.startswith("not planar")


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.tuples(*[st.floats(-1e6, 1e6, allow_nan=False)] * 3), min_size=1,
                max_size=8),
       st.lists(st.integers(0, 7), max_size=12))
def test_any_polygon_gives_triangles_or_a_defect(coords: list[tuple[float, float, float]],
                                                 polygon: list[int]) -> None:
    """Whatever the points (repeated, collinear, crossing, far from planar), triangulation
    does not fail: its triangles use the polygon's points, three distinct ones each."""
    points = np.array(coords)
    polygon = [i % len(coords) for i in polygon]
    for result in (triangulate_polygon(points, polygon),
                   triangulate_polygons(points, [polygon])[0]):
        assert result.triangles or result.defect is not None
        for tri in result.triangles:
            assert set(tri) <= set(polygon) and len(set(tri)) == 3


# ------------------------------------------------------------------ through the readers

# An L-shaped floor plate (3 x 3 less a 2 x 2 corner, area 5) as one non-convex face, and
# a degenerate face after it: the fan from point 0 would have covered the missing corner.
L_POINTS = "0 0 0, 3 0 0, 3 1 0, 1 1 0, 1 3 0, 0 3 0, 2 0 0"
L_FACES = "0, 1, 2, 3, 4, 5, -1, 0, 6, 1, -1"


def test_inventor_non_convex_face_and_degenerate_face() -> None:
    parts = read_inventor_text(f"""#Inventor V2.1 ascii
Separator {{
  Coordinate3 {{ point [ {L_POINTS} ] }}
  IndexedFaceSet {{
    coordIndex [ {L_FACES} ]
  }}
}}
""", "t.iv")
    (part,) = parts
    assert math.isclose(part.mesh.area, 5.0)
    assert np.allclose(part.mesh.face_normals, [0, 0, 1])  # the polygon's winding kept
    assert part.defects == ["t.iv:5: IndexedFaceSet coordIndex: face 1 of 2, counting from "
                            "0: no area (its points are on one line); dropped"]


def test_vrml2_non_convex_face_clockwise() -> None:
    parts = read_vrml_text(f"""#VRML V2.0 utf8
Shape {{ geometry IndexedFaceSet {{
  coord Coordinate {{ point [ {L_POINTS} ] }}
  coordIndex [ {L_FACES} ]
  ccw FALSE convex FALSE
}} }}
""", "t.wrl")
    (part,) = parts
    assert math.isclose(part.mesh.area, 5.0)
    assert np.allclose(part.mesh.face_normals, [0, 0, -1])
    assert len(part.defects) == 1 and part.defects[0].startswith("t.wrl:4: ")


def test_converter_reports_dropped_faces(tmp_path: Path) -> None:
    (tmp_path / "m.wrl").write_text(f"""#VRML V1.0 ascii
Separator {{
  Coordinate3 {{ point [ {L_POINTS} ] }}
  IndexedFaceSet {{ coordIndex [ {L_FACES} ] }}
}}
""")
    urdf = tmp_path / "m.urdf"
    urdf.write_text('<robot name="m"><link name="base"><collision><geometry>'
                    '<mesh filename="m.wrl"/></geometry></collision></link></robot>\n')
    model = convert_urdf(urdf, tmp_path / "out")
    assert model.warnings == [f"{tmp_path / 'm.wrl'}:4: IndexedFaceSet coordIndex: face 1 "
                              "of 2, counting from 0: no area (its points are on one line); "
                              "dropped"]


def test_a_model_whose_faces_all_drop_is_one_error() -> None:
    from tampbt.errors import InputError
    with pytest.raises(InputError, match=r"t\.iv:1: the model has no shapes .*its faces were "
                       r"dropped: t\.iv:3: IndexedFaceSet coordIndex: face 0 of 1"):
        read_inventor_text("#Inventor V2.1 ascii\nCoordinate3 { point [ 0 0 0, 1 0 0, "
                           "2 0 0 ] }\nIndexedFaceSet { coordIndex [ 0, 1, 2, -1 ] }\n", "t.iv")
