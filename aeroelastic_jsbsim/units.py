"""Units and axes: every conversion between the paper's axes and JSBSim's lives here.

docs/method.md §9. The paper's body and mean-flight-path (MFP) axes are X aft,
Y starboard, Z up; JSBSim's body axes are x forward, y right, z down. Between the two,
u, w, p, r, phi (and x, z components of any vector) change sign; v, q, theta (and y
components) do not. JSBSim's structural frame (x aft, y right, z up, inches) has the
paper's X, Y, Z directions.

JSBSim works in ft, slug, lbf, rad, s. Model files declare ``units`` 'SI' (m, kg, N) or
'US' (ft, slug, lbf).
"""

from __future__ import annotations

import numpy as np

from aeroelastic_jsbsim.errors import InputError

FT_PER_M = 1.0 / 0.3048
M_PER_FT = 0.3048
IN_PER_FT = 12.0
KG_PER_SLUG = 14.593902937206364
N_PER_LBF = 4.4482216152605
KGM3_PER_SLUGFT3 = KG_PER_SLUG / M_PER_FT**3
PA_PER_PSF = N_PER_LBF / M_PER_FT**2
G0_FTPS2 = 32.174048556430446
G0_MPS2 = 9.80665
KT_PER_FPS = 3600.0 / 6076.115485564304
FPS_PER_KT = 1.0 / KT_PER_FPS

# Sign of each component when going from the paper's axes (X aft, Y right, Z up) to
# JSBSim's body axes (x fwd, y right, z down): a rotation of pi about Y.
PAPER_TO_JSBSIM = np.diag([-1.0, 1.0, -1.0])
"""Direction cosine matrix from paper axes to JSBSim body axes (its own inverse)."""

_SIGN = {
    "u": -1.0,
    "v": 1.0,
    "w": -1.0,
    "p": -1.0,
    "q": 1.0,
    "r": -1.0,
    "phi": -1.0,
    "theta": 1.0,
    "psi": -1.0,
}


def paper_to_jsbsim_vector(vec: np.ndarray) -> np.ndarray:
    """Turn paper-axis components of a vector into JSBSim body-axis components.

    Any polar or axial vector (force, moment, velocity, rate, acceleration): the map is a
    rotation of pi about Y, so both kinds transform alike (docs/method.md §9).

    Parameters
    ----------
    vec : array_like, shape (..., 3)
        Components in the paper's axes (X aft, Y starboard, Z up), any unit.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Components in JSBSim body axes (x forward, y right, z down), same unit.

    Examples
    --------
    Aft and up in the paper's axes are JSBSim's -x and -z:

    >>> paper_to_jsbsim_vector([1.0, 2.0, 3.0])
    array([-1.,  2., -3.])
    """
    return np.asarray(vec) @ PAPER_TO_JSBSIM.T


jsbsim_to_paper_vector = paper_to_jsbsim_vector
"""The inverse of :func:`paper_to_jsbsim_vector` (the map is an involution)."""


def sign_paper_to_jsbsim(name: str) -> float:
    """Sign factor of a body-axis state from the paper's axes to JSBSim's (docs/method.md §9).

    Parameters
    ----------
    name : str
        One of ``u v w p q r phi theta psi``.

    Returns
    -------
    float
        +1 or -1: the JSBSim value is the paper value times this factor.

    Raises
    ------
    KeyError
        For any other name.

    Examples
    --------
    >>> sign_paper_to_jsbsim("w"), sign_paper_to_jsbsim("q")
    (-1.0, 1.0)
    """
    return _SIGN[name]


def stability_to_body(alpha_rad: float, beta_rad: float = 0.0) -> np.ndarray:
    """DCM from stability/wind axes aligned with the trim flight path to body axes.

    Both frames in JSBSim's orientation (x forward, z down). A vector with components
    ``v_s`` in the flight-path frame has components ``T @ v_s`` in body axes, where the
    body x axis is pitched up by alpha (and yawed by -beta) from the flight path.

    Parameters
    ----------
    alpha_rad, beta_rad : float
        Angle of attack and sideslip of the body to the flight path (rad).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The orthogonal matrix ``T_bs`` (det +1).

    Examples
    --------
    >>> import numpy as np
    >>> T = stability_to_body(np.radians(5.0))
    >>> bool(np.allclose(T @ T.T, np.eye(3)))
    True
    """
    ca, sa = np.cos(alpha_rad), np.sin(alpha_rad)
    cb, sb = np.cos(beta_rad), np.sin(beta_rad)
    # wind -> body: T_bw = R_y(alpha)^T-ish composition as in Stevens & Lewis, Eq. 2.3-2.
    return np.array(
        [
            [ca * cb, -ca * sb, -sa],
            [sb, cb, 0.0],
            [sa * cb, -sa * sb, ca],
        ]
    )


def si_to_us_length(x_m):
    """Convert lengths from metres to feet.

    Parameters
    ----------
    x_m : array_like
        Lengths (m).

    Returns
    -------
    numpy.ndarray
        The same lengths (ft).

    Examples
    --------
    >>> float(si_to_us_length(0.3048))
    1.0
    """
    return np.asarray(x_m) * FT_PER_M


def us_to_si_length(x_ft):
    """Convert lengths from feet to metres.

    Parameters
    ----------
    x_ft : array_like
        Lengths (ft).

    Returns
    -------
    numpy.ndarray
        The same lengths (m).

    Examples
    --------
    >>> float(us_to_si_length(1000.0))
    304.8
    """
    return np.asarray(x_ft) * M_PER_FT


# ---------------------------------------------------------------------------------------
# JSBSim boundary (docs/method.md §9): stability-axis rotation and paper signs together.
# ---------------------------------------------------------------------------------------

SEC_PER_FRAME_120HZ = 1.0 / 120.0
"""JSBSim's default frame time (s)."""

RAD_PER_DEG = np.pi / 180.0
DEG_PER_RAD = 180.0 / np.pi


def jsbsim_body_to_paper_stability(
    vec_body: np.ndarray, alpha0_rad: float, beta0_rad: float = 0.0
) -> np.ndarray:
    """Turn JSBSim body-axis components into the paper's trim-flight-path components.

    The body is at the trim angle of attack ``alpha0_rad`` (and sideslip ``beta0_rad``) to
    the flight path; the result is ``P @ T_bs.T @ v_b`` with ``T_bs =
    stability_to_body(alpha0, beta0)`` and ``P = PAPER_TO_JSBSIM`` (docs/method.md §9).

    Parameters
    ----------
    vec_body : array_like, shape (..., 3)
        Components in JSBSim body axes (x forward, y right, z down), any unit.
    alpha0_rad, beta0_rad : float
        Trim angle of attack and sideslip (rad).

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Components in the paper's axes (X aft, Y starboard, Z up) aligned with the trim
        flight path, same unit.

    Examples
    --------
    The trim velocity seen in body axes points along the paper's -X (the aircraft flies
    toward -X):

    >>> import numpy as np
    >>> a = np.radians(5.0)
    >>> v = jsbsim_body_to_paper_stability([700 * np.cos(a), 0.0, 700 * np.sin(a)], a)
    >>> np.round(v, 12) + 0.0
    array([-700.,    0.,    0.])
    """
    m = PAPER_TO_JSBSIM @ stability_to_body(alpha0_rad, beta0_rad).T
    return np.asarray(vec_body) @ m.T


def paper_stability_to_jsbsim_body(
    vec_paper: np.ndarray, alpha0_rad: float, beta0_rad: float = 0.0
) -> np.ndarray:
    """Inverse of :func:`jsbsim_body_to_paper_stability` (``T_bs @ P @ v_p``).

    Parameters
    ----------
    vec_paper : array_like, shape (..., 3)
        Components in the paper's trim-flight-path axes (X aft, Y starboard, Z up), any
        unit.
    alpha0_rad, beta0_rad : float
        Trim angle of attack and sideslip (rad).

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Components in JSBSim body axes (x forward, y right, z down), same unit.
    """
    m = stability_to_body(alpha0_rad, beta0_rad) @ PAPER_TO_JSBSIM
    return np.asarray(vec_paper) @ m.T


def body_to_paper_stability_matrix(alpha0_rad: float, beta0_rad: float = 0.0) -> np.ndarray:
    """The matrix of :func:`jsbsim_body_to_paper_stability` (docs/method.md §9).

    Parameters
    ----------
    alpha0_rad, beta0_rad : float
        Trim angle of attack and sideslip (rad).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``P @ T_bs.T``, orthogonal with det +1: paper stability components are this matrix
        times JSBSim body components.
    """
    return PAPER_TO_JSBSIM @ stability_to_body(alpha0_rad, beta0_rad).T


def inertia_jsbsim_to_paper(j_body_slug_ft2: np.ndarray) -> np.ndarray:
    """Inertia matrix in paper axes from JSBSim's body-axis inertia matrix ``J``.

    JSBSim's ``J`` (``fdm.get_mass_balance().get_J()``) is the matrix of ``M = J w_dot``:
    diagonal Ixx, Iyy, Izz and off-diagonal elements ``-integral(x z dm)`` etc. (the
    property ``inertia/ixz-slugs_ft2`` returns that element). ``J_paper = P J P``: the xz
    element keeps its sign, the xy and yz elements change sign.

    Parameters
    ----------
    j_body_slug_ft2 : array_like, shape (3, 3)
        JSBSim's body-axis inertia matrix (slug ft^2).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The inertia matrix in the paper's axes (slug ft^2).
    """
    return PAPER_TO_JSBSIM @ np.asarray(j_body_slug_ft2) @ PAPER_TO_JSBSIM


inertia_paper_to_jsbsim = inertia_jsbsim_to_paper
"""Inverse of :func:`inertia_jsbsim_to_paper` (the same map: P is an involution)."""


def structural_to_body_arm_ft(point_in: np.ndarray, cg_in: np.ndarray) -> np.ndarray:
    """Lever arm in JSBSim body axes from the CG to a point of the structural frame.

    Both points are in JSBSim's structural frame (inches, x aft, y right, z up); the arm is
    ``(-(dx), dy, -(dz)) / 12`` ft, as JSBSim's ``FGMassBalance::StructuralToBody``.

    Parameters
    ----------
    point_in, cg_in : array_like, shape (3,)
        The point and the CG (in, structural frame).

    Returns
    -------
    numpy.ndarray, shape (3,)
        Lever arm (ft, JSBSim body axes: x forward, y right, z down).
    """
    d = (np.asarray(point_in, dtype=float) - np.asarray(cg_in, dtype=float)) / IN_PER_FT
    return d @ PAPER_TO_JSBSIM.T


def structural_to_paper_arm_ft(point_in: np.ndarray, cg_in: np.ndarray) -> np.ndarray:
    """Lever arm in the paper's body axes from the CG to a point of the structural frame.

    Parameters
    ----------
    point_in, cg_in : array_like, shape (3,)
        The point and the CG (in, JSBSim structural frame: x aft, y right, z up).

    Returns
    -------
    numpy.ndarray, shape (3,)
        Lever arm (ft) in the paper's axes (X aft, Y starboard, Z up): the structural
        directions, in feet.
    """
    return (np.asarray(point_in, dtype=float) - np.asarray(cg_in, dtype=float)) / IN_PER_FT


def velocity_scale_to_model(units: str) -> float:
    """Factor turning ft/s (JSBSim) into the model's velocity unit.

    Accelerations of the model are divided by it on the way back to JSBSim.

    Parameters
    ----------
    units : str
        The model's unit system, ``'US'`` or ``'SI'`` (case-insensitive).

    Returns
    -------
    float
        1 for ``'US'``, 0.3048 for ``'SI'``.

    Raises
    ------
    ValueError
        For any other unit system.

    Examples
    --------
    >>> velocity_scale_to_model("SI")
    0.3048
    """
    key = units.upper()
    if key == "US":
        return 1.0
    if key == "SI":
        return M_PER_FT
    raise InputError(f"unknown unit system {units!r}: expected 'US' or 'SI'")


ISA_TROPOPAUSE_FT = 36089.24
"""Altitude of the ISA tropopause (11,000 m geopotential), ft."""


ISA_RHO0_SLUGFT3 = 0.0023769
"""ISA sea-level density (slug/ft^3); multiply :func:`isa_density_ratio` by it for the density."""


def isa_density_ratio(altitude_ft: float) -> float:
    """The density ratio rho / rho0 of the ISA (1976) standard atmosphere (JSBSim's default).

    Troposphere (T = 518.67 R - 0.00356616 R/ft h): (T / T0)^4.2558797; above the tropopause
    (isothermal, 389.97 R, to 65,617 ft) exponential with scale R T / g0 = 20,806 ft.

    Parameters
    ----------
    altitude_ft : float
        Geopotential altitude, -1000 to 65,617 ft.

    Returns
    -------
    float
        The density ratio sigma.

    Examples
    --------
    >>> round(isa_density_ratio(20000.0), 4)
    0.5328
    """
    h = float(altitude_ft)
    if not (-1000.0 <= h <= 65617.0):
        raise InputError(f"altitude_ft {h:g} is outside the ISA model used here (-1000 to 65617 ft)")
    theta = lambda z: 1.0 - 0.00356616 * z / 518.67  # noqa: E731
    if h <= ISA_TROPOPAUSE_FT:
        return theta(h) ** 4.2558797
    scale_ft = 1716.49 * 389.97 / G0_FTPS2
    return theta(ISA_TROPOPAUSE_FT) ** 4.2558797 * float(np.exp(-(h - ISA_TROPOPAUSE_FT) / scale_ft))


def eas_to_tas_fps(eas_fps: float, altitude_ft: float) -> float:
    """True airspeed from equivalent airspeed, TAS = EAS sqrt(rho0 / rho) (ISA), ft/s.

    Parameters
    ----------
    eas_fps : float
        Equivalent airspeed (ft/s).
    altitude_ft : float
        Geopotential altitude (ft), for the ISA density ratio.

    Returns
    -------
    float
        True airspeed (ft/s).

    Examples
    --------
    >>> round(eas_to_tas_fps(10.0, 0.0), 12)
    10.0
    """
    return float(eas_fps) / float(np.sqrt(isa_density_ratio(altitude_ft)))
