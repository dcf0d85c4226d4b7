"""The zone-input ROM: one first-order gust input per zone (a test reference, not a product path).

Each zone's GAF referenced at its own leading edge, fitted to first order at each root's
frequency (``gust_<zone>``, ``gust_<zone>_rate``: w_g(t - tau_z)/U and its rate). Causal, but the
first-order fit misrepresents the gust's own frequencies (docs/method.md §11): short gusts come
out high. The product uses the zones' force path (gusts.response.zone_transfer) instead.
"""

from __future__ import annotations

import numpy as np

from aeroelastic_jsbsim.gusts.loads import add_load_outputs
from aeroelastic_jsbsim.gusts.response import GustCase, GustResponse, _check_model, output_names, zone_delays
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.statespace import ReducedOrderModel
from aeroelastic_jsbsim.model.modal import ModalModel


def zoned_model(model: ModalModel) -> ModalModel:
    """The fine-table model whose gust inputs are the zones (vertical gust)."""
    _check_model(model)
    fine = model.fine_model()
    return fine.replace(
        gust_gaf=fine.gust_zone_gaf,
        gust_names=fine.gust_zone_names,
        monitor_gust_gaf=fine.monitor_gust_zone_gaf,
    )


def zoned_rom(
    model: ModalModel, density: float, velocity: float, interpolation: str = "smooth"
) -> ReducedOrderModel:
    """The p-transform ROM (mfp axes) with one gust input per zone and the load outputs."""
    zm = zoned_model(model)
    rom = build_rom(zm, density, velocity, axes="mfp", interpolation=interpolation)
    return add_load_outputs(rom, zm, interpolation) if zm.n_monitors else rom


def rom_gust_response(
    model: ModalModel, rom: ReducedOrderModel, case: GustCase, velocity: float, names=None
) -> GustResponse:
    """Time response of the zoned ROM: zone z driven by w_g(t - tau_z)/U and its rate."""
    from scipy.signal import lsim

    t = case.time
    tau = zone_delays(model, velocity)
    cols, sig = [], []
    for z, zone in enumerate(model.gust_zone_names):
        cols += [rom.input_names.index(f"gust_{zone}"), rom.input_names.index(f"gust_{zone}_rate")]
        sig += [
            case.velocity_at(t, velocity, tau[z]) / velocity,
            case.rate_at(t, velocity, tau[z]) / velocity,
        ]
    names = output_names(model) if names is None else tuple(names)
    rows = [rom.index(o, "output") for o in names]
    _, y, _ = lsim((rom.A, rom.B[:, cols], rom.C[rows], rom.D[np.ix_(rows, cols)]), np.column_stack(sig), t)
    return GustResponse(t, names, np.reshape(y, (t.size, len(rows))))
