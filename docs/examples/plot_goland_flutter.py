"""
Goland's wing: the classic flutter benchmark
============================================

Goland's clamped uniform wing (bending and torsion by Rayleigh-Ritz, Theodorsen strip
aerodynamics; :func:`aeroelastic_jsbsim.sources.goland.goland_wing`) at sea level. The
published flutter point is 137 m/s at 70.7 rad/s; the p-k sweep finds the torsion branch's
damping crossing zero there.
"""

import matplotlib.pyplot as plt
import numpy as np

from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.sources.goland import goland_wing

model = goland_wing()
velocities = np.linspace(40.0, 180.0, 36)  # m/s
sweep = pk_sweep(model, 1.225, velocities)
fl = sweep.first_flutter()
print(f"flutter {fl.velocity:.1f} m/s, {2 * np.pi * fl.frequency_hz:.1f} rad/s (published: 137 m/s, 70.7 rad/s)")

fig, ax = plt.subplots(figsize=(6.4, 4.0))
for j, label in enumerate(sweep.labels):
    ax.plot(sweep.velocities, sweep.damping_g[:, j], label=label)
ax.axhline(0, color="k", lw=0.6)
ax.axvline(137.0, color="r", ls=":", label="published flutter, 137 m/s")
ax.set_xlabel("true airspeed (m/s)")
ax.set_ylabel("damping g")
ax.set_ylim(-0.4, 0.2)
ax.legend(fontsize=8, loc="upper left", ncol=2)
ax.grid(alpha=0.3)
ax.set_title("Goland wing, sea level")
fig.tight_layout()
