#!/usr/bin/env python3
"""A CalculiX deck for a solid cantilever whose matrices flexframe imports (docs/fe-import.md).

A steel bar along x, L = 0.2 m, square section a = 0.02 m centred on the x axis, meshed with
nx x ny x nz 20-node bricks (C3D20: full integration; C3D20R integrates the mass with the reduced
rule, so M is singular). The step writes the free-free stiffness and mass of every node
(*FREQUENCY, SOLVER=MATRIXSTORAGE, no boundary conditions) and ccx stops there. Node sets
FRAME_A (x = 0) and FRAME_B (x = L) name the nodes of flexframe's two frames.

usage: cantilever-deck.py [--nx 20 --ny 2 --nz 2] OUT.inp
Standard library only.
"""
import argparse

E, NU, RHO = 210e9, 0.3, 7850.0
L, A = 0.2, 0.02


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", type=int, default=20)
    ap.add_argument("--ny", type=int, default=2)
    ap.add_argument("--nz", type=int, default=2)
    ap.add_argument("out")
    a = ap.parse_args()
    ni, nj, nk = 2 * a.nx + 1, 2 * a.ny + 1, 2 * a.nz + 1  # lattice of half-element points

    def node_id(i, j, k):
        return 1 + i + ni * (j + nj * k)

    nodes = {}
    for k in range(nk):
        for j in range(nj):
            for i in range(ni):
                if i % 2 + j % 2 + k % 2 >= 2:
                    continue  # a face or body centre is no node of a 20-node brick
                nodes[node_id(i, j, k)] = (L * i / (ni - 1), -A / 2 + A * j / (nj - 1),
                                           -A / 2 + A * k / (nk - 1))
    # C3D20 order: corners 1-4 (bottom, counter-clockwise seen from +z), 5-8 (top), mid-edges
    # 9-12 of the bottom, 13-16 of the top, 17-20 vertical
    corner = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2),
              (1, 0, 0), (2, 1, 0), (1, 2, 0), (0, 1, 0), (1, 0, 2), (2, 1, 2), (1, 2, 2), (0, 1, 2),
              (0, 0, 1), (2, 0, 1), (2, 2, 1), (0, 2, 1)]
    lines = ["*HEADING", f"solid cantilever {a.nx}x{a.ny}x{a.nz} C3D20 for flexframe",
             "*NODE, NSET=NALL"]
    lines += [f"{n}, {x:.17g}, {y:.17g}, {z:.17g}" for n, (x, y, z) in sorted(nodes.items())]
    lines.append("*ELEMENT, TYPE=C3D20, ELSET=EALL")
    e = 0
    for ek in range(a.nz):
        for ej in range(a.ny):
            for ei in range(a.nx):
                e += 1
                c = [node_id(2 * ei + di, 2 * ej + dj, 2 * ek + dk) for di, dj, dk in corner]
                lines.append(f"{e}, " + ", ".join(map(str, c[:15])) + ",")
                lines.append(", ".join(map(str, c[15:])))
    for name, x0 in (("FRAME_A", 0.0), ("FRAME_B", L)):
        ids = sorted(n for n, p in nodes.items() if abs(p[0] - x0) < 1e-12)
        lines.append(f"*NSET, NSET={name}")
        lines += [", ".join(map(str, ids[s:s + 10])) for s in range(0, len(ids), 10)]
    lines += ["*MATERIAL, NAME=STEEL", "*ELASTIC", f"{E:.6g}, {NU}", "*DENSITY", f"{RHO}",
              "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL",
              "*STEP", "*FREQUENCY, SOLVER=MATRIXSTORAGE", "*END STEP"]
    with open(a.out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
