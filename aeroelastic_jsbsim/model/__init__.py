"""The modal model: the method's input data (docs/method.md §1).

``modal`` holds :class:`~.ModalModel` (mass, stiffness, damping, the GAF table Q(k), stations,
zones, monitors) and its file format; ``rigid`` the rigid-body kinematics and mass properties
that the structure, the JSBSim link and the coupler share. Nothing here imports the rest of the
package.
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "ModalModel": ".modal",
    "ModelError": ".modal",
    "load_model": ".modal",
    "blend_mach": ".modal",
    "RIGID_LABELS": ".modal",
    "MassProperties": ".rigid",
    "rigid_body_modes": ".rigid",
    "skew": ".rigid",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
