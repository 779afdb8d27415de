"""Remesh an STL read with meshio and plot the triangle quality before and
after (matplotlib, if installed).

    python python/examples/remesh_stl.py examples/phantom/phantom.stl 0.02
"""

import sys

import numpy as np

import harmesh

path = sys.argv[1] if len(sys.argv) > 1 else "examples/phantom/phantom.stl"
fraction = float(sys.argv[2]) if len(sys.argv) > 2 else 0.02
try:
    import meshio

    m = meshio.read(path)
    points, triangles = m.points, m.cells_dict["triangle"]
except ImportError:
    points, triangles = harmesh.read(path).surface()

size = fraction * np.linalg.norm(points.max(0) - points.min(0))
new_points, new_triangles = harmesh.remesh(points, triangles, size=size)
before, after = harmesh.quality(points, triangles), harmesh.quality(new_points, new_triangles)
print(f"{len(triangles)} triangles, kappa min {before.min():.3f} mean {before.mean():.3f}")
print(f"-> {len(new_triangles)} triangles, kappa min {after.min():.3f} mean {after.mean():.3f}")
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bins = np.linspace(0, 1, 41)
    plt.hist(before, bins, alpha=0.6, label="input")
    plt.hist(after, bins, alpha=0.6, label="harmesh")
    plt.xlabel("kappa")
    plt.legend()
    plt.savefig("kappa.png", dpi=120)
    print("kappa.png written")
except ImportError:
    pass
