"""The modal model: the method's input data (docs/method.md §1).

``modal`` holds :class:`ModalModel` (mass, stiffness, damping, the GAF table Q(k), stations,
zones, monitors) and its file format; ``rigid`` the rigid-body kinematics and mass properties
that the structure, the JSBSim link and the coupler share. Nothing here imports the rest of the
package.
"""

_PUBLIC = {
    "ModalModel": ".modal",
    "ModelError": ".modal",
    "load_model": ".modal",
    "RIGID_LABELS": ".modal",
    "MassProperties": ".rigid",
    "rigid_body_modes": ".rigid",
    "skew": ".rigid",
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
