"""Gusts and loads on the linear model: gust fields, the fed gust, the zoned gust response, section loads.

``fields`` (CS-25 discrete gusts, von Karman turbulence, docs/method.md §11), ``feed`` (a known
gust field fed to JSBSim and to every ROM gust input), ``response`` (the zoned ROM against the
exact solution), ``loads`` (force summation at the monitor stations, §12).
"""

_PUBLIC = {
    "one_minus_cosine": ".fields",
    "synthesize_von_karman": ".fields",
    "trim_loads": ".loads",
    "load_output_names": ".loads",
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
