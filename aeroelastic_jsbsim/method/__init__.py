"""The aeroelastic method: from a modal model to the reduced-order state-space model.

In the order of docs/method.md: ``aero`` (GAF interpolation, first-order fit, §2), ``roots`` and
``flutter`` (p-k roots by identity, §3, §15), ``ptransform`` (the minimum-state p-transform,
§4-§6), ``body_axes`` (§5), ``increments`` (quasi-steady part and dynamic increment, §7),
``static_correction`` (§10), ``statespace`` (the ROM object, §16), ``rfa`` (Roger and
minimum-state baselines, §13), ``freqresp`` and ``exact`` (the direct frequency-domain and
time reference, §14). It knows nothing of JSBSim.
"""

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
    "dynamic_increments": ".increments",
    "Aerodynamics": ".aero",
    "GafTable": ".aero",
    "ExtrapolationWarning": ".aero",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name):
    """Import the public names lazily, so that importing one module does not import them all."""
    if name in _PUBLIC:
        import importlib

        value = getattr(importlib.import_module(_PUBLIC[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
