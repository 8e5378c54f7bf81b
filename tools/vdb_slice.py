#!/usr/bin/python3
"""Save a PNG of one axis-aligned slice of a float grid in a VDB file.

    tools/vdb_slice.py FILE.vdb [--grid density] [--axis z] [--at 0.0] -o slice.png

Uses Debian's pyopenvdb (python3-openvdb; run with /usr/bin/python3) and
matplotlib. `--at` is the world coordinate of the slice, in metres.
"""
import argparse
import sys

import numpy as np
import pyopenvdb as vdb
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("--grid", default="density")
    ap.add_argument("--axis", choices="xyz", default="z")
    ap.add_argument("--at", type=float, default=0.0, help="slice position, m")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()

    try:
        grid = vdb.read(a.file, a.grid)
    except Exception as e:  # pyopenvdb raises KeyError/ValueError/IOError
        sys.exit(f"{a.file}: error: cannot read grid '{a.grid}': {e}")
    (i0, j0, k0), (i1, j1, k1) = grid.evalActiveVoxelBoundingBox()
    shape = (i1 - i0 + 1, j1 - j0 + 1, k1 - k0 + 1)
    dense = np.zeros(shape, dtype=np.float32)
    grid.copyToArray(dense, ijk=(i0, j0, k0))
    voxel = grid.transform.voxelSize()[0]
    axis = "xyz".index(a.axis)
    index = int(round(a.at / voxel)) - (i0, j0, k0)[axis]
    if not 0 <= index < shape[axis]:
        sys.exit(f"{a.file}: error: --at {a.at} m lies outside the grid's active voxels")
    plane = np.take(dense, index, axis=axis)
    lo = np.array((i0, j0, k0)) * voxel
    hi = np.array((i1, j1, k1)) * voxel
    u, v = [d for d in range(3) if d != axis]
    fig, ax = plt.subplots(figsize=(6, 5))
    im = ax.imshow(plane.T, origin="lower", cmap="viridis",
                   extent=(lo[u], hi[u], lo[v], hi[v]))
    ax.set_xlabel(f"{'xyz'[u]} (m)")
    ax.set_ylabel(f"{'xyz'[v]} (m)")
    ax.set_title(f"{a.grid}, {a.axis} = {a.at:g} m")
    fig.colorbar(im, ax=ax, label=a.grid)
    fig.tight_layout()
    fig.savefig(a.output, dpi=100)


if __name__ == "__main__":
    main()
