"""The records that flow between stages: Camera, Scene, Patches, FormFactors, Solution
(frozen, arrays read-only).

Shapes follow trimesh's docstring style: ``vertices : (v, 3) float``.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from . import files, geometry
from .errors import (FileError, FormFactorError, MaterialError, MeshError, ProsimError,
                     SceneError)
from .materials import Material
from .polygons import fill


def _frozen(array, dtype) -> np.ndarray:
    """A read-only array of ``dtype``: a copy, so that callers keep their arrays writable;
    except an array already read-only that owns its memory (a method's fresh n x n matrix,
    frozen by it), which nothing can write through, so no second n x n is allocated."""
    if isinstance(array, np.ndarray) and array.dtype == dtype and array.base is None \
            and not array.flags.writeable:
        return array
    out = np.array(array, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: where it is, where it looks, which way is up, vertical field of view."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov: float = 50.0

    def __post_init__(self):
        for name in ("eye", "target", "up"):
            try:
                value = np.asarray(getattr(self, name), dtype=float)
            except (TypeError, ValueError):
                value = np.full(0, np.nan)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise SceneError(f"camera {name} must be three finite numbers, got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(v) for v in value))
        view = np.subtract(self.target, self.eye)
        if np.linalg.norm(view) <= 1e-12 * max(1.0, np.abs(self.eye).max()):
            raise SceneError(f"camera eye and target are the same point {self.eye}; move the eye back")
        up = np.asarray(self.up)
        if np.linalg.norm(up) == 0:
            raise SceneError("camera up is (0, 0, 0); give the direction that is up in the "
                             "picture, e.g. (0, 0, 1)")
        if np.linalg.norm(np.cross(view / np.linalg.norm(view), up / np.linalg.norm(up))) < 1e-6:
            raise SceneError(f"camera up {self.up} is along the view (from {self.eye} to "
                             f"{self.target}), so the picture has no up; give an up across "
                             "the view, e.g. (0, 0, 1) for a level view")
        if isinstance(self.fov, bool) or not isinstance(self.fov, (int, float, np.number)) \
                or not 1.0 <= float(self.fov) <= 170.0:
            raise SceneError(f"camera fov is {self.fov!r} degrees; use a value in [1, 170]")

    def frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The unit vectors (3,) along which the camera looks, to its right and up in its
        picture (the given ``up`` made square to the view)."""
        forward = np.subtract(self.target, self.eye)
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, self.up)
        right /= np.linalg.norm(right)
        return forward, right, np.cross(right, forward)


@dataclass(frozen=True)
class Scene:
    """A closed environment as a triangulated surface, every triangle tagged.

    The surface bounds the air: normals point into the air (inward on the enclosure,
    outward on the objects in it). Planar B-rep faces are triangulated exactly; curved ones
    are faceted to ``tolerance``.

    Attributes
    ----------
    name : str
    vertices : (v, 3) float
    triangles : (t, 3) int
        Counter-clockwise seen from the air side.
    triangle_material : (t,) int
        Index into ``materials``.
    triangle_face : (t,) int
        Source B-rep face id, index into ``face_solid``.
    face_solid : (f,) int
        For every B-rep face, the index of the named solid (``solid_names``) it belongs to.
    solid_names : tuple of str
        Names of the primitive solids, in the order their faces were numbered.
    materials : tuple of Material
    camera : Camera
    tolerance : float
        Chordal tolerance the curved surfaces were faceted to (scene units).
    source : str
        Where the scene came from (script path, TOML path or 'procedural').
    parameters : mapping
        The parameters the scene was built with.
    triangle_sheet : (t,) bool
        Triangles of thin two-sided sheets (:class:`prosim.scene.Sheet`): they lie in the air,
        are not part of its closed boundary, and each becomes two patches (one per side).
    """

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    triangle_material: np.ndarray
    triangle_face: np.ndarray
    face_solid: np.ndarray
    solid_names: tuple[str, ...]
    materials: tuple[Material, ...]
    camera: Camera
    tolerance: float
    source: str = "procedural"
    parameters: Mapping = field(default_factory=dict)
    triangle_sheet: np.ndarray | None = None

    def __post_init__(self):
        if self.triangle_sheet is None:
            object.__setattr__(self, "triangle_sheet", np.zeros(len(self.triangles), bool))
        object.__setattr__(self, "triangle_sheet", _frozen(self.triangle_sheet, bool))
        for name, dtype in (("vertices", float), ("triangles", np.int64),
                            ("triangle_material", np.int64), ("triangle_face", np.int64),
                            ("face_solid", np.int64)):
            object.__setattr__(self, name, _frozen(getattr(self, name), dtype))
        object.__setattr__(self, "materials", tuple(self.materials))
        object.__setattr__(self, "solid_names", tuple(self.solid_names))

    @property
    def triangle_areas(self) -> np.ndarray:
        """(t,) float: area of every triangle."""
        v = self.vertices[self.triangles]
        return 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) float: axis-aligned bounding box."""
        return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    def material_index(self, name: str) -> int:
        for i, m in enumerate(self.materials):
            if m.name == name:
                return i
        raise SceneError(f"scene {self.name!r} has no material {name!r}; it has "
                         f"{', '.join(m.name for m in self.materials)}")


def _triangles(polygons) -> np.ndarray | None:
    """(n, 3, 3) float where every polygon is a good triangle (finite, of some area), else
    None: from_polygons then checks them one by one and names the bad one. A mesh of 10^4
    triangles is checked in milliseconds this way, where one by one takes a second."""
    if not all(len(p) == 3 for p in polygons):
        return None
    try:
        stacked = np.asarray(polygons, dtype=float)
    except (ValueError, TypeError):
        return None
    if stacked.shape != (len(polygons), 3, 3) or not np.all(np.isfinite(stacked)):
        return None
    area = np.linalg.norm(np.cross(stacked[:, 1] - stacked[:, 0], stacked[:, 2] - stacked[:, 0]),
                          axis=1)
    return stacked if np.all(area > 0) else None


@dataclass(frozen=True)
class Patches:
    """Planar patches (triangles and quads) covering a closed environment.

    Attributes
    ----------
    vertices : (v, 3) float
        Shared by neighbouring patches.
    corners : (n, 4) int
        Vertex indices, counter-clockwise seen from the side ``normals`` point to;
        the 4th is -1 for a triangle.
    normals : (n, 3) float
        Unit normals (into the air).
    areas : (n,) float
    centroids : (n, 3) float
        Area centroids.
    material : (n,) int
        Index into ``materials``.
    source_face : (n,) int
        B-rep face of the scene the patch lies on (-1 when built from plain polygons).
    region : (n,) int
        Planar region (coplanar, connected, one material) the patch belongs to; from
        :meth:`from_polygons`, the polygon it came from.
    materials : tuple of Material
    name : str
        Name of the scene the patches were made from.
    twin : (n,) int
        For a side of a thin two-sided sheet, the patch on its other side (same polygon,
        opposite normal); -1 for every other patch. Light arriving at one side is partly
        transmitted out of its twin.
    camera : Camera or None
        The scene's default view (renders use it when given no camera).
    """

    vertices: np.ndarray
    corners: np.ndarray
    normals: np.ndarray
    areas: np.ndarray
    centroids: np.ndarray
    material: np.ndarray
    source_face: np.ndarray
    region: np.ndarray
    materials: tuple[Material, ...]
    name: str = "patches"
    twin: np.ndarray | None = None
    camera: "Camera | None" = None

    def __post_init__(self):
        if self.twin is None:
            object.__setattr__(self, "twin", np.full(len(self.corners), -1))
        for name, dtype in (("vertices", float), ("corners", np.int64), ("normals", float),
                            ("areas", float), ("centroids", float), ("material", np.int64),
                            ("source_face", np.int64), ("region", np.int64), ("twin", np.int64)):
            object.__setattr__(self, name, _frozen(getattr(self, name), dtype))
        object.__setattr__(self, "materials", tuple(self.materials))
        if len(self.material) != len(self.corners) or (len(self.material) and (
                self.material.min() < 0 or self.material.max() >= len(self.materials))):
            raise MeshError(f"patches: material must give each of the {len(self.corners)} "
                            f"patches an index into its {len(self.materials)} materials")
        sides = np.flatnonzero(self.twin >= 0)
        if len(self.twin) != len(self.corners) or (len(sides) and (
                self.twin.max() >= len(self.corners) or np.any(self.twin[self.twin[sides]] != sides)
                or np.any(self.twin[sides] == sides))):
            raise MeshError("patches: twin must pair each side of a sheet with another patch "
                            "whose twin it is (-1 for patches that are not sheet sides)")

    # ---- construction -------------------------------------------------------------
    @classmethod
    def from_corners(cls, vertices, corners, material, materials, source_face=None,
                     region=None, name="patches", twin=None) -> "Patches":
        """Build patches from shared vertices and corner indices, deriving the geometry.

        Parameters
        ----------
        vertices : (v, 3) float
        corners : (n, 4) int, -1 in the last column for triangles
        material : (n,) int
        materials : sequence of Material
        source_face, region, twin : (n,) int, optional
        """
        vertices = np.asarray(vertices, dtype=float)
        corners = np.asarray(corners, dtype=np.int64)
        n = len(corners)
        normals, areas, centroids = geometry.polygon_geometry(vertices, corners)
        bad = np.flatnonzero(areas <= 1e-14 * max(1.0, np.ptp(vertices, axis=0).max()) ** 2)
        if bad.size:
            i = int(bad[0])
            raise MeshError(f"patch {i} has zero area (corners {vertices[corners[i][corners[i] >= 0]].tolist()}); "
                            "remove degenerate polygons")
        return cls(vertices=vertices, corners=corners, normals=normals, areas=areas,
                   centroids=centroids, material=np.asarray(material),
                   source_face=np.full(n, -1) if source_face is None else source_face,
                   region=np.arange(n) if region is None else region,
                   materials=tuple(materials), name=name, twin=twin)

    @classmethod
    def from_polygons(cls, polygons: Sequence, materials, name="polygons",
                      planarity_tolerance: float = 1e-9) -> "Patches":
        """A patch per planar polygon; vertices at the same place are shared.

        Triangles and convex quads are a patch each. Any other planar polygon (more corners,
        or a non-convex quad) is split into triangles by a constrained Delaunay
        triangulation of its own corners (:func:`prosim.polygons.fill`); ``region`` gives
        each patch the index of the polygon it came from, so that what was one polygon can
        be summed back (:func:`prosim.formfactors.view_factor` does).

        Parameters
        ----------
        polygons : sequence of (k, 3) float, k >= 3
            Counter-clockwise seen from the side the normal points to (the right-hand
            rule); convex or not, but planar and not crossing itself.
        materials : Material or sequence of Material (one per polygon)
        planarity_tolerance : float
            Largest distance of a corner from the polygon's plane, relative to its size.
        """
        if isinstance(materials, Material):
            materials = [materials] * len(polygons)
        materials = list(materials)
        if len(materials) != len(polygons):
            raise MeshError(f"from_polygons got {len(polygons)} polygons but {len(materials)} "
                            "materials; give one material per polygon, or a single one for all")
        if not polygons:
            raise MeshError("from_polygons got no polygons")
        unique: list[Material] = []
        material_index = []
        for m in materials:
            if not isinstance(m, Material):
                raise MeshError(f"from_polygons: {m!r} is not a prosim.Material")
            if m not in unique:
                unique.append(m)
            material_index.append(unique.index(m))
        points, corners, region = [], [], []
        start = 0
        triangles = _triangles(polygons)
        if triangles is not None:            # a mesh's triangles: checked as one array
            points = [triangles.reshape(-1, 3)]
            corners = np.c_[np.arange(3 * len(triangles)).reshape(-1, 3),
                            np.full(len(triangles), -1)].tolist()
            region = list(range(len(triangles)))
            polygons = ()
        for i, polygon in enumerate(polygons):
            p = geometry.check_polygon(i, polygon, planarity_tolerance)
            if len(p) == 3 or (len(p) == 4 and geometry.is_convex(p)):
                pieces = [np.arange(len(p))]
            else:
                try:
                    pieces = list(fill([geometry.plane_coordinates(p)]))
                except ValueError:
                    raise MeshError(f"polygon {i} ({len(p)} corners) crosses itself; give "
                                    "its corners in order around its outline") from None
            points.append(p)
            for piece in pieces:
                corners.append([start + k for k in piece] + [-1] * (4 - len(piece)))
                region.append(i)
            start += len(p)
        allpoints = np.concatenate(points)
        vertices, inverse = geometry.merge_close_points(allpoints)
        corners = np.array(corners)
        corners = np.where(corners >= 0, inverse[np.maximum(corners, 0)], -1)
        return cls.from_corners(vertices, corners, np.asarray(material_index)[region], unique,
                                region=np.array(region), name=name)

    def with_materials(self, replacements: Mapping[str, Material]) -> "Patches":
        """The same patches with some materials replaced, by name: a new colour needs no new
        mesh and no new form factors (they depend on the geometry only).

        ``replacements``: material name -> Material, e.g. ``{"accent": Material("accent",
        reflectance=0.7)}``."""
        names = [m.name for m in self.materials]
        unknown = [name for name in replacements if name not in names]
        if unknown:
            raise MaterialError(f"patches {self.name!r} have no material {unknown[0]!r}; "
                                f"theirs are {', '.join(map(repr, names))}")
        for name, material in replacements.items():
            if not isinstance(material, Material):
                raise MaterialError(f"the replacement for {name!r} is {material!r}; give a "
                                    "prosim.Material")
        materials = tuple(replacements.get(m.name, m) for m in self.materials)
        return dataclasses.replace(self, materials=materials)

    # ---- derived quantities ----------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.corners)

    def __len__(self) -> int:
        return len(self.corners)

    @property
    def is_quad(self) -> np.ndarray:
        """(n,) bool"""
        return self.corners[:, 3] >= 0

    def _per_patch(self, attribute: str) -> np.ndarray:
        table = np.array([getattr(m, attribute) for m in self.materials], dtype=float)
        return table[self.material]

    @property
    def reflectance(self) -> np.ndarray:
        """(n, 3) float"""
        return self._per_patch("reflectance")

    @property
    def emission(self) -> np.ndarray:
        """(n, 3) float"""
        return self._per_patch("emission")

    @property
    def transmittance(self) -> np.ndarray:
        """(n, 3) float"""
        return self._per_patch("transmittance")

    def edges(self) -> np.ndarray:
        """(e, 2) int: every directed patch edge (a, b), in patch order."""
        return geometry.polygon_edges(self.corners)

    def vertex_patches(self) -> tuple[np.ndarray, np.ndarray]:
        """Vertex-to-patch adjacency in CSR form.

        Returns
        -------
        offsets : (v + 1,) int
        patches : (offsets[-1],) int
            ``patches[offsets[k]:offsets[k + 1]]`` are the patches that use vertex k.
        """
        return geometry.vertex_polygons(self.corners, len(self.vertices))

    def open_edges(self) -> np.ndarray:
        """(k, 2) int: edges not matched by exactly one opposite edge of another patch.

        Sides of sheets (``twin >= 0``) are left out: a sheet is closed by its other side."""
        return geometry.open_edges(self.corners, include=self.twin < 0)

    def check_closed(self) -> None:
        """Raise MeshError naming where the patch mesh is open (or has a non-manifold edge)."""
        bad = self.open_edges()
        if len(bad):
            a, b = self.vertices[bad[0, 0]], self.vertices[bad[0, 1]]
            raise MeshError(
                f"{self.name}: the environment is not closed: {len(bad)} patch edges are not shared "
                f"by exactly two patches, e.g. the edge from {np.round(a, 6).tolist()} to "
                f"{np.round(b, 6).tolist()}; close the enclosure or remove the open surface")

    @property
    def is_closed(self) -> bool:
        return len(self.open_edges()) == 0

    def quality(self) -> dict:
        """Mesh quality: min triangle angle (degrees), max quad aspect ratio, counts
        (:func:`prosim.geometry.mesh_quality`)."""
        return geometry.mesh_quality(self.vertices, self.corners)

    def polygons(self, index=None) -> np.ndarray:
        """(n, 4, 3) float corner positions; a triangle repeats its third corner.

        ``index`` picks some patches (any numpy index); the default is all of them.
        """
        corners = self.corners if index is None else self.corners[index]
        filled = np.where(corners >= 0, corners, corners[..., 2:3])
        return self.vertices[filled]

    # ---- conversions --------------------------------------------------------------
    def triangulated(self) -> tuple[np.ndarray, np.ndarray]:
        """(t, 3) int triangles (quads split along 0-2) and (t,) int patch index of each."""
        return geometry.split_quads(self.corners)

    def to_trimesh(self):
        """A trimesh.Trimesh (quads split in two); ``metadata['patch']`` maps faces to patches."""
        import trimesh
        triangles, patch = self.triangulated()
        mesh = trimesh.Trimesh(self.vertices, triangles, process=False)
        mesh.metadata["patch"] = patch
        return mesh

    def to_pyvista(self):
        """A pyvista.PolyData with quads kept; cell data: material, region, area."""
        try:
            import pyvista as pv
        except ImportError as exc:  # soft edge: rendering is an extra
            raise ImportError("Patches.to_pyvista needs pyvista: pip install pyvista") from exc
        sizes = np.where(self.is_quad, 4, 3)
        cells = np.concatenate([np.concatenate([[s], row[:s]]) for s, row in zip(sizes, self.corners)])
        mesh = pv.PolyData(np.asarray(self.vertices), faces=cells.astype(np.int64))
        mesh.cell_data["material"] = np.asarray(self.material)
        mesh.cell_data["region"] = np.asarray(self.region)
        mesh.cell_data["area"] = np.asarray(self.areas)
        return mesh


@dataclass(frozen=True)
class FormFactors:
    """The form-factor matrix of a set of patches, with how it was computed and what it cost.

    Attributes
    ----------
    matrix : (n, n) float
        ``matrix[i, j]`` = F_ij, the fraction of the power leaving patch i (diffusely, from its
        front) that arrives at patch j.
    areas : (n,) float
        Patch areas (for reciprocity checks).
    method : str
        Registry name of the method.
    parameters : mapping
        The method's parameters (knobs), defaults included.
    cost : mapping
        ``seconds`` and method-specific counts (``pairs``, ``rays``, ``cells``), ``bytes``.
    repairs : tuple of str
        Explicit repairs applied after computing (none unless asked for).
    back : (n, n) float or None
        Transmission form factors T_ij (Rushmeier & Torrance 1987): from the back of patch i
        (where light comes through it) to j; rows of patches that transmit nothing are 0.
        Equation (4) of the original paper: B_i = E_i + sum_j (rho_i F_ij + tau_i T_ij) B_j.
    """

    matrix: np.ndarray
    areas: np.ndarray
    method: str
    parameters: Mapping = field(default_factory=dict)
    cost: Mapping = field(default_factory=dict)
    repairs: tuple[str, ...] = ()
    back: np.ndarray | None = None

    def __post_init__(self):
        object.__setattr__(self, "matrix", _frozen(self.matrix, float))
        if self.back is not None:
            object.__setattr__(self, "back", _frozen(self.back, float))
            if self.back.shape != self.matrix.shape:
                raise FormFactorError(f"back factors have shape {self.back.shape}, the matrix "
                                      f"{self.matrix.shape}; give T of the same patches as F")
        object.__setattr__(self, "areas", _frozen(self.areas, float))
        object.__setattr__(self, "parameters", dict(self.parameters))
        object.__setattr__(self, "cost", dict(self.cost))
        n = len(self.areas)
        if self.matrix.shape != (n, n):
            raise FormFactorError(f"form-factor matrix has shape {self.matrix.shape}, but there "
                                  f"are {n} areas; give an (n, n) matrix of the n patches "
                                  f"whose areas these are, here {(n, n)}")

    @property
    def n(self) -> int:
        return len(self.areas)

    def row_sums(self) -> np.ndarray:
        """(n,) float: sum_j F_ij; 1 in a closed environment."""
        return self.matrix.sum(axis=1)

    def reciprocity_error(self) -> float:
        """max |A_i F_ij - A_j F_ji| / max A_i F_ij (0 for a perfectly reciprocal matrix)."""
        exchange = self.areas[:, None] * self.matrix
        return float(np.abs(exchange - exchange.T).max() / max(exchange.max(), 1e-300))

    def self_factors(self) -> np.ndarray:
        """(n,) float: F_ii, zero for planar patches."""
        return np.diag(self.matrix).copy()

    def with_rows_normalised(self) -> "FormFactors":
        """A repaired copy whose rows sum to 1 (an explicit, recorded step)."""
        sums = self.row_sums()
        matrix = self.matrix / np.where(sums > 0, sums, 1.0)[:, None]
        return FormFactors(matrix, self.areas, self.method, self.parameters, self.cost,
                           self.repairs + ("rows normalised",), self.back)

    def with_reciprocity(self) -> "FormFactors":
        """A repaired copy with A_i F_ij = A_j F_ji (the average of the two estimates)."""
        exchange = self.areas[:, None] * self.matrix
        exchange = (exchange + exchange.T) / 2
        return FormFactors(exchange / self.areas[:, None], self.areas, self.method,
                           self.parameters, self.cost, self.repairs + ("reciprocity enforced",),
                           self.back)

    def save(self, path) -> Path:
        """Write an ``.npz`` (matrix, areas, and the method, parameters, cost as JSON), under
        a temporary name renamed into place; returns the path (``.npz`` added if missing)."""
        extra = {} if self.back is None else {"back": self.back}
        return files.write_npz(path, {"matrix": self.matrix, "areas": self.areas, **extra},
                               {"method": self.method, "parameters": self.parameters,
                                "cost": self.cost, "repairs": list(self.repairs)})

    @classmethod
    def load(cls, path) -> "FormFactors":
        """The form factors :meth:`save` wrote; a FileError naming the file and what is
        wrong with it (unreadable, keys or shapes missing or mismatched, not finite)."""
        data, info = files.read_npz(path, "form factors")
        _require(path, data, info, ("matrix", "areas"),
                 ("method", "parameters", "cost", "repairs"))
        _check_info(path, info, {"method": str, "parameters": dict, "cost": dict,
                                 "repairs": list})
        n = len(data["areas"])
        _check_array(path, "areas", data["areas"], (n,), positive=True)
        _check_array(path, "matrix", data["matrix"], (n, n))
        if "back" in data:
            _check_array(path, "back", data["back"], (n, n))
        return cls(data["matrix"], data["areas"], info["method"], info["parameters"],
                   info["cost"], tuple(info["repairs"]), data.get("back"))


def _require(path, data: dict, info: dict, arrays, fields) -> None:
    """A FileError naming the first array or info field the file lacks."""
    for key in arrays:
        if key not in data:
            raise FileError(f"{path} has no array {key!r}; it was not written by PROSIM's "
                            "save, or not whole")
    for key in fields:
        if key not in info:
            raise FileError(f"{path}'s info has no {key!r}; it was not written by PROSIM's "
                            "save, or not whole")


def _check_info(path, info: dict, kinds: dict) -> None:
    """A FileError naming the first info field that is not of its kind (field -> type, or
    "count": an integer >= 0, "seconds": a number >= 0)."""
    for key, kind in kinds.items():
        value = info[key]
        if kind == "count":
            fits = isinstance(value, int) and not isinstance(value, bool) and value >= 0
        elif kind == "seconds":
            fits = isinstance(value, (int, float)) and not isinstance(value, bool) and \
                np.isfinite(value) and value >= 0
        else:
            fits = isinstance(value, kind)
        if not fits:
            wanted = {"count": "a whole number >= 0", "seconds": "a number of seconds >= 0"}.get(
                kind, getattr(kind, "__name__", str(kind)))
            raise FileError(f"{path}: {key} is {value!r}, not {wanted}; the file was not "
                            "written by PROSIM's save, or was changed")


def _check_array(path, name: str, value: np.ndarray, shape: tuple, positive=False) -> None:
    """A FileError when an array read from ``path`` has another shape, a non-number or a
    non-finite value (or, if ``positive``, one <= 0)."""
    if value.shape != shape:
        raise FileError(f"{path}: {name} has shape {value.shape}, expected {shape} (for its "
                        f"{shape[0]} patches); the file is not whole or not consistent")
    if value.dtype.kind not in "fiub":
        raise FileError(f"{path}: {name} holds {value.dtype}, not numbers")
    bad = ~np.isfinite(value) | ((value <= 0) if positive else False)
    if bad.any():
        where = np.argwhere(bad)[0].tolist()
        raise FileError(f"{path}: {name} has {value[tuple(where)].item()!r} at {where}; "
                        f"{'areas must be > 0' if positive else 'values must be finite'}")


@dataclass(frozen=True)
class Solution:
    """Radiosities of a set of patches, and how the solver got there.

    Attributes
    ----------
    radiosity : (n, 3) float
        B per patch and colour band (power leaving per unit area).
    areas : (n,) float
    solver : str
    parameters : mapping
    steps : int
    converged : bool
    seconds : float
    history : mapping of str to (steps + 1,) float
        ``residual`` (max over bands of sum |E + K B - B| / sum E, or of the unshot
        radiosity for shooting solvers), ``unshot`` (sum A |r|, power not yet distributed), ``seconds``.
    states : tuple of (n, 3) float
        What a picture after each step shows, when asked for (lessons animate them): the
        radiosity so far, plus the ambient term for progressive refinement (``ambient=True``).
    patches : Patches or None
        The patches the radiosities belong to.
    irradiance : (n, 3) float or None
        H = F B, the power per unit area arriving at each patch's front (from the matrix, or
        gathered from the shots of progressive refinement).
    """

    radiosity: np.ndarray
    areas: np.ndarray
    solver: str
    parameters: Mapping = field(default_factory=dict)
    steps: int = 0
    converged: bool = True
    seconds: float = 0.0
    history: Mapping = field(default_factory=dict)
    states: tuple = ()
    patches: "Patches | None" = None
    irradiance: np.ndarray | None = None

    def __post_init__(self):
        object.__setattr__(self, "radiosity", _frozen(self.radiosity, float))
        if self.irradiance is not None:
            object.__setattr__(self, "irradiance", _frozen(self.irradiance, float))
        object.__setattr__(self, "areas", _frozen(self.areas, float))
        object.__setattr__(self, "history", {k: _frozen(v, float) for k, v in self.history.items()})

    def power(self) -> np.ndarray:
        """(3,) float: total power leaving all patches, per band."""
        return (self.areas[:, None] * self.radiosity).sum(axis=0)

    def save(self, path) -> Path:
        """Write an ``.npz`` with the radiosities, history and the patches they belong to,
        under a temporary name renamed into place; returns the path (``.npz`` added if
        missing)."""
        extra = {}
        if self.patches is not None:
            p = self.patches
            extra = {"vertices": p.vertices, "corners": p.corners, "material": p.material,
                     "source_face": p.source_face, "region": p.region, "twin": p.twin}
            materials = [dict(name=m.name, reflectance=m.reflectance, emission=m.emission,
                              transmittance=m.transmittance) for m in p.materials]
        else:
            materials = None
        if self.irradiance is not None:
            extra["irradiance"] = self.irradiance
        camera = None if self.patches is None or self.patches.camera is None else \
            dataclasses.asdict(self.patches.camera)
        return files.write_npz(
            path, {"radiosity": self.radiosity, "areas": self.areas,
                   **{f"history_{k}": v for k, v in self.history.items()}, **extra},
            {"solver": self.solver, "parameters": self.parameters, "steps": self.steps,
             "converged": self.converged, "seconds": self.seconds, "materials": materials,
             "name": None if self.patches is None else self.patches.name, "camera": camera})

    @classmethod
    def load(cls, path, check_report: bool = True) -> "Solution":
        """The solution :meth:`save` wrote; a FileError naming the file and what is wrong
        with it: unreadable, keys missing, shapes that do not match its patches, values
        that are not finite.

        ``check_report``: where a ``report.md`` beside the file (``prosim run``'s) lists
        the file with a checksum, the file must have it; a solution left by an
        interrupted run beside another run's report is an error. False: load it anyway.
        """
        path = Path(path)
        data, info = files.read_npz(path, "a solution")
        if check_report:
            listed = files.listed_checksum(path.parent / "report.md", path.name)
            if listed is not None and listed != files.checksum(path):
                raise FileError(f"{path} is not the solution that the report beside it "
                                f"({path.parent / 'report.md'}) lists: the run that wrote one "
                                "of them was interrupted. Run it again, or load with "
                                "check_report=False")
        _require(path, data, info, ("radiosity", "areas"),
                 ("solver", "parameters", "steps", "converged", "seconds", "materials"))
        _check_info(path, info, {"solver": str, "parameters": dict, "steps": "count",
                                 "converged": bool, "seconds": "seconds"})
        n = len(data["areas"])
        _check_array(path, "areas", data["areas"], (n,), positive=True)
        _check_array(path, "radiosity", data["radiosity"], (n, 3))
        if "irradiance" in data:
            _check_array(path, "irradiance", data["irradiance"], (n, 3))
        patches = None
        if info["materials"] is not None:
            _require(path, data, info, ("vertices", "corners", "material", "source_face",
                                        "region"), ("name",))
            if data["corners"].shape != (n, 4):
                raise FileError(f"{path}: corners has shape {data['corners'].shape}, expected "
                                f"{(n, 4)} for its {n} radiosities; the file is not consistent")
            vertices = data["vertices"]
            _check_array(path, "vertices", vertices, (len(vertices), 3))
            try:
                materials = [Material(**m) for m in info["materials"]]
                patches = Patches.from_corners(data["vertices"], data["corners"],
                                               data["material"], materials, data["source_face"],
                                               data["region"], name=info["name"],
                                               twin=data.get("twin"))
                if info.get("camera"):
                    patches = dataclasses.replace(patches, camera=Camera(**info["camera"]))
            except (ProsimError, TypeError, IndexError, ValueError) as exc:
                raise FileError(f"{path}: its patches cannot be rebuilt ({exc})") from None
            if not np.allclose(patches.areas, data["areas"], rtol=1e-9, atol=0):
                worst = int(np.argmax(np.abs(patches.areas - data["areas"])))
                raise FileError(f"{path}: its areas do not match its patches (patch {worst}: "
                                f"{data['areas'][worst]!r} saved, {patches.areas[worst]!r} from "
                                "its corners); the file is not consistent")
        history = {k[len("history_"):]: v for k, v in data.items() if k.startswith("history_")}
        return cls(data["radiosity"], data["areas"], info["solver"], info["parameters"],
                   info["steps"], info["converged"], info["seconds"], history, (), patches,
                   data.get("irradiance"))
