"""JSBSim itself: the ``FGFDMExec`` wrapper, trim, property names, and the aircraft XML patched at run time.

``link`` (:class:`JSBSimLink`, trim, mass properties, docs/method.md §9) and ``aircraft_xml``
(the augmented aircraft with its external force and moment, script names). No aeroelastics.
"""

_PUBLIC = {
    "JSBSimLink": ".link",
    "JSBSimLinkError": ".link",
    "TrimResult": ".link",
    "trimmed_mass_properties": ".link",
    "build_augmented_aircraft": ".aircraft_xml",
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
