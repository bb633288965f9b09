"""tests/xyz_ase.py -- reads vlayer's extended-XYZ files with ASE itself
(Debian python3-ase), as a user would: every frame of a --dump-every
trajectory, checked against the run that wrote it.

  python3 tests/xyz_ase.py TRAJ FINAL MID MID_STEP SNAPSHOT N LX LY GAP EVERY STEPS

TRAJ the trajectory of a run to STEPS with --dump-every EVERY; FINAL its
final.xyz; MID the final.xyz of a second run of the same scene to MID_STEP
(a multiple of EVERY); SNAPSHOT a TUI snapshot of the same scene (N spheres
in a LX x LY x GAP box [m]). Exits nonzero with the first difference."""
import sys

import ase.io
import numpy as np

traj, final, mid, mid_step, snap = sys.argv[1:6]
n, lx, ly, gap = int(sys.argv[6]), float(sys.argv[7]), float(sys.argv[8]), float(sys.argv[9])
every, steps = int(sys.argv[10]), int(sys.argv[11])
mid_step = int(mid_step)


def check_frame(a, what):
    assert len(a) == n, (what, len(a), n)
    assert set(a.get_chemical_symbols()) == {"Fe"}, (what, set(a.get_chemical_symbols()))
    assert np.allclose(a.cell.array, np.diag([lx, ly, gap]), rtol=0, atol=1e-15), (what, a.cell)
    assert list(a.pbc) == [True, True, False], (what, a.pbc)
    x, y = a.positions[:, 0], a.positions[:, 1]
    assert (x >= 0).all() and (x < lx).all() and (y >= 0).all() and (y < ly).all(), what
    # the kind column tells the sizes apart: L the larger radius, s the smaller
    kind, radius = a.arrays["kind"], a.arrays["radius"]
    assert set(kind) == {"L", "s"}, (what, set(kind))
    assert radius[kind == "L"].min() > radius[kind == "s"].max(), what
    # between the plates: z - the bottom plate's height (Origin) within the gap
    z = a.positions[:, 2] - a.info["Origin"][2]
    assert (z >= radius * 0.9).all() and (z <= gap - radius * 0.9).all(), (what, z.min(), z.max())
    assert sorted(a.arrays["id"]) == list(range(n)), what


def same(a, b, what):
    """the same state: positions, velocities, radii, ids to the bit (both are %.17g)"""
    assert a.info["Step"] == b.info["Step"], (what, a.info["Step"], b.info["Step"])
    for key in ("positions", "velo", "radius", "id", "kind"):
        assert (a.arrays[key] == b.arrays[key]).all(), (what, key)
    assert (a.cell.array == b.cell.array).all(), what


frames = ase.io.read(traj, index=":")
want = list(range(0, steps + 1, every))
got = [f.info["Step"] for f in frames]
assert got == want, ("frame steps", got, want)
for f in frames:
    check_frame(f, "trajectory step %d" % f.info["Step"])
# times follow the steps: one dt apart per step
t = np.array([f.info["Time"] for f in frames])
dt = (t[-1] - t[0]) / (want[-1] - want[0])
assert np.allclose(t, t[0] + dt * np.array(want), rtol=1e-12, atol=0), t
# the last frame is the run's final state, the frame at MID_STEP another run's
last = ase.io.read(final)
check_frame(last, "final.xyz")
same(frames[-1], last, "last frame vs final.xyz")
other = ase.io.read(mid)
same(frames[want.index(mid_step)], other, "frame %d vs a run to step %d" % (mid_step, mid_step))
# the spheres moved between frames (the frames are not copies of one state)
assert not (frames[0].positions == frames[-1].positions).all(), "no motion between frames"
s = ase.io.read(snap)
check_frame(s, "TUI snapshot")
print("xyz_ase: %d frames of %d spheres read by ASE %s; final, step-%d and TUI files agree"
      % (len(frames), n, ase.__version__, mid_step))
