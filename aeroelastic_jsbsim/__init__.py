"""aeroelastic-jsbsim: minimum-state p-transform aeroelastic models coupled to JSBSim.

The method is Winther, Goggin and Dykman's reduced-order aeroelastic model (after
Heimbaugh); ``docs/method.md`` gives it equation by equation, each module's docstrings
cite the section they implement (``docs/method.md §N``), and ``docs/validation.md`` holds
what it is checked against.
"""

from aeroelastic_jsbsim.model.modal import ModalModel, ModelError, load_model

__version__ = "0.1.0"
__all__ = ["ModalModel", "ModelError", "load_model", "__version__"]
