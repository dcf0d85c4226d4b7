"""
A CS-25 tuned discrete gust sweep
=================================

The CS-25.341(a) 1-cosine gusts of U_ds = U_ref F_g (H/350)^(1/6) (EAS, turned into TAS) on
the built-in flex737 at 20,000 ft and Mach 0.6, fed from Python into the coupled JSBSim loop
(:func:`aeroelastic_jsbsim.campaigns.gust_loads.gust_cases`), for four gradient lengths H.
``aeroelastic-jsbsim gust-loads flex737`` runs the whole sweep (ten H, up and down) on all
cores; here four upward gusts run one after the other. Short gusts excite the wing's first
bending mode (the tip acceleration peaks there); the CG load factor grows with H.
"""

import tempfile

import matplotlib.pyplot as plt

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns.gust_loads import gust_cases
from aeroelastic_jsbsim.campaigns.maneuvers import run_maneuver

config = load_aircraft_dir("flex737")
out = tempfile.mkdtemp()
cases = [(n, c) for n, c in gust_cases(config, out, gradients_ft=(30, 100, 200, 350)) if n.endswith("_up")]

fig, (ax_n, ax_a) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 5.6))
for name, case in cases:
    res = run_maneuver(case)
    t = res.column("time_s")
    dnz = res.column("nz_cg_g") - res.column("nz_cg_g")[0]
    daz = res.column("az_right_wing_tip_ft_s2") - res.column("az_right_wing_tip_ft_s2")[0]
    label = f"H = {case.gust.gradient_ft:g} ft, U = {case.gust.amplitude_fps:.1f} ft/s"
    print(f"{label}: peak CG dn_z {dnz.max():.3f} g, peak wing-tip da_z {abs(daz).max():.1f} ft/s^2")
    ax_n.plot(t, dnz, label=label)
    ax_a.plot(t, daz)
ax_n.set_ylabel("CG n_z increment (g)")
ax_a.set_ylabel("right wing tip a_z increment\n(ft/s^2, body z down)")
ax_a.set_xlabel("time (s)")
ax_n.legend(fontsize=8)
for ax in (ax_n, ax_a):
    ax.grid(alpha=0.3)
fig.suptitle("flex737, 20,000 ft, Mach 0.6: CS-25 1-cosine gusts (up)")
fig.tight_layout()
