"""Aeroservoelastic loops: JSBSim's flight control system through sensors on the structure.

``fcs_linear`` (the FCS's linear model from its own XML), ``loop`` (the broken loop at a trim
point: frequency response, margins against MIL-F-9490D, critical gain, roots against gain),
``linear_model`` (the coupled linear model exported for control design), docs/ase.md.
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "path_system": ".fcs_linear",
    "components": ".fcs_linear",
    "FCSLinearError": ".fcs_linear",
    "analyse_loop": ".loop",
    "LoopAnalysis": ".loop",
    "coupled_linear_model": ".linear_model",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
