"""The aeroelastic method: from a modal model to the reduced-order state-space model.

In the order of docs/method.md: ``aero`` (GAF interpolation, first-order fit, §2), ``roots`` and
``flutter`` (p-k roots by identity, §3, §15), ``ptransform`` (the minimum-state p-transform,
§4-§6), ``body_axes`` (§5), ``increments`` (quasi-steady part and dynamic increment, §7),
``static_correction`` (§10), ``statespace`` (the ROM object, §16), ``rfa`` (Roger and
minimum-state baselines, §13), ``methods`` (the methods by name and the one builder by method),
``freqresp`` and ``exact`` (the direct frequency-domain and
time reference, §14). It knows nothing of JSBSim.
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "pk_sweep": ".flutter",
    "ConvergenceError": ".flutter",
    "damping_ratio": ".flutter",
    "build_rom": ".ptransform",
    "independent_roots": ".ptransform",
    "ReducedOrderModel": ".statespace",
    "load_rom": ".statespace",
    "interpolate": ".statespace",
    "build_rfa_rom": ".rfa",
    "AERO_METHODS": ".methods",
    "build_by_method": ".methods",
    "dynamic_increments": ".increments",
    "Aerodynamics": ".aero",
    "GafTable": ".aero",
    "ExtrapolationWarning": ".aero",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
