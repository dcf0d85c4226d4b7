"""Is the modal model the aircraft JSBSim flies? Rigid-body mass, CG and inertia compared.

The rigid-body block of a free-free modal model (unit rigid-body modes about the reference
point, docs/method.md §1) holds the aircraft's mass and its inertia about that point: with
e = (f, g, h, phi, theta, psi), mu[f, f] = mu[g, g] = mu[h, h] = m and mu[phi, phi] = I_XX,
mu[theta, theta] = I_YY, mu[psi, psi] = I_ZZ about the reference point; a reference point off
the CG shows as translation-rotation coupling mu[h, theta] = m (x_cg - x_ref) and so on
(X aft, Y starboard, Z up). The diagonal moments of inertia are the same in the paper's axes
and JSBSim's body axes (a rotation of pi about Y); the products are not compared, since the
product of inertia I_xz of a stick model and of a JSBSim table need not agree.

A model built for another aircraft (the 737's modes on JSBSim's 747, say) runs without any
numerical symptom: this check is what stops it. :func:`check_mass` is the check every attach
makes (``FlexibleSimulation.attach``): the model of each Mach of the aircraft folder, and the
TOML's ``[loading]`` values, against JSBSim's mass properties at the trim; beyond the tolerance
the run is refused unless the caller allows it (``--allow-mass-mismatch``), and then the
mismatch is a warning of the run. A model without rigid translation modes (clamped, or
Nastran's 0 Hz modes of unknown direction, ``rigid1, ...``) cannot fly on JSBSim at all:
:class:`NotFreeFlyingError`, never overridden.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.model.modal import UNKNOWN_RIGID, ModalModel

DEFAULT_TOLERANCE = 0.02
"""Relative tolerance on mass and the three moments of inertia, and on the CG as a fraction of
the reference chord (2 %)."""


LOADING_TOLERANCE_LBF = 1.0
"""|JSBSim's tank contents - a mass case's| (lbf) beyond which :func:`check_mass` refuses the run
(JSBSim's engines burn fuel from the tanks as it runs: a trim burns a fraction of a pound)."""


class MassMismatchError(InputError):
    """The model's rigid-body properties differ from JSBSim's beyond the tolerance."""


class NotFreeFlyingError(MassMismatchError):
    """The model has no rigid-body translation modes: it cannot fly on JSBSim.

    Clamped, or its rigid modes are of unknown direction (Nastran's ``rigid1, ...``); refused
    whatever the override.
    """


@dataclass(frozen=True)
class RigidBodyProperties:
    """Mass, CG and the diagonal of the inertia tensor about the CG, in US units.

    Attributes
    ----------
    mass_slug : float
    cg_ft : ndarray, shape (3,)
        CG in JSBSim's structural frame (x aft, y right, z up), ft.
    inertia_slugft2 : ndarray, shape (3,)
        I_xx, I_yy, I_zz about the CG (slug ft^2).
    """

    mass_slug: float
    cg_ft: np.ndarray
    inertia_slugft2: np.ndarray


def _index(model: ModalModel, label: str) -> int | None:
    return model.mode_labels.index(label) if label in model.mode_labels else None


def model_rigid_properties(model: ModalModel, reference_point_ft: np.ndarray) -> RigidBodyProperties:
    """Rigid-body properties held in the modal model's rigid block (docs/method.md §1).

    Parameters
    ----------
    model : ModalModel
        A model with the translation modes f, g or h and the rotations it has; SI or US.
    reference_point_ft : array_like, shape (3,)
        The point the rigid modes are about, JSBSim structural frame (x aft, y right, z up), ft.

    Returns
    -------
    RigidBodyProperties
        Moments of inertia the model does not carry are NaN; the CG is moved from the
        reference point by the translation-rotation coupling terms.

    Raises
    ------
    MassMismatchError
        If the model has no rigid translation mode (a clamped model has no rigid-body mass).

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import strip_aircraft
    >>> p = model_rigid_properties(strip_aircraft("symmetric"), [0.0, 0.0, 0.0])
    >>> p.mass_slug > 0
    True
    """
    scale_m = 1.0 / units.KG_PER_SLUG if model.units == "SI" else 1.0
    scale_l = units.FT_PER_M if model.units == "SI" else 1.0
    mu = np.asarray(model.mass, float)
    trans = [_index(model, c) for c in ("f", "g", "h")]
    present = [i for i in trans if i is not None]
    if not present:
        unknown = [lab for lab in model.mode_labels if UNKNOWN_RIGID.fullmatch(lab)]
        if unknown:
            raise NotFreeFlyingError(
                f"{model.source or 'model'}: modes {', '.join(unknown)} are zero-frequency modes of unknown "
                "direction (Nastran's 0 Hz modes): replace them by unit rigid-body modes f g h phi theta psi "
                "about the CG to fly on JSBSim (docs/howto/nastran-deck.md)"
            )
        raise NotFreeFlyingError(
            f"{model.source or 'model'}: no rigid translation mode (f, g, h): a clamped model "
            "carries no rigid-body mass to compare with JSBSim's and cannot fly on JSBSim"
        )
    mass = float(np.mean([mu[i, i] for i in present]))
    # A unit rotation omega moves a point at r (from the reference) by omega x r, so, e.g.,
    # mu[h, theta] = sum_j m_j e_Z . (e_Y x r_j) = -m (x_cg - x_ref); likewise for the others.
    offset = np.zeros(3)
    pairs = (  # (translation, rotation, axis of the offset, sign): r x omega components
        ("h", "theta", 0, -1.0),
        ("f", "theta", 2, 1.0),
        ("g", "phi", 2, -1.0),
        ("h", "phi", 1, 1.0),
        ("f", "psi", 1, -1.0),
        ("g", "psi", 0, 1.0),
    )
    seen = np.zeros(3, bool)
    for t, r, axis, sign in pairs:
        it, ir = _index(model, t), _index(model, r)
        if it is None or ir is None or seen[axis]:
            continue
        offset[axis] = sign * mu[it, ir] / mass
        seen[axis] = True
    offset = offset * scale_l
    cg = np.asarray(reference_point_ft, float) + offset
    inertia = np.full(3, np.nan)
    for axis, r in enumerate(("phi", "theta", "psi")):
        ir = _index(model, r)
        if ir is not None:
            # about the reference point -> about the CG (parallel axes)
            d2 = float(np.sum(np.delete(offset, axis) ** 2))
            inertia[axis] = mu[ir, ir] * scale_m * scale_l**2 - mass * scale_m * d2
    return RigidBodyProperties(mass_slug=mass * scale_m, cg_ft=cg, inertia_slugft2=inertia)


@dataclass(frozen=True)
class Mismatch:
    """One quantity out of tolerance: its name, the model's value, JSBSim's, and the unit."""

    quantity: str
    model_value: float
    jsbsim_value: float
    unit: str

    def describe(self) -> str:
        """One line: the quantity, the model's value and unit, and JSBSim's.

        Returns
        -------
        str
            ``"mass 3325.66 slug (model) against 17128.6 (JSBSim)"``.
        """
        return (
            f"{self.quantity} {self.model_value:.6g} {self.unit} (model) "
            f"against {self.jsbsim_value:.6g} (JSBSim)"
        )


def compare_rigid_properties(
    model: RigidBodyProperties,
    jsbsim: RigidBodyProperties,
    ref_chord_ft: float,
    tolerance: float = DEFAULT_TOLERANCE,
) -> list[Mismatch]:
    """Quantities that differ by more than ``tolerance``.

    Mass and I_xx, I_yy, I_zz are compared relative to JSBSim's value; each CG coordinate as a
    difference relative to the reference chord. Quantities the model does not carry (NaN) are
    skipped.

    Parameters
    ----------
    model, jsbsim : RigidBodyProperties
    ref_chord_ft : float
        Reference (mean aerodynamic) chord, ft, > 0.
    tolerance : float
        Relative tolerance, > 0.

    Returns
    -------
    list of Mismatch
        Empty when everything agrees.

    Examples
    --------
    >>> a = RigidBodyProperties(100.0, np.zeros(3), np.array([1.0, 2.0, 3.0]))
    >>> b = RigidBodyProperties(103.0, np.zeros(3), np.array([1.0, 2.0, 3.0]))
    >>> [m.quantity for m in compare_rigid_properties(a, b, 10.0)]
    ['mass']
    """
    if not ref_chord_ft > 0 or not tolerance > 0:
        raise ValueError(f"ref_chord_ft and tolerance must be > 0, got {ref_chord_ft!r}, {tolerance!r}")
    out: list[Mismatch] = []
    if abs(model.mass_slug - jsbsim.mass_slug) > tolerance * abs(jsbsim.mass_slug):
        out.append(Mismatch("mass", model.mass_slug, jsbsim.mass_slug, "slug"))
    for name, a, b in zip(("cg_x", "cg_y", "cg_z"), model.cg_ft, jsbsim.cg_ft, strict=True):
        if np.isfinite(a) and abs(a - b) > tolerance * ref_chord_ft:
            out.append(Mismatch(name, a, b, "ft"))
    for name, a, b in zip(("Ixx", "Iyy", "Izz"), model.inertia_slugft2, jsbsim.inertia_slugft2, strict=True):
        if np.isfinite(a) and abs(a - b) > tolerance * abs(b):
            out.append(Mismatch(name, a, b, "slug ft^2"))
    return out


def require_match(
    model: RigidBodyProperties,
    jsbsim: RigidBodyProperties,
    ref_chord_ft: float,
    what: str,
    tolerance: float = DEFAULT_TOLERANCE,
) -> None:
    """Raise :class:`MassMismatchError` (one line naming both values) beyond the tolerance.

    Parameters
    ----------
    model : RigidBodyProperties
        The modal model's rigid-body properties (:func:`model_rigid_properties`).
    jsbsim : RigidBodyProperties
        JSBSim's at the trim (:func:`jsbsim_rigid_properties`).
    ref_chord_ft : float
        The reference chord (ft) the CG differences are relative to.
    what : str
        Names the two sides (e.g. ``"aircraft/flex737 on JSBSim's B747"``).
    tolerance : float
        Largest relative difference accepted (0.02: 2 %).

    Raises
    ------
    MassMismatchError
        Mass, CG or a moment of inertia beyond ``tolerance``.
    """
    bad = compare_rigid_properties(model, jsbsim, ref_chord_ft, tolerance)
    if bad:
        detail = "; ".join(m.describe() for m in bad)
        raise MassMismatchError(
            f"{what}: the model is not the aircraft JSBSim flies (beyond {tolerance:.0%}): {detail}"
        )


def jsbsim_rigid_properties(mp) -> RigidBodyProperties:
    """JSBSim's mass properties as :class:`RigidBodyProperties`.

    Parameters
    ----------
    mp : MassProperties
        From :func:`aeroelastic_jsbsim.jsbsim_io.link.read_mass_properties`: mass (slug), CG
        (inches, structural frame), body-axis J (slug ft^2).

    Returns
    -------
    RigidBodyProperties
        CG in ft (structural frame); the diagonal of J, which is the same in JSBSim's body axes
        and the paper's.
    """
    return RigidBodyProperties(
        mass_slug=float(mp.mass),
        cg_ft=np.asarray(mp.cg, float) / units.IN_PER_FT,
        inertia_slugft2=np.diag(np.asarray(mp.inertia, float)).copy(),
    )


def loading_rigid_properties(loading: dict) -> RigidBodyProperties | None:
    """The aircraft TOML's ``[loading]`` table as :class:`RigidBodyProperties`.

    Parameters
    ----------
    loading : dict
        The parsed table: ``mass_slug``, ``cg_ft`` or ``cg_in``, ``inertia_about_cg_slugft2 =
        {xx, yy, zz}``.

    Returns
    -------
    RigidBodyProperties or None
        None when the table gives no mass; a missing CG or moment is NaN (not compared).
    """
    if not loading or "mass_slug" not in loading:
        return None
    if "cg_ft" in loading:
        cg = np.asarray(loading["cg_ft"], float)
    elif "cg_in" in loading:
        cg = np.asarray(loading["cg_in"], float) / units.IN_PER_FT
    else:
        cg = np.full(3, np.nan)
    j = loading.get("inertia_about_cg_slugft2", {})
    inertia = np.array([float(j.get(k, np.nan)) for k in ("xx", "yy", "zz")])
    if cg.shape != (3,):
        raise InputError(f"[loading] cg: expected 3 values, got {cg.tolist()}")
    return RigidBodyProperties(float(loading["mass_slug"]), cg, inertia)


def relative_differences(
    model: RigidBodyProperties, jsbsim: RigidBodyProperties, ref_chord_ft: float
) -> dict[str, float]:
    """Signed differences, model minus JSBSim, in the measure of the tolerance.

    Mass and Ixx, Iyy, Izz relative to JSBSim's value, each CG coordinate relative to the
    reference chord.

    Parameters
    ----------
    model : RigidBodyProperties
        The modal model's rigid-body properties.
    jsbsim : RigidBodyProperties
        JSBSim's.
    ref_chord_ft : float
        The reference chord (ft).

    Returns
    -------
    dict of str to float
        ``mass``, ``cg_x``, ``cg_y``, ``cg_z``, ``Ixx``, ``Iyy``, ``Izz`` -> signed relative
        difference (NaN where the model has no value).
    """
    out = {"mass": (model.mass_slug - jsbsim.mass_slug) / jsbsim.mass_slug}
    for name, a, b in zip(("cg_x", "cg_y", "cg_z"), model.cg_ft, jsbsim.cg_ft, strict=True):
        out[name] = float((a - b) / ref_chord_ft)
    for name, a, b in zip(("Ixx", "Iyy", "Izz"), model.inertia_slugft2, jsbsim.inertia_slugft2, strict=True):
        out[name] = float((a - b) / b)
    return out


@dataclass(frozen=True)
class MassCheck:
    """The outcome of :func:`check_mass`.

    The sides compared (``"<file>"`` for each model, ``"[loading]"`` for the TOML's table) with
    their :func:`relative_differences`, and the one-line messages of those beyond the tolerance.
    """

    jsbsim: RigidBodyProperties
    ref_chord_ft: float
    tolerance: float
    differences: dict[str, dict[str, float]]
    messages: tuple[str, ...]

    def largest(self) -> dict[str, float]:
        """Largest |relative difference| of each quantity over everything compared.

        Returns
        -------
        dict of str to float
            Quantity -> largest absolute relative difference (NaN when nothing was compared).
        """
        keys = ("mass", "cg_x", "cg_y", "cg_z", "Ixx", "Iyy", "Izz")
        vals = {k: [abs(d[k]) for d in self.differences.values() if np.isfinite(d[k])] for k in keys}
        return {k: max(v) if v else float("nan") for k, v in vals.items()}


def compare_aircraft(
    config,
    jsbsim: RigidBodyProperties,
    tolerance: float = DEFAULT_TOLERANCE,
    ref_chord_ft: float | None = None,
) -> MassCheck:
    """Every model of an aircraft folder, and its ``[loading]``, against JSBSim's properties.

    Parameters
    ----------
    config : aircraft.AircraftConfig
        Its TOML gives ``[reference] point_ft`` (the point the rigid modes are about, ft,
        structural frame) and ``ref_chord_ft`` (the CG tolerance's chord).
    jsbsim : RigidBodyProperties
        JSBSim's (:func:`jsbsim_rigid_properties`).
    tolerance : float
        Relative tolerance (:data:`DEFAULT_TOLERANCE`).
    ref_chord_ft : float, optional
        The chord when the TOML has none (JSBSim's ``metrics/cbarw-ft``).

    Returns
    -------
    MassCheck

    Raises
    ------
    NotFreeFlyingError
        A model has no rigid translation modes.
    ValueError
        The TOML has no ``[reference] point_ft`` or no reference chord.
    """
    from aeroelastic_jsbsim.model.modal import load_model

    ref = config.raw.get("reference", {})
    where = f"{config.folder.name}'s TOML"
    if "point_ft" not in ref:
        raise InputError(
            f"{where}: [reference] point_ft (the point the rigid modes are about, ft) is "
            "missing: the rigid-body check against JSBSim needs it"
        )
    point = np.asarray(ref["point_ft"], float)
    chord = float(ref.get("ref_chord_ft", ref_chord_ft or np.nan))
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise InputError(f"{where}: [reference] point_ft must be 3 finite numbers, got {ref['point_ft']!r}")
    if not chord > 0:
        raise InputError(f"{where}: [reference] ref_chord_ft must be > 0 (the CG tolerance's chord)")
    models = [(path.name, load_model(path)) for _, path in config.models]
    loading = loading_rigid_properties(config.raw.get("loading", {}))
    case = getattr(config, "mass_case", "default")
    what = f"{config.folder.name} mass case {case!r} ({{sides}}) on JSBSim's {config.jsbsim_aircraft}"
    return compare_models(models, point, jsbsim, chord, what, tolerance, loading)


def compare_models(
    models,
    reference_point_ft,
    jsbsim: RigidBodyProperties,
    ref_chord_ft: float,
    what: str,
    tolerance: float = DEFAULT_TOLERANCE,
    loading: RigidBodyProperties | None = None,
) -> MassCheck:
    """Modal models (and a stated loading) against JSBSim's rigid-body properties.

    Parameters
    ----------
    models : sequence of (label, ModalModel)
        Their rigid modes are about ``reference_point_ft`` (ft, structural frame).
    reference_point_ft : array_like, shape (3,)
    jsbsim : RigidBodyProperties
    ref_chord_ft : float
        The CG tolerance's chord, ft.
    what : str
        The messages' subject; ``{sides}`` in it is replaced by the sides out of tolerance.
    tolerance : float
    loading : RigidBodyProperties, optional
        A stated loading (the TOML's ``[loading]``), compared as the side ``"[loading]"``.

    Returns
    -------
    MassCheck
        The same mismatch in several sides is one message.

    Raises
    ------
    NotFreeFlyingError
        A model has no rigid translation modes.
    """
    sides = [(label, model_rigid_properties(m, reference_point_ft)) for label, m in models]
    if loading is not None:
        sides.append(("[loading]", loading))
    chord = float(ref_chord_ft)
    diffs: dict[str, dict[str, float]] = {}
    groups: dict[str, list[str]] = {}  # the same mismatch in several files is said once
    for label, props in sides:
        diffs[label] = relative_differences(props, jsbsim, chord)
        bad = compare_rigid_properties(props, jsbsim, chord, tolerance)
        if bad:
            groups.setdefault("; ".join(m.describe() for m in bad), []).append(label)
    msgs = tuple(
        f"{what.replace('{sides}', _sides(labels))}: the model is not the aircraft JSBSim flies "
        f"(beyond {tolerance:.0%}): {detail}"
        for detail, labels in groups.items()
    )
    return MassCheck(jsbsim, chord, tolerance, diffs, msgs)


def _sides(labels: list[str]) -> str:
    files = [s for s in labels if s != "[loading]"]
    parts = []
    if files:
        parts.append(files[0] if len(files) == 1 else f"{len(files)} model files {files[0]} to {files[-1]}")
    return " and ".join(parts + (["[loading]"] if "[loading]" in labels else []))


def check_mass(config, link, allow: bool = False, tolerance: float = DEFAULT_TOLERANCE) -> list[str]:
    """The attach check: the aircraft folder's models and ``[loading]`` against JSBSim now.

    For a mass case (:func:`~aeroelastic_jsbsim.aircraft.config.with_mass_case`) the models,
    ``[loading]`` and reference point are the case's, JSBSim's tank contents and point masses
    must be the case's loading (whatever ``allow``), and a mismatch names the case.

    Parameters
    ----------
    config : aircraft.AircraftConfig
    link : jsbsim_link.JSBSimLink
        JSBSim at the trim (its current mass properties are compared).
    allow : bool
        Return the mismatches as warnings instead of raising (``--allow-mass-mismatch``).
    tolerance : float
        Mass and Ixx, Iyy, Izz relative to JSBSim's; the CG relative to the reference chord.

    Returns
    -------
    list of str
        One line per side out of tolerance (empty when everything agrees; only with ``allow``).

    Raises
    ------
    MassMismatchError
        Beyond the tolerance without ``allow`` (the first mismatch, one line naming both values).
    NotFreeFlyingError
        A model without rigid translation modes (whatever ``allow``).

    Examples
    --------
    >>> check_mass(load_aircraft_dir("aircraft/flex737"), sim.link)  # doctest: +SKIP
    []
    """
    loading = getattr(config, "loading", None)
    if loading is not None:  # a mass case: JSBSim must fly its loading (tanks, point masses)
        tanks, points = link.loading_lbf()
        want_points = [p.weight_lbf for p in loading.payload]
        if (
            len(tanks) != len(loading.tank_contents_lbf)
            or len(points) < len(want_points)
            or not (
                np.allclose(tanks, loading.tank_contents_lbf, rtol=0, atol=LOADING_TOLERANCE_LBF)
                and np.allclose(points[len(points) - len(want_points) :], want_points, rtol=0, atol=1e-6)
            )
        ):
            raise MassMismatchError(
                f"{config.folder.name} mass case {config.mass_case!r}: JSBSim's loading is tanks "
                f"{[round(t, 1) for t in tanks]} lbf, point masses {[round(p, 1) for p in points]} lbf, "
                f"not the case's {list(loading.tank_contents_lbf)} lbf and {want_points} lbf"
            )
    jsb = jsbsim_rigid_properties(link.mass_properties())
    res = compare_aircraft(config, jsb, tolerance, ref_chord_ft=link.get("metrics/cbarw-ft"))
    if res.messages and not allow:
        raise MassMismatchError(res.messages[0] + " (--allow-mass-mismatch runs it anyway)")
    return [f"{m} (allowed by --allow-mass-mismatch)" for m in res.messages]
