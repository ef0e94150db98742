#!/usr/bin/python3
"""heave_body.py: a rigid box free in heave, in Python with numpy, coupled through the installed
fsi_coupling module (ctypes over the C API). A drop-in for structure_rigid in the floating-block
scene: it reads the same [structure] keys (cell_size, density, damping, one box shape), declares
the same voxel interface (every voxel a hexahedron, nodes numbered as structure_rigid numbers
them) and integrates the same velocity Verlet step, so the block floats where structure_rigid's
does:

  FSI_STRUCTURE_EXE=examples/heave_body.py PYTHONPATH=PREFIX/lib/python3/site-packages \\
      PREFIX/bin/fsi run cases/floating_block/floating_block.toml --set coarsen=2

  m z'' = F_z(fluid) - c_z z' + m g_z
"""
import sys

import numpy as np

import fsi_coupling

HELP = """usage: heave_body.py CASE.toml [--out DIR] [--set key=value ...] [--endpoint URL]
A rigid box free in heave. Keys: coarsen, gravity, [structure] cell_size (x coarsen), density,
damping ([cx, cy, cz], only cz used), motion = "free", free_dofs = "z", one
[[structure.shape]] type = "box" (center, size).
Writes DIR/timeseries.csv (t, z, vz, Fz) and DIR/summary.json.
"""

# VTK hexahedron corners: bottom face counter-clockwise seen from +z, then the top face.
CORNERS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]


def voxel_box(center, size, h):
    """Nodes (N, 3) and cells (M, 8) of a box in voxels of edge h, numbered in first-touch order
    over the voxels (k, j, i), like structure_rigid's voxelise()."""
    lo = center - size / 2
    n = np.maximum(1, np.ceil(size / h - 1e-9).astype(int))
    ids = -np.ones((n[0] + 1, n[1] + 1, n[2] + 1), dtype=np.int64)
    nodes, cells = [], []
    for k in range(n[2]):
        for j in range(n[1]):
            for i in range(n[0]):
                for a, b, c in CORNERS:
                    key = (i + a, j + b, k + c)
                    if ids[key] < 0:
                        ids[key] = len(nodes)
                        nodes.append(lo + h * np.array(key, dtype=float))
                    cells.append(ids[key])
    return np.array(nodes), np.array(cells, dtype=np.uint32).reshape(-1, 8)


def main():
    if any(a in ("--help", "-h") for a in sys.argv[1:]):
        print(HELP, end="")
        return 0
    with fsi_coupling.Structure(sys.argv, "heave_body.py") as s:
        h = s.case_double("structure.cell_size") * s.case_double("coarsen", 1.0)
        density = s.case_double("structure.density")
        damping = s.case_vector("structure.damping", 3, [0.0, 0.0, 0.0])[2]
        g = s.case_vector("gravity", 3, [0.0, 0.0, -9.8])[2]
        # What this body models, and nothing else: refuse a scene that asks for more.
        if s.case_string("structure.shape[0].type") != "box" or s.has("structure.shape[1]"):
            raise fsi_coupling.InputError("heave_body.py floats one [[structure.shape]] of type box")
        if s.case_string("structure.motion", "free") != "free" or \
                s.case_string("structure.free_dofs", "all") != "z":
            raise fsi_coupling.InputError('heave_body.py moves in heave only: structure.motion = '
                                          '"free", structure.free_dofs = "z"')
        if np.any(s.case_vector("structure.stiffness", 3, [0.0, 0.0, 0.0]) != 0):
            raise fsi_coupling.InputError("heave_body.py has no springs (structure.stiffness)")
        nodes, cells = voxel_box(s.case_vector("structure.shape[0].center", 3),
                                 s.case_vector("structure.shape[0].size", 3), h)
        mass = density * len(cells) * h ** 3
        s.handshake(len(nodes), cells)

        x0 = nodes.reshape(-1).copy()
        x, v, f = x0.copy(), np.zeros_like(x0), np.zeros_like(x0)  # handed over without copies
        z = w = 0.0
        rows = [(0.0, 0.0, 0.0, 0.0)]
        while (dt := s.exchange(x, v, f)) is not None:
            fz = f[2::3].sum()

            def acc(ww):
                return (fz - damping * ww) / mass + g

            a0 = acc(w)  # velocity Verlet, structure_rigid's step
            z += dt * w + 0.5 * dt * dt * a0
            w += 0.5 * dt * (a0 + acc(w + dt * a0))
            x[2::3] = x0[2::3] + z
            v[2::3] = w
            rows.append((s.time, z, w, fz))
        s.goodbye()
        np.savetxt(f"{s.out_dir}/timeseries.csv", np.array(rows), delimiter=",",
                   header="t,z,vz,Fz", comments="", fmt="%.17g")
        with open(f"{s.out_dir}/summary.json", "w") as out:
            out.write('{\n  "program": "heave_body.py",\n  "status": "ok",\n'
                      f'  "mass_kg": {mass!r},\n  "interface_nodes": {len(nodes)},\n'
                      f'  "interface_cells": {len(cells)},\n  "exchanges": {s.step},\n'
                      f'  "end_time_reached": {s.time!r},\n  "displacement_z": {z!r}\n}}\n')
    return 0


if __name__ == "__main__":
    fsi_coupling.run_main("heave_body.py", main)
