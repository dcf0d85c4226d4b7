"""
The paper's Fig. 3: an elevator doublet, rigid against flexible
===============================================================

The main job (``aeroelastic-jsbsim maneuver flex737``) from Python: the built-in flexible 737
(:func:`aeroelastic_jsbsim.aircraft.config.resolve_aircraft_dir` finds it by name) trimmed
level at 20,000 ft and Mach 0.65, then a +-2 deg elevator doublet of 5 s period from 2.5 s,
flown twice in JSBSim: rigid, and with the p-transform elastic modes coupled frame by frame
(:func:`aeroelastic_jsbsim.campaigns.maneuvers.run_maneuver`). The pitch rate barely moves;
the pilot's load factor carries the wing bending and fuselage modes the doublet's corners
excite.
"""

import matplotlib.pyplot as plt

from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, run_maneuver

flex = run_maneuver(ManeuverCase(aircraft_dir="flex737"))
rigid = run_maneuver(ManeuverCase(aircraft_dir="flex737", rigid=True))
print(flex.notes[0] if flex.notes else "")

fig, axes = plt.subplots(3, 1, sharex=True, figsize=(6.4, 6.4))
for ax, col, label in zip(
    axes,
    ("q_deg_s", "nz_cg_g", "nz_pilot_g"),
    ("pitch rate (deg/s)", "n_z CG (g)", "n_z pilot (g)"),
    strict=True,
):
    ax.plot(rigid.column("time_s"), rigid.column(col), "k--", lw=1, label="rigid")
    ax.plot(flex.column("time_s"), flex.column(col), "b", lw=1, label="flexible")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
axes[0].legend()
axes[-1].set_xlabel("time (s)")
fig.suptitle("flex737, 20,000 ft, Mach 0.65: +-2 deg elevator doublet")
fig.tight_layout()
