"""The exact linear reference (aeroelastic_jsbsim.method.exact): converged, causal, and what the
reduced-order models are judged against."""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.method.exact import peak_error, rom_time_response, time_response
from aeroelastic_jsbsim.method.freqresp import direct_response
from aeroelastic_jsbsim.method.rfa import build_rfa_rom
from aeroelastic_jsbsim.sources.examples import typical_section

RHO, V = 1.225, 35.0  # the flap section flutters at 68.6 m/s


def _doublet(t, amplitude, start, period, ramp):
    def edge(x):  # C2 ramp: the surface acceleration (inertial feedthrough) is continuous
        x = np.clip(x / ramp, 0.0, 1.0)
        return x - np.sin(2 * np.pi * x) / (2 * np.pi)

    h = 0.5 * period
    return amplitude * (edge(t - start) - 2 * edge(t - start - h) + edge(t - start - 2 * h))


def _one_minus_cosine(t, amplitude, start, length):
    x = (t - start) / length
    return np.where((x > 0) & (x < 1), 0.5 * amplitude * (1 - np.cos(2 * np.pi * x)), 0.0)


@pytest.fixture(scope="module")
def section():
    return typical_section(flap=True)


@pytest.mark.parametrize("kind", ["doublet", "gust"])
def test_reference_is_converged_in_time_step_and_record(section, kind):
    dt, t_end = 0.004, 5.0
    outs = ("leading_edge_acc_Z", "trailing_edge_acc_Z")

    def run(dt, record):
        t = np.arange(0.0, t_end, dt)
        if kind == "doublet":
            u, name = _doublet(t, np.radians(2.0), 0.5, 1.0, 0.25), "flap"
        else:
            u, name = _one_minus_cosine(t, 0.02, 0.5, 0.5), "gust_vertical"
        r = time_response(section, RHO, V, name, u, dt, record)
        return r, np.column_stack([r.output(o) for o in outs])

    r0, y0 = run(dt, 20.0)
    _, y_fine = run(dt / 2, 20.0)
    _, y_long = run(dt, 40.0)
    assert peak_error(y0, y_fine[::2]) < 0.005
    assert peak_error(y0, y_long) < 0.005
    assert r0.energy_above_table < 1e-4
    # causal: nothing before the input starts at 0.5 s
    assert np.max(np.abs(y0[r0.t < 0.45])) < 1e-3 * np.max(np.abs(y0))


def test_reference_is_the_direct_solution_in_steady_state(section):
    """A long sinusoid: the IFFT response settles onto |H(omega)| of the direct solution."""
    dt, w = 0.005, 20.0
    t = np.arange(0.0, 30.0, dt)
    u = 0.01 * np.sin(w * t) * np.clip(t / 2.0, 0.0, 1.0) * np.clip((29.0 - t) / 2.0, 0.0, 1.0)
    r = time_response(section, RHO, V, "flap", u, dt, 120.0)
    h = direct_response(section, RHO, V, "flap", np.array([w]), ["trailing_edge"])[0, 2]
    y = r.output("trailing_edge_acc_Z")[(t > 23.0) & (t < 27.0)]
    assert abs(np.max(np.abs(y)) / (0.01 * abs(h)) - 1.0) < 0.01


def test_rfa_time_response_against_the_reference(section):
    dt = 0.004
    t = np.arange(0.0, 5.0, dt)
    u = _doublet(t, np.radians(2.0), 0.5, 1.0, 0.25)
    ref = time_response(section, RHO, V, "flap", u, dt, 40.0)
    rom, _ = build_rfa_rom(section, RHO, V, "roger", 4)
    y = rom_time_response(rom, "flap", u, dt, 40.0)
    for o in ("leading_edge_acc_Z", "elastic_axis_acc_Z", "trailing_edge_acc_Z"):
        assert peak_error(ref.output(o), y.output(o)) < 0.02, o


def test_bad_input(section):
    with pytest.raises(ValueError, match="record_s"):
        time_response(section, RHO, V, "flap", np.zeros(100), 0.01, 0.5)
    with pytest.raises(KeyError, match="no input named .aileron.; inputs are flap, gust_vertical"):
        time_response(section, RHO, V, "aileron", np.zeros(100), 0.01)
