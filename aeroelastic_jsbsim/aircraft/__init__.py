"""Aircraft folders: the TOML and its Mach table of models, the mass check, new-aircraft, the generator.

``config`` (:func:`load_aircraft_dir`, the ROM at a flight condition), ``mass_check`` (is the
model the aircraft JSBSim flies?), ``new_aircraft`` (a folder from the user's own model files)
and ``generator`` (a flexible model of any JSBSim aircraft from a spec, docs/generator.md).
"""

_PUBLIC = {
    "AircraftConfig": ".config",
    "AircraftConfigError": ".config",
    "ControlSpec": ".config",
    "load_aircraft_dir": ".config",
    "rom_at": ".config",
    "AERO_METHODS": ".config",
    "check_mass": ".mass_check",
    "new_aircraft": ".new_aircraft",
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
