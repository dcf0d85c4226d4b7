"""Gusts and loads on the linear model: gust fields, the fed gust, the zoned gust response, section loads.

``fields`` (CS-25 discrete gusts, von Karman turbulence, docs/method.md §11), ``feed`` (a known
gust field fed to JSBSim and to every ROM gust input), ``response`` (the zoned ROM against the
exact solution), ``loads`` (force summation at the monitor stations, §12).
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "one_minus_cosine": ".fields",
    "synthesize_von_karman": ".fields",
    "trim_loads": ".loads",
    "load_output_names": ".loads",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
