"""The harmesh Python module against what it must do: exact quality of known
triangles, the same mesh as the command line, volumes, scripts, errors,
logging and the GIL. Run by .ci/run (scripts/test-python) on the wheel."""

import logging
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import harmesh

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"
CLI = Path(os.environ.get("HARMESH_BIN", ROOT / "target" / "release" / "harmesh"))


def uv_sphere(n=24, r=1.0):
    """A closed latitude-longitude sphere: poles plus n-1 rings of 2n points."""
    pts = [[0.0, 0.0, r]]
    for i in range(1, n):
        th = np.pi * i / n
        for j in range(2 * n):
            ph = np.pi * j / n
            pts.append([r * np.sin(th) * np.cos(ph), r * np.sin(th) * np.sin(ph), r * np.cos(th)])
    pts.append([0.0, 0.0, -r])
    m = 2 * n
    ring = lambda i, j: 1 + (i - 1) * m + j % m
    tris = [[0, ring(1, j), ring(1, j + 1)] for j in range(m)]
    for i in range(1, n - 1):
        for j in range(m):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            tris += [[a, c, d], [a, d, b]]
    south = len(pts) - 1
    tris += [[south, ring(n - 1, j + 1), ring(n - 1, j)] for j in range(m)]
    return np.array(pts), np.array(tris)


def test_quality_of_known_triangles_is_exact():
    s = np.sqrt(3) / 2
    pts = np.array([[0, 0, 0], [1, 0, 0], [0.5, s, 0], [2, 0, 0]], dtype=float)
    k = harmesh.quality(pts, [[0, 1, 2], [0, 1, 3]])
    assert abs(k[0] - 1.0) < 1e-14
    assert k[1] == 0.0
    # a right isosceles triangle: 2 r_in / R = 2 (2 - sqrt 2) / 2 ... = 2(sqrt2 - 1)
    k = harmesh.quality(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), [[0, 1, 2]])
    assert abs(k[0] - 2 * (np.sqrt(2) - 1)) < 1e-14


def test_remesh_makes_a_quality_sphere_of_the_same_topology():
    pts, tris = uv_sphere()
    before = harmesh.quality(pts, tris)
    p, t = harmesh.remesh(pts, tris, size=0.1)
    k = harmesh.quality(p, t)
    assert before.min() < 0.3  # the poles' slivers
    assert k.min() >= 0.7 and k.mean() >= 0.95, (k.min(), k.mean())
    r = np.linalg.norm(p, axis=1)
    assert r.max() <= 1 + 1e-9 and r.min() > 0.99
    s = harmesh.stats(p, t)
    assert s["genus"] == 0 and s["boundary_loops"] == 0 and s["edge_manifold"]
    # about area / (sqrt(3)/4 size^2) triangles
    assert 0.6 < len(t) / (4 * np.pi / (np.sqrt(3) / 4 * 0.01)) < 1.6


@pytest.mark.skipif(not CLI.exists(), reason="the harmesh binary is not built")
@pytest.mark.parametrize(
    "stl, fraction",
    [(ROOT / "examples/phantom/phantom.stl", 0.02), (SHARED / "peer/gmsh/2.16/stl/skull.stl", 0.01)],
)
def test_the_same_mesh_bit_for_bit_as_the_command_line(tmp_path, stl, fraction):
    if not stl.exists():
        pytest.skip(f"{stl} is not here")
    points, triangles = harmesh.read(stl).surface()
    size = fraction * np.linalg.norm(points.max(0) - points.min(0))
    out = tmp_path / "cli.msh"
    subprocess.run([str(CLI), str(stl), "-2", "-clmax", repr(float(size)), "-o", str(out)], check=True, capture_output=True)
    cli_points, cli_tris = harmesh.read(out).surface()
    p, t = harmesh.remesh(points, triangles, size=size)
    assert np.array_equal(p, cli_points) and np.array_equal(t, cli_tris)


def test_tetrahedralize_keeps_the_surface_and_fills_it_well():
    pts, tris = harmesh.remesh(*uv_sphere(), size=0.15)
    nodes, tets = harmesh.tetrahedralize(pts, tris)
    assert np.array_equal(nodes[: len(pts)], pts)
    a, b, c, d = (nodes[tets[:, i]] for i in range(4))
    volumes = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6
    assert (volumes > 0).all()
    # the volume the surface encloses (divergence theorem), exactly
    a, b, c = (pts[tris[:, i]] for i in range(3))
    enclosed = np.einsum("ij,ij->i", np.cross(a, b), c).sum() / 6
    assert abs(volumes.sum() - enclosed) < 1e-9 * enclosed
    s = harmesh.stats(nodes, np.zeros((0, 3), int), tets)
    assert s["gamma"]["min"] >= 0.3 and s["inverted_tets"] == 0


def test_a_script_runs_with_groups_and_set_numbers(tmp_path, monkeypatch):
    pts, tris = uv_sphere(12)
    with open(tmp_path / "ball.stl", "wb") as f:
        f.write(b"\0" * 80 + np.uint32(len(tris)).tobytes())
        for t in tris:
            f.write(np.zeros(3, "<f4").tobytes() + pts[t].astype("<f4").tobytes() + b"\0\0")
    script = tmp_path / "ball.geo"
    script.write_text(
        'Merge "ball.stl";\nMesh.MeshSizeMax = s;\nCompound Surface(100) = {1};\n'
        'Surface Loop(2) = {100};\nVolume(3) = {2};\n'
        'Physical Surface("skin") = {100};\nPhysical Volume("inside", 7) = {3};\n'
    )
    m = harmesh.run(script, setnumber={"s": 0.3}, dim=3)
    assert len(m.triangles) > 100 and len(m.tetrahedra) > 100
    names = {(g.dim, g.name): g.tag for g in m.physicals}
    assert names[(3, "inside")] == 7 and (2, "skin") in names
    # the script's text from its folder gives the same mesh
    monkeypatch.chdir(tmp_path)
    again = harmesh.run(script.read_text(), setnumber={"s": 0.3}, dim=3)
    assert np.array_equal(again.nodes, m.nodes)
    meshio = pytest.importorskip("meshio")
    mm = m.to_meshio()
    assert isinstance(mm, meshio.Mesh) and "inside" in mm.field_data


def test_errors_are_python_exceptions_with_the_located_message(tmp_path):
    with pytest.raises(harmesh.HarmeshError, match="test.geo:2"):
        f = tmp_path / "test.geo"
        f.write_text("x = 1;\ny = ;\n")
        harmesh.run(f)
    with pytest.raises(harmesh.HarmeshError, match="refers to point 9"):
        harmesh.remesh(np.zeros((3, 3)), [[0, 1, 9]])
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        harmesh.remesh(np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(harmesh.HarmeshError, match="must be a positive number"):
        harmesh.remesh(*uv_sphere(6), size=-1.0)


def test_messages_go_to_logging(caplog):
    with caplog.at_level(logging.INFO, logger="harmesh"):
        harmesh.remesh(*uv_sphere(8), size=0.3)
    assert any("remeshed" in r.getMessage() or "triangles ->" in r.getMessage() for r in caplog.records)


def test_meshing_releases_the_gil():
    pts, tris = uv_sphere(32)
    ticks = []
    worker = threading.Thread(target=harmesh.remesh, args=(pts, tris), kwargs={"size": 0.03})
    started = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.005)
    worker.join()
    # the main thread kept running while the mesh was made
    assert time.perf_counter() - started > 0.2 and len(ticks) > 20
