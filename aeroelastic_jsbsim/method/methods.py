"""The aerodynamic methods by name and the one ROM builder by method (docs/method.md §4-6, §13).

``ptransform`` is the p-transform ROM (:func:`~aeroelastic_jsbsim.method.ptransform.build_rom`,
with the static correction of §10 unless asked otherwise); ``roger`` and ``minimum-state`` are
the RFA baselines (:func:`~aeroelastic_jsbsim.method.rfa.build_rfa_rom`). The command line
(``rom``, ``freqresp``, ``maneuver --aero``), the aircraft folder's Mach table
(:func:`~aeroelastic_jsbsim.aircraft.config.rom_at`) and the report build through
:func:`build_by_method` and name the methods by :data:`AERO_METHODS`.
"""

from __future__ import annotations

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.method.rfa import METHODS as RFA_METHODS
from aeroelastic_jsbsim.model.modal import ModalModel

AERO_METHODS = ("ptransform", *RFA_METHODS)
"""The aerodynamic models, the p-transform first (the default), then the RFA baselines."""

LABELS = {"ptransform": "p-transform", "roger": "Roger", "minimum-state": "minimum-state"}
"""Their names in tables and plots."""


def build_by_method(
    model: ModalModel,
    density: float,
    velocity: float,
    method: str = "ptransform",
    *,
    axes: str = "mfp",
    interpolation: str = "linear",
    n_lags: int | None = None,
    static_correction: bool = True,
):
    """The reduced-order model of one method at one flight condition.

    Parameters
    ----------
    model : ModalModel
        The modal model (units its own).
    density, velocity : float
        Flight condition (kg/m^3 and m/s, or slug/ft^3 and ft/s).
    method : str
        One of :data:`AERO_METHODS`.
    axes : {"mfp", "body"}
        Mean-flight-path or body axes (docs/method.md §3, §5).
    interpolation : {"linear", "smooth"}
        GAF interpolation in k of the p-transform (an RFA fits the table itself).
    n_lags : int, optional
        Lag roots of an RFA (its default when None); not for the p-transform.
    static_correction : bool
        The p-transform's 0 Hz correction (docs/method.md §10, the default); False: the paper's
        pure form. An RFA has none (no effect there).

    Returns
    -------
    (ReducedOrderModel, RationalFit or None)
        The ROM, and the RFA's fit (None for the p-transform).

    Raises
    ------
    InputError
        An unknown method, or lags for the p-transform.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> rom, fit = build_by_method(typical_section(flap=True), 1.225, 30.0, "roger", n_lags=4)
    >>> rom.n_states, fit.n_lag_states
    (12, 8)
    """
    if method not in AERO_METHODS:
        raise InputError(f"aerodynamic method must be one of {', '.join(AERO_METHODS)}, not {method!r}")
    if method == "ptransform":
        if n_lags is not None:
            raise InputError("lags apply to the RFA models (roger, minimum-state), not the p-transform")
        from aeroelastic_jsbsim.method.ptransform import build_rom

        rom = build_rom(model, density, velocity, axes, interpolation, static_correction=static_correction)
        return rom, None
    from aeroelastic_jsbsim.method.rfa import build_rfa_rom

    return build_rfa_rom(model, density, velocity, method, n_lags, axes=axes)


__all__ = ["AERO_METHODS", "LABELS", "build_by_method"]
