"""Where modal models come from: Nastran, the doublet lattice, the beam FE, the built-in examples.

``nastran`` reads a SOL 145 run (OP4/f06 and bulk data), ``nastran_fe`` solves a deck's
structure (bars, beams, masses, rigid elements) for its modes, ``nastran_spline`` carries them to
the boxes, ``nastran_dlm`` builds a model from a deck with the package's doublet lattice (``dlm``,
PanelAero), ``beam`` is the stick-model FE,
``theodorsen``, ``examples`` and ``goland`` are models with an independent truth. Each returns
a :class:`~.modal.ModalModel`; none imports the method.
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "import_nastran": ".nastran",
    "NastranError": ".nastran",
    "dlm_model": ".nastran_dlm",
    "deck_model": ".nastran_dlm",
    "structure_modes": ".nastran_fe",
    "typical_section": ".examples",
    "strip_aircraft": ".examples",
    "goland_wing": ".goland",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
