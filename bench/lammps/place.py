#!/usr/bin/env python3
"""place.py -- the starting configuration of the parity scene for LAMMPS.

Writes a LAMMPS data file (atom_style sphere): N_L large and N_s small steel
spheres at rest, overlap-free, by random sequential addition (large first),
periodic in x and y, between the plates at their starting height. LAMMPS
29Sep2021 cannot do this itself: its create_atoms has no overlap test yet.

usage: place.py OUT.data [seed]

The numbers are those of presets/lammps-parity.ini (and in.parity).
Python's random.Random(seed) gives the same sequence on every machine, so
the same seed gives the same file.
"""
import math
import random
import sys

R_LARGE = 4.0e-3                  # m
R_SMALL = R_LARGE / 3.33          # m (r_L/r_s = 3.33)
DENSITY = 7800.0                  # kg/m^3, steel
BOX = 0.180                       # m, periodic x and y (45 r_L)
GAP = 2.3 * R_LARGE               # m, plate gap h
N_LARGE, N_SMALL = 147, 3285      # rho_L = 0.1322, rho_s = 0.0800
FREQ, GAMMA, G = 30.0, 3.5, 9.81  # Hz, 1, m/s^2
AMPLITUDE = GAMMA * G / (2.0 * math.pi * FREQ) ** 2   # m (0.966 mm)
# In in.parity the plates start at their lowest point: bottom at -A, top at
# h - A. Centres keep a radius from them, and pairs their contact distance,
# both scaled up by CLEARANCE so that nothing touches at step 0.
Z_BOTTOM0, Z_TOP0 = -AMPLITUDE, GAP - AMPLITUDE
CLEARANCE = 1.0005
# The box's z extent takes the plates' whole travel (2A) plus a margin.
Z_MARGIN = 1.0e-3                 # m
MAX_TRIES = 10 ** 7               # per species: a jammed packing stops here


def place(seed):
    rng = random.Random(seed)
    ncell = max(1, int(BOX / (2.0 * R_LARGE * CLEARANCE)))  # cell >= largest contact
    cell = BOX / ncell
    grid = [[] for _ in range(ncell * ncell)]
    spheres = []                   # (type, radius, x, y, z)

    def cell_of(x, y):
        return int(x / cell) % ncell, int(y / cell) % ncell

    def free(x, y, z, r):
        cx, cy = cell_of(x, y)
        for ix in (cx - 1, cx, cx + 1):
            for iy in (cy - 1, cy, cy + 1):
                for k in grid[(ix % ncell) * ncell + iy % ncell]:
                    _, rk, xk, yk, zk = spheres[k]
                    dx = x - xk
                    dx -= BOX * round(dx / BOX)
                    dy = y - yk
                    dy -= BOX * round(dy / BOX)
                    dz = z - zk
                    reach = (r + rk) * CLEARANCE
                    if dx * dx + dy * dy + dz * dz < reach * reach:
                        return False
        return True

    for kind, r, n in ((1, R_LARGE, N_LARGE), (2, R_SMALL, N_SMALL)):
        lo, hi = Z_BOTTOM0 + r * CLEARANCE, Z_TOP0 - r * CLEARANCE
        tries = 0
        placed = 0
        while placed < n:
            tries += 1
            if tries > MAX_TRIES:
                sys.exit(f"place.py: type {kind}: {placed} of {n} placed in {MAX_TRIES} tries")
            x, y, z = rng.uniform(0.0, BOX), rng.uniform(0.0, BOX), rng.uniform(lo, hi)
            if free(x, y, z, r):
                cx, cy = cell_of(x, y)
                grid[cx * ncell + cy].append(len(spheres))
                spheres.append((kind, r, x, y, z))
                placed += 1
    return spheres


def write(path, spheres, seed):
    zlo = Z_BOTTOM0 - Z_MARGIN
    zhi = Z_TOP0 + 2.0 * AMPLITUDE + Z_MARGIN
    with open(path, "w") as f:
        f.write(f"vlayer parity scene, {N_LARGE} large + {N_SMALL} small, seed {seed}\n\n")
        f.write(f"{len(spheres)} atoms\n2 atom types\n\n")
        f.write(f"0 {BOX!r} xlo xhi\n0 {BOX!r} ylo yhi\n{zlo!r} {zhi!r} zlo zhi\n\n")
        f.write("Atoms # sphere\n\n")
        for i, (kind, r, x, y, z) in enumerate(spheres, 1):
            f.write(f"{i} {kind} {2.0 * r!r} {DENSITY} {x!r} {y!r} {z!r}\n")


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "start.data"
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 4928459
    write(out, place(seed), seed)
