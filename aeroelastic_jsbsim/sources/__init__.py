"""Where modal models come from: Nastran, the doublet lattice, the beam FE, the built-in examples.

``nastran`` reads a SOL 145 run (OP4/f06 and bulk data), ``nastran_dlm`` builds a model from a
deck with the package's doublet lattice (``dlm``, PanelAero), ``beam`` is the stick-model FE,
``theodorsen``, ``examples`` and ``goland`` are models with an independent truth. Each returns
a :class:`~aeroelastic_jsbsim.model.ModalModel`; none imports the method.
"""

_PUBLIC = {
    "import_nastran": ".nastran",
    "NastranError": ".nastran",
    "dlm_model": ".nastran_dlm",
    "typical_section": ".examples",
    "strip_aircraft": ".examples",
    "goland_wing": ".goland",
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
