"""
Von Karman turbulence: the synthesised field against its spectrum
=================================================================

The frozen von Karman field the coupled loop can be fed with (scale L = 2500 ft,
CS-25.341(b)) is synthesised by inverse FFT with exact amplitudes and random phases
(:func:`aeroelastic_jsbsim.gusts.fields.synthesize_von_karman`). Seen at 622 ft/s (flex737 at
Mach 0.6, 20,000 ft), its Welch PSD follows the one-sided von Karman spectrum
(:func:`aeroelastic_jsbsim.gusts.fields.von_karman_psd`) it was drawn from, and its RMS is the
sigma asked for, less the small part of the spectrum beyond the record's ends.
"""

import matplotlib.pyplot as plt
from scipy.signal import welch

from aeroelastic_jsbsim.gusts.fields import synthesize_von_karman, von_karman_psd

velocity_fps, sigma_fps = 622.0, 10.0
field = synthesize_von_karman(length_ft=2.0e6, dx_ft=5.0, sigma=sigma_fps, seed=7)
fs_hz = velocity_fps / 5.0  # samples per second, seen at V
f, pxx = welch(field.velocity, fs=fs_hz, nperseg=2**14)
print(f"RMS {field.velocity.std():.3f} ft/s (asked {sigma_fps}); record {field.x_ft[-1] / velocity_fps:.0f} s")

fig, ax = plt.subplots(figsize=(6.4, 4.2))
ax.loglog(f[1:], pxx[1:], lw=0.8, label="synthesised field (Welch)")
ax.loglog(f[1:], von_karman_psd(f[1:], sigma_fps, velocity_fps), "k", lw=1.5, label="von Karman, L = 2500 ft")
ax.set_xlim(0.01, 30)
ax.set_xlabel("frequency (Hz) at 622 ft/s")
ax.set_ylabel("PSD ((ft/s)^2 / Hz)")
ax.legend()
ax.grid(alpha=0.3, which="both")
ax.set_title(f"Vertical gust, sigma = {sigma_fps:g} ft/s")
fig.tight_layout()
