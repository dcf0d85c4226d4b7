"""Rigid-body kinematics and mass properties shared by the structure, JSBSim and the coupler.

The six rigid-body unit motions of a set of points about a reference point, the cross-product
matrix, and the mass, CG and inertia tensor of a body (docs/method.md §1). Axes are the caller's
(the paper's X aft, Y starboard, Z up where the motions are labelled f g h phi theta psi).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.model.modal import RIGID_LABELS

RIGID_ORDER = RIGID_LABELS
"""Order of the rigid-body unit motions returned by :func:`rigid_body_modes` (the model's
``modal.RIGID_LABELS``)."""


@dataclass(frozen=True)
class MassProperties:
    """Total mass, centre of gravity and inertia tensor about the CG.

    Attributes
    ----------
    mass : float
        Total mass (slug, or the caller's mass unit).
    cg : numpy.ndarray, shape (3,)
        Centre of gravity (length, global axes).
    inertia : numpy.ndarray, shape (3, 3)
        Inertia about the CG (mass length^2) in tensor form (diagonal = moments,
        off-diagonal = minus the products).
    """

    mass: float
    cg: np.ndarray
    inertia: np.ndarray


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: skew(a) @ b = a x b.

    Parameters
    ----------
    v : array_like, shape (3,)
        The vector a.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The antisymmetric matrix of a.

    Examples
    --------
    >>> skew([1.0, 0.0, 0.0]) @ [0.0, 1.0, 0.0]
    array([0., 0., 1.])
    """
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rigid_body_modes(xyz: np.ndarray, ref_point: np.ndarray) -> np.ndarray:
    """(ndof, 6) rigid-body unit motions about ``ref_point`` (docs/method.md §1).

    Columns in :data:`RIGID_ORDER`: unit translations along X, Y, Z, then unit rotations
    about X, Y, Z through the reference point (node translation theta x (r - ref)).

    Parameters
    ----------
    xyz : numpy.ndarray, shape (nn, 3)
        Node positions (length).
    ref_point : array_like, shape (3,)
        The reference point, usually the CG (length).

    Returns
    -------
    numpy.ndarray, shape (6 nn, 6)
        The unit motions (length per unit translation, length per rad, rad per rad).
    """
    nn = xyz.shape[0]
    Phi = np.zeros((6 * nn, 6))
    rel = xyz - np.asarray(ref_point, float)
    for i in range(nn):
        d = 6 * i
        Phi[d : d + 3, :3] = np.eye(3)
        Phi[d : d + 3, 3:] = -skew(rel[i])
        Phi[d + 3 : d + 6, 3:] = np.eye(3)
    return Phi
