"""ROM frequency response against the direct solution with the full Q(k) (the paper's Fig. 1-2).

The direct solution interpolates Q(k) at every frequency; the ROM holds each root's
aerodynamics at that root's own frequency. At a lightly damped resonance the resonant root
dominates and its fit is exact there, so the two agree; elsewhere they differ by what the
other roots' frozen aerodynamics contribute.
"""

from __future__ import annotations

import numpy as np

from aeroelastic_jsbsim.method.freqresp import direct_response, rom_response
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.sources.examples import HODGES_PIERCE, strip_aircraft, typical_section


def _errors(h_rom, h_dir):
    return np.abs(np.abs(h_rom) / np.abs(h_dir) - 1), np.abs(np.degrees(np.angle(h_rom / h_dir)))


def test_machinery_exact_for_first_order_aerodynamics():
    """With GAFs exactly first order in k (Q = Q0 + i k Q1) every root's fit is exact at every
    frequency: the ROM response must equal the direct solution to round-off. This checks
    B_hat, C, D, the input ordering and the Jordan block of the fore-aft mode."""
    m = strip_aircraft("symmetric")
    j = 30
    q0, q1 = m.gaf[j].real.copy(), m.gaf[j].imag / m.k[j]
    q0[:, [m.index_of("f"), m.index_of("h")]] = 0.0  # a steady translation makes no force
    c0, c1 = m.control_gaf[j].real, m.control_gaf[j].imag / m.k[j]
    kk = m.k[:, None, None]
    m1 = m.replace(
        gaf=q0 + 1j * kk * q1, control_gaf=c0 + 1j * kk * c1, real_root_k=None, gust_gaf=None, gust_names=()
    )
    rom = build_rom(m1, 1.225, 60.0, axes="mfp")
    outs = [o for o in rom.output_names if o.endswith("_acc_Z")]
    w = np.array([3.0, 30.0, 42.2, 60.0])
    h_rom = rom_response(rom, "elevator", w, outs)
    h_dir = direct_response(m1, 1.225, 60.0, "elevator", w, interpolation="linear")[:, 2::3]
    assert np.max(np.abs(h_rom - h_dir) / np.abs(h_dir)) < 1e-9


def test_typical_section_flap_response_at_resonances():
    """Typical section with Theodorsen's flap at U = 0.5 b w_theta: at each resonance with
    damping ratio < 0.1 the station accelerations that respond there (>= 20 % of the largest)
    are within 2 % and 3 deg of the direct solution.

    The paper's pure form (``static_correction=False``): the bar measures the p-transform's own
    property, exact at its roots. The default's force refit trades some of it for the elastic
    response (pointwise 2.4 % at the plunge resonance, docs/static_correction.md)."""
    s = HODGES_PIERCE
    model = typical_section(flap=True)
    u = 0.5 * s.b * s.omega_theta
    rom = build_rom(model, s.rho, u, interpolation="smooth", static_correction=False)
    outs = [n for n in rom.output_names if n.endswith("_acc_Z")]
    stations = [n[: -len("_acc_Z")] for n in outs]
    checked = 0
    for r in rom.roots:
        if r.imag <= 0 or -r.real / abs(r) >= 0.1:
            continue
        w = np.array([r.imag])
        h_rom = rom_response(rom, "flap", w, outs)[0]
        h_dir = direct_response(model, s.rho, u, "flap", w, stations, "smooth")[0][2::3]
        big = np.abs(h_dir) >= 0.2 * np.abs(h_dir).max()
        mag, ph = _errors(h_rom[big], h_dir[big])
        print(f"\nroot {r.imag / 2 / np.pi:.3f} Hz: |H| error {mag.max():.3%}, phase {ph.max():.2f} deg")
        assert mag.max() < 0.02 and ph.max() < 3.0
        checked += 1
    assert checked == 2
    band = np.linspace(0.3, 1.5, 120) * np.max(rom.roots.imag)
    h_dir = direct_response(model, s.rho, u, "flap", band, stations, "smooth")[:, 2::3]
    h_rom = rom_response(rom, "flap", band, outs)
    mag, ph = _errors(h_rom, h_dir)
    to_peak = np.max(np.abs(h_rom - h_dir), axis=0) / np.max(np.abs(h_dir), axis=0)
    print(
        f"whole band 0.3-1.5 x highest root: worst |H| error {mag.max():.1%}, phase {ph.max():.1f} deg; "
        f"worst error relative to each station's peak {to_peak.max():.2%}"
    )
    # Pointwise the error is large only next to the anti-resonances (|H| -> 0); relative to
    # each station's peak over the band it stays within 6.2 % (measured).
    assert to_peak.max() < 0.07
    assert mag.max() < 0.65
