"""Runs of many cases and what they produce: manoeuvres, batches on Dask, gust loads, the report, plots.

``maneuvers`` (a case, a manoeuvre, a JSBSim script), ``batch`` (Dask campaigns), ``gust_loads``
(the CS-25 gust sweep), ``report`` (the paper's validation report), ``plotting`` (matplotlib).
"""

_PUBLIC = {
    "ManeuverCase": ".maneuvers",
    "ManeuverResult": ".maneuvers",
    "run_maneuver": ".maneuvers",
    "run_script": ".maneuvers",
    "run_batch": ".batch",
    "compute": ".report",
    "write_report": ".report",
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
