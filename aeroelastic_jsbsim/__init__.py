"""aeroelastic-jsbsim: minimum-state p-transform aeroelastic models coupled to JSBSim.

The method is Winther, Goggin and Dykman's reduced-order aeroelastic model (after
Heimbaugh); ``METHOD.md`` gives it equation by equation, and each module's docstrings cite
the section they implement.
"""

from .modal import ModalModel, ModelError, load_model

__version__ = "0.1.0"
__all__ = ["ModalModel", "ModelError", "load_model", "__version__"]
