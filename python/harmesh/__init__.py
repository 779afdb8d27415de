"""harmesh: quality surface and tetrahedral meshes from the STL triangulations
of medical-image segmentation, from Python.

The same pipeline as the ``harmesh`` command line, on numpy arrays::

    import harmesh
    points, triangles = harmesh.read("femur.stl").surface()
    points, triangles = harmesh.remesh(points, triangles, size=1.5)
    nodes, tets = harmesh.tetrahedralize(points, triangles)

Messages go to the ``logging`` logger ``"harmesh"``; errors raise
:class:`HarmeshError` with the located message the command line prints.
Meshing releases the GIL.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple, Union

import numpy as np

from . import _harmesh
from ._harmesh import HarmeshError

__all__ = [
    "HarmeshError",
    "Mesh",
    "PhysicalGroup",
    "quality",
    "read",
    "remesh",
    "run",
    "stats",
    "tetrahedralize",
]


def _points(points) -> bytes:
    p = np.ascontiguousarray(points, dtype="<f8")
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must be an (n, 3) array, got shape {p.shape}")
    return p.tobytes()


def _indices(indices, k: int, what: str) -> bytes:
    a = np.asarray(indices)
    if a.size == 0:
        return b""
    if a.ndim != 2 or a.shape[1] != k:
        raise ValueError(f"{what} must be an (m, {k}) array, got shape {a.shape}")
    if not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{what} must be integers, got {a.dtype}")
    if a.min() < 0 or a.max() > np.iinfo(np.uint32).max:
        raise ValueError(f"{what}: indices must be between 0 and 2^32 - 1")
    return np.ascontiguousarray(a, dtype="<u4").tobytes()


def _from_points(b: bytes) -> np.ndarray:
    return np.frombuffer(b, dtype="<f8").reshape(-1, 3).copy()


def _from_indices(b: bytes, k: int) -> np.ndarray:
    return np.frombuffer(b, dtype="<u4").reshape(-1, k).astype(np.int64)


def remesh(
    points,
    triangles,
    size: Optional[float] = None,
    *,
    size_min: Optional[float] = None,
    size_max: Optional[float] = None,
    feature_angle: Optional[float] = None,
    chordal_error: Optional[float] = None,
    threads: Optional[int] = None,
) -> Tuple[np.ndarray, np.ndarray]:
    """Remesh a triangulated surface into well-shaped triangles.

    As ``harmesh surface.stl -2 -clmax size``: the input is welded and
    repaired as ``Merge`` does, each surface becomes a compound, and the
    result keeps the input's topology within the Hausdorff target.

    points: (n, 3) float array; triangles: (m, 3) integer array.
    size: the target edge length (``-clmax``); None chooses the size of about
    50,000 triangles, never finer than the input's own edges.
    size_min, size_max: Mesh.MeshSizeMin/Max; feature_angle:
    Mesh.RemeshFeatureAngle (degrees); chordal_error: Mesh.RemeshChordalError
    (fraction of the size); threads: worker threads (None: all cores).

    Returns (points, triangles) of the new mesh.
    """
    p, t = _harmesh.remesh(
        _points(points),
        _indices(triangles, 3, "triangles"),
        size,
        size_min,
        size_max,
        feature_angle,
        chordal_error,
        threads,
    )
    return _from_points(p), _from_indices(t, 3)


def tetrahedralize(points, triangles, *, threads: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Fill a closed triangulated surface with tetrahedra (TetGen, run as for
    the command line: on PATH, ``HARMESH_TETGEN`` or General.TetgenPath),
    keeping the surface's triangles. Returns (points, tetrahedra); the
    surface's points come first, in their order."""
    p, t = _harmesh.tetrahedralize(_points(points), _indices(triangles, 3, "triangles"), threads)
    return _from_points(p), _from_indices(t, 4)


@dataclass
class PhysicalGroup:
    dim: int
    tag: int
    name: Optional[str]
    entities: List[int]


@dataclass
class Mesh:
    """A mesh: nodes, element blocks per elementary entity, physical groups.

    ``blocks`` is a list of (dim, entity tag, cell type, connectivity) with
    cell types named as meshio names them ("triangle", "tetra", ...), and
    connectivity 0-based into ``nodes``.
    """

    nodes: np.ndarray
    blocks: List[Tuple[int, int, str, np.ndarray]] = field(default_factory=list)
    physicals: List[PhysicalGroup] = field(default_factory=list)

    def cells(self, cell_type: str) -> np.ndarray:
        """Every element of one type, all entities together."""
        arrays = [c for (_, _, t, c) in self.blocks if t == cell_type]
        if not arrays:
            k = {"line": 2, "triangle": 3, "quad": 4, "tetra": 4, "wedge": 6}.get(cell_type, 0)
            return np.zeros((0, k), dtype=np.int64)
        return np.concatenate(arrays)

    @property
    def triangles(self) -> np.ndarray:
        return self.cells("triangle")

    @property
    def tetrahedra(self) -> np.ndarray:
        return self.cells("tetra")

    def surface(self) -> Tuple[np.ndarray, np.ndarray]:
        """(points, triangles) on the nodes the triangles use."""
        t = self.triangles
        used, inverse = np.unique(t.ravel(), return_inverse=True)
        return self.nodes[used], inverse.reshape(-1, 3)

    def to_meshio(self):
        """A ``meshio.Mesh`` with the element blocks, their entity tags
        ("gmsh:geometrical") and physical tags ("gmsh:physical"), and the
        physical names in ``field_data``."""
        import meshio

        physical_of: Dict[Tuple[int, int], int] = {}
        for g in self.physicals:
            for e in g.entities:
                physical_of.setdefault((g.dim, abs(e)), g.tag)
        cells = [(t, c) for (_, _, t, c) in self.blocks]
        geometrical = [np.full(len(c), tag) for (_, tag, _, c) in self.blocks]
        physical = [np.full(len(c), physical_of.get((d, tag), 0)) for (d, tag, _, c) in self.blocks]
        field_data = {g.name: np.array([g.tag, g.dim]) for g in self.physicals if g.name}
        return meshio.Mesh(
            self.nodes,
            cells,
            cell_data={"gmsh:geometrical": geometrical, "gmsh:physical": physical},
            field_data=field_data,
        )


def run(
    script: Union[str, os.PathLike],
    *,
    setnumber: Optional[Dict[str, float]] = None,
    setstring: Optional[Dict[str, str]] = None,
    dim: int = 2,
    threads: Optional[int] = None,
) -> Mesh:
    """Run a ``.geo`` script (a path, or the script's text) as
    ``harmesh script.geo -dim`` does, and return the mesh instead of writing
    it. setnumber/setstring: as ``-setnumber``/``-setstring``. A text's
    relative file names are read from the current directory."""
    text = os.fspath(script)
    is_path = isinstance(script, os.PathLike) or (
        "\n" not in text and ";" not in text and os.path.exists(text)
    )
    d = _harmesh.run(
        text,
        is_path,
        list((setnumber or {}).items()),
        list((setstring or {}).items()),
        dim,
        threads,
    )
    nodes = _from_points(d["nodes"])
    blocks = [(dim_, tag, t, _from_indices(c, k)) for (dim_, tag, t, k, c) in d["blocks"]]
    physicals = [PhysicalGroup(dim_, tag, name, list(ents)) for (dim_, tag, name, ents) in d["physicals"]]
    return Mesh(nodes, blocks, physicals)


def read(path: Union[str, os.PathLike]) -> Mesh:
    """Read any file ``harmesh stats`` reads (STL, MSH): its triangles as
    entity 1 and its tetrahedra as volume 1."""
    p, t, v = _harmesh.read(os.fspath(path))
    blocks = []
    tris, tets = _from_indices(t, 3), _from_indices(v, 4)
    if len(tris):
        blocks.append((2, 1, "triangle", tris))
    if len(tets):
        blocks.append((3, 1, "tetra", tets))
    return Mesh(_from_points(p), blocks, [])


def quality(points, triangles) -> np.ndarray:
    """kappa = 4 sin a sin b sin c / (sin a + sin b + sin c) of each triangle
    (1 for an equilateral triangle, 0 for a degenerate one)."""
    k = _harmesh.quality(_points(points), _indices(triangles, 3, "triangles"))
    return np.frombuffer(k, dtype="<f8").copy()


def stats(points, triangles, tetrahedra=None) -> dict:
    """The statistics of ``harmesh stats --json``: counts, genus, openings,
    manifoldness, kappa and gamma summaries."""
    tets = _indices(tetrahedra, 4, "tetrahedra") if tetrahedra is not None else b""
    return json.loads(_harmesh.stats(_points(points), _indices(triangles, 3, "triangles"), tets))
