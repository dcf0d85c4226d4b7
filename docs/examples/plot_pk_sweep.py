"""
p-k flutter sweep: the V-g plot of a typical section
====================================================

The Hodges & Pierce typical section (plunge and pitch, Theodorsen's aerodynamics) swept in
speed with Nastran's p-k method (:func:`aeroelastic_jsbsim.method.flutter.pk_sweep`). Each
mode's root is followed from the in-vacuo roots by eigenvector identity; the damping g crosses
zero at the flutter speed, where the two branches have coalesced in frequency
(``docs/method.md §3``, ``§15``).
"""

import matplotlib.pyplot as plt
import numpy as np

from aeroelastic_jsbsim.method.flutter import pk_sweep
from aeroelastic_jsbsim.sources.examples import typical_section

model = typical_section(n_k=40)
velocities = np.linspace(20.0, 120.0, 41)  # m/s (the section's model is SI)
sweep = pk_sweep(model, 1.225, velocities)  # sea-level density, kg/m^3
flutter = sweep.first_flutter()
print(f"flutter at {flutter.velocity:.2f} m/s, {flutter.frequency_hz:.3f} Hz")

fig, (ax_g, ax_f) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 5.6))
for j, label in enumerate(sweep.labels):
    ax_g.plot(sweep.velocities, sweep.damping_g[:, j], label=label)
    ax_f.plot(sweep.velocities, sweep.frequency_hz[:, j], label=label)
ax_g.axhline(0.0, color="k", lw=0.6)
ax_g.axvline(flutter.velocity, color="r", ls="--", lw=0.8, label="flutter")
ax_g.set_ylabel("damping g")
ax_f.set_ylabel("frequency (Hz)")
ax_f.set_xlabel("true airspeed (m/s)")
ax_g.legend()
ax_g.grid(alpha=0.3)
ax_f.grid(alpha=0.3)
fig.suptitle("p-k sweep, Hodges & Pierce typical section, sea level")
fig.tight_layout()
