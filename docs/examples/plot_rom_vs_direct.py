"""
The ROM against the direct frequency response
=============================================

The p-transform ROM of the typical section with a trailing-edge flap, at 50 m/s (below its
flutter speed), against the direct solution of the modal equations with the full Q(k) at every
frequency (the paper's Figs. 1-2 in miniature; ``docs/method.md §14``). Without the static
correction the ROM's near-static gain is off, because the p-transform matches the roots, not
the 0 Hz response; with it (``docs/method.md §10``) the 0 Hz response is exact and the resonances
are unchanged. Above the second resonance both lie above the direct solution: each root's
aerodynamics is exact at its own frequency, not between and beyond them.
"""

import matplotlib.pyplot as plt
import numpy as np

from aeroelastic_jsbsim.method.freqresp import direct_outputs, rom_response
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.sources.examples import typical_section

model = typical_section(n_k=60, flap=True)
density, velocity = 1.225, 50.0  # kg/m^3, m/s
freq_hz = np.linspace(0.05, 8.0, 300)
omegas = 2 * np.pi * freq_hz
outputs = ["pitch"]

direct = direct_outputs(model, density, velocity, "flap", omegas, outputs)[:, 0]
roms = {
    "p-transform": build_rom(model, density, velocity, static_correction=False),
    "p-transform, static correction": build_rom(model, density, velocity, static_correction=True),
}

fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 5.6))
ax_m.semilogy(freq_hz, np.abs(direct), "k", lw=2.5, alpha=0.4, label="direct, full Q(k)")
ax_p.plot(freq_hz, np.degrees(np.angle(direct)), "k", lw=2.5, alpha=0.4)
for (name, rom), style in zip(roms.items(), ("--", "-"), strict=True):
    h = rom_response(rom, "flap", omegas, outputs)[:, 0]
    err = abs(h[0] - direct[0]) / abs(direct[0])
    print(f"{name}: {rom.n_states} states, gain at {freq_hz[0]} Hz off by {100 * err:.2f} %")
    ax_m.semilogy(freq_hz, np.abs(h), style, label=name)
    ax_p.plot(freq_hz, np.degrees(np.angle(h)), style)
ax_m.set_ylabel("|pitch / flap| (rad/rad)")
ax_p.set_ylabel("phase (deg)")
ax_p.set_xlabel("frequency (Hz)")
ax_m.legend(fontsize=8, loc="lower right")
for ax in (ax_m, ax_p):
    ax.grid(alpha=0.3)
fig.suptitle("Flap to pitch at 50 m/s, sea level")
fig.tight_layout()
