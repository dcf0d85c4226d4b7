"""Gusts and loads on the linear model: gust fields, the fed gust, the zoned gust response, section loads.

``fields`` (the one gust-field interface, CS-25 discrete gusts, von Karman turbulence of an RMS or
a MIL-F-8785C severity, docs/method.md §11), ``feed`` (a gust field fed to JSBSim and, as the zones'
generalized forces, to the ROM), ``response`` (the zones' force kernel, the exact solution),
``loads`` (force summation at the monitor stations, §12), ``load_parts`` (the exact loads term by
term, free or with a prescribed rigid-body motion). docs/gusts.md.
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "GustField": ".fields",
    "GustSpec": ".fields",
    "OneMinusCosineField": ".fields",
    "SampledField": ".fields",
    "severity_sigma_fps": ".fields",
    "zone_transfer": ".response",
    "one_minus_cosine": ".fields",
    "synthesize_von_karman": ".fields",
    "trim_loads": ".loads",
    "load_output_names": ".loads",
    "exact_load_parts": ".load_parts",
    "rigid_motion_from_states": ".load_parts",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
