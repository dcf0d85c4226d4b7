"""A hand-made increment system for the coupler's tests: the attributes of
``increments.dynamic_increments(rom)`` that the coupler reads (inputs grouped by their names)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SyntheticIncrements:
    """dGA (n, n), dGB (n, m), the rigid and elastic state indices, state and input names."""

    dGA: np.ndarray
    dGB: np.ndarray
    r_idx: np.ndarray
    d_idx: np.ndarray
    state_names: list[str]
    input_names: list[str]
