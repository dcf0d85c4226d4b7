"""The lazy public face of a subpackage: its names imported on first use (PEP 562)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping


def lazy_public(package: str, public: Mapping[str, str]) -> tuple[Callable, Callable]:
    """Module ``__getattr__`` and ``__dir__`` that import ``public``'s names on first access.

    Parameters
    ----------
    package : str
        The subpackage's ``__name__``.
    public : Mapping[str, str]
        Public name -> the relative module that defines it (``".ptransform"``).

    Returns
    -------
    tuple of callable
        ``(__getattr__, __dir__)`` for the subpackage's namespace, so that importing one module
        of a subpackage does not import all of them.

    Examples
    --------
    >>> import aeroelastic_jsbsim.method as method
    >>> method.build_rom.__module__
    'aeroelastic_jsbsim.method.ptransform'
    """
    namespace = importlib.import_module(package).__dict__

    def __getattr__(name: str):
        if name in public:
            value = getattr(importlib.import_module(public[name], package), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(public))

    return __getattr__, __dir__
