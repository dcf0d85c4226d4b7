"""
A Nastran deck's flutter: bah_plane against Nastran's own tables
================================================================

The public MSC Nastran SOL 145 case ``bah_plane`` (a free-free wing and tail, from pyNastran's
repository; ``tests/data/bah_plane``) imported with
:func:`aeroelastic_jsbsim.sources.nastran.import_nastran` (the deck, its QHH matrices in
OUTPUT4 and the eigenvalue table of the f06), then swept with the package's p-k method at
Mach 0.2 and sea-level density. The dots are Nastran's FLUTTER SUMMARY for the same points
(the eight elastic modes; the two rigid-body roots are left out on both sides): the roots
agree, and mode 4 crosses to instability near 394 m/s at 3.18 Hz as Nastran prints.
"""

import csv
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.sources.nastran import import_nastran

try:
    DATA = Path(__file__).resolve().parents[2] / "tests" / "data" / "bah_plane"
except NameError:  # run by sphinx-gallery, from docs/examples
    DATA = Path.cwd().resolve().parents[1] / "tests" / "data" / "bah_plane"

model = import_nastran(DATA / "bah_plane_qhh.bdf", DATA / "bah_plane_qhh.op4", 0.2, f06_path=DATA / "bah_plane_qhh.f06")
rows = [r for r in csv.DictReader(open(DATA / "flutter_summary_f06.csv")) if float(r["mach"]) == 0.2]
points = sorted({int(r["point"]) for r in rows})
velocities = np.array(sorted({float(r["velocity"]) for r in rows}))
sweep = pk_sweep(model, 1.225, velocities)  # kg/m^3 (density ratio 1), m/s
fl = sweep.first_flutter()
print(f"{model.n_modes} modes; first flutter {fl.velocity:.1f} m/s at {fl.frequency_hz:.3f} Hz")

fig, (ax_g, ax_f) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 6.0))
elastic = [j for j in range(model.n_modes) if sweep.frequency_hz[0, j] > 0.5]
for j in elastic:
    (line,) = ax_g.plot(sweep.velocities, sweep.damping_g[:, j], lw=1.2)
    ax_f.plot(sweep.velocities, sweep.frequency_hz[:, j], lw=1.2, color=line.get_color())
for p in points:
    pr = [r for r in rows if int(r["point"]) == p]
    if float(pr[0]["frequency"]) < 0.5:
        continue  # the rigid-body roots (points 1 and 2): left out on both sides
    v = [float(r["velocity"]) for r in pr]
    ax_g.plot(v, [float(r["damping"]) for r in pr], "k.", ms=3)
    ax_f.plot(v, [float(r["frequency"]) for r in pr], "k.", ms=3)
ax_g.plot([], [], "k.", label="Nastran SOL 145 (f06)")
ax_g.plot([], [], "-", color="gray", label="aeroelastic-jsbsim p-k")
ax_g.axhline(0, color="k", lw=0.6)
ax_g.set_ylim(-0.6, 0.3)
ax_f.set_ylim(0, 25)
ax_g.set_ylabel("damping g")
ax_f.set_ylabel("frequency (Hz)")
ax_f.set_xlabel("true airspeed (m/s)")
ax_g.legend(loc="lower left")
for ax in (ax_g, ax_f):
    ax.grid(alpha=0.3)
fig.suptitle("bah_plane, Mach 0.2, sea level: p-k against Nastran")
fig.tight_layout()
