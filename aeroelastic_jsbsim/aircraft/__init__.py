"""Aircraft folders: the TOML and its Mach table of models, the mass check, new-aircraft, the generator.

``config`` (:func:`~.load_aircraft_dir`, the ROM at a flight condition), ``mass_check`` (is the
model the aircraft JSBSim flies?), ``new_aircraft`` (a folder from the user's own model files)
and ``generator`` (a flexible model of any JSBSim aircraft from a spec, docs/generator.md).
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "AircraftConfig": ".config",
    "AircraftConfigError": ".config",
    "ControlSpec": ".config",
    "load_aircraft_dir": ".config",
    "rom_at": ".config",
    "model_at_mach": ".config",
    "mass_case_names": ".config",
    "with_mass_case": ".config",
    "check_mass": ".mass_check",
    "new_aircraft": ".new_aircraft",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
