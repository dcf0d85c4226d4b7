"""The coupled flexible aircraft: the ROM's dynamic increments advanced beside each JSBSim frame.

``coupler`` (the frame map, docs/method.md §8), ``simulation`` (:class:`FlexibleSimulation`: trim,
attach, frames, publishing), ``disturbances`` (surface inputs, gusts, turbulence), ``logs`` (the
CSV history), ``loop_loads`` (section loads in the loop, §12), ``checks`` (the coupled
linearization and integration checks).
"""

_PUBLIC = {
    "FlexibleSimulation": ".simulation",
    "Coupler": ".coupler",
    "TrimPoint": ".coupler",
    "InputSignal": ".disturbances",
    "parse_input": ".disturbances",
    "linearize_coupled": ".checks",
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
