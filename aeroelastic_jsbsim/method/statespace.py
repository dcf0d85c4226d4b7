"""The reduced-order model as a state-space object (docs/method.md §6, §16).

    z_dot = A z + B delta,        y = C z + D delta  [+ D_rate delta_dot + D_accel delta_ddot]

:class:`ReducedOrderModel` holds A, B, C, D with named states, inputs and outputs, and the
input groups stored explicitly: every input column has a derivative order (0 for a static
input: a surface deflection, rad, or a gust angle w_g/U; 1 for its rate; 2 for its
acceleration) and the column of the static input it derives from. Nothing is inferred from
the names, so a control may be called anything (``x_rate`` included).

The p-transform ROM (docs/method.md §4-6) takes the rates and accelerations of the surfaces
as inputs of their own. :meth:`ReducedOrderModel.to_static_inputs` removes them by the change
of variables (docs/method.md §16)

    z = eta + E1 u + E2 u_dot,     E2 = B2,   E1 = B1 + A B2,
    eta_dot = A eta + (B0 + A B1 + A^2 B2) u,
    y = C eta + (D0 + C E1) u + (D1 + C E2) u_dot + D2 u_ddot,

with B0, B1, B2 (D0, D1, D2) the columns of u, u_dot, u_ddot. The output terms in u_dot and
u_ddot do not vanish in general: the station accelerations hold the surfaces' inertia
(D2 = Phi_s S B2) and the p-transform's B has small rows on the displacement states, so the
static-input model keeps them as ``D_rate`` and ``D_accel``: its frequency response is the
full model's exactly, and :meth:`ReducedOrderModel.to_scipy` refuses to drop them silently.

Files: :meth:`ReducedOrderModel.save` writes ``.npz`` (every field) or MATLAB ``.mat``
(scipy.io.savemat: the same fields; index arrays are 0-based), atomically;
:func:`load_rom` reads either back. :func:`interpolate` blends two ROMs of one layout (the
Mach table) into a consistent model.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from aeroelastic_jsbsim.errors import InputError, InputKeyError

INPUT_KINDS = ("control", "gust")
ROM_SUFFIXES = (".npz", ".mat")
FILE_FORMAT_VERSION = 1

# Fields written to a file: (name, kind). Kinds: "array" (numeric), "names" (tuple of str),
# "str", "float". Optional fields (None allowed) are listed in _OPTIONAL.
_FIELDS = (
    ("A", "array"),
    ("B", "array"),
    ("C", "array"),
    ("D", "array"),
    ("state_names", "names"),
    ("input_names", "names"),
    ("output_names", "names"),
    ("axes", "str"),
    ("density", "float"),
    ("velocity", "float"),
    ("mach", "float"),
    ("units", "str"),
    ("roots", "array"),
    ("input_order", "array"),
    ("input_base", "array"),
    ("input_kinds", "names"),
    ("rigid_states", "array"),
    ("elastic_states", "array"),
    ("block_sizes", "array"),
    ("fit_omegas", "array"),
    ("T_hat", "array"),
    ("A_hat", "array"),
    ("B_hat", "array"),
    ("offdiagonal_coupling", "array"),
    ("D_rate", "array"),
    ("D_accel", "array"),
    ("filter_states", "array"),
)
_OPTIONAL = (
    "block_sizes",
    "fit_omegas",
    "T_hat",
    "A_hat",
    "B_hat",
    "offdiagonal_coupling",
    "D_rate",
    "D_accel",
)
_INT_FIELDS = ("input_order", "input_base", "rigid_states", "elastic_states", "block_sizes", "filter_states")
_COMPLEX_FIELDS = ("roots",)


class RomFileError(InputError):
    """A ROM file is missing, unreadable or malformed; the message names the file and the array."""


class InputGroup(NamedTuple):
    """One static input and the columns of its derivatives (docs/method.md §16).

    Attributes
    ----------
    name : str
        Name of the static input (a control, or ``gust_<g>``).
    kind : str
        ``"control"`` (surface deflection, rad) or ``"gust"`` (gust angle w_g/U, rad).
    col : int
        Its column of B and D.
    col_rate, col_accel : int or None
        Columns of its first and second time derivatives (rad/s, rad/s^2), if the model
        takes them.

    The field names are those of the coupler's ``InputChannel``.
    """

    name: str
    kind: str
    col: int
    col_rate: int | None
    col_accel: int | None


class InputLayout(NamedTuple):
    """Names and explicit groups of the input vector of a modal model's ROM (docs/method.md §16).

    Attributes
    ----------
    names : tuple of str
        The m input names.
    order : numpy.ndarray of int, shape (m,)
        Derivative order of each input: 0 static, 1 rate, 2 acceleration.
    base : numpy.ndarray of int, shape (m,)
        Column of the static input each input is a derivative of (itself for order 0).
    kinds : tuple of str
        ``"control"`` or ``"gust"`` per input.
    """

    names: tuple[str, ...]
    order: np.ndarray
    base: np.ndarray
    kinds: tuple[str, ...]


def input_layout(model, gust_accel: bool = False) -> InputLayout:
    """Name and group the input vector delta of the ROM of ``model`` (docs/method.md §3, §16).

    Per control ``c``: ``c`` (rad), ``c_rate`` (rad/s), ``c_accel`` (rad/s^2); per gust ``g``:
    ``gust_g`` (w_g/U) and ``gust_g_rate`` (1/s), in the order of the columns of B.

    Parameters
    ----------
    model : ModalModel
        Uses ``control_names`` and ``gust_names``.
    gust_accel : bool
        Also ``gust_g_accel`` (1/s^2) per gust: the RFA models keep the gust columns' apparent
        mass A2, which that acceleration drives (docs/method.md §13).

    Returns
    -------
    InputLayout
        ``names`` (n_inputs,), ``order`` (n_inputs,) int derivative order 0/1/2, ``base``
        (n_inputs,) int column of the static input each one derives from, ``kinds``.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> lay = input_layout(typical_section(flap=True))
    >>> lay.names
    ('flap', 'flap_rate', 'flap_accel', 'gust_vertical', 'gust_vertical_rate')
    >>> lay.order.tolist(), lay.base.tolist()
    ([0, 1, 2, 0, 1], [0, 0, 0, 3, 3])
    """
    names: list[str] = []
    order: list[int] = []
    base: list[int] = []
    kinds: list[str] = []
    signals = [(c, "control", ("", "_rate", "_accel")) for c in model.control_names]
    gust_suffixes = ("", "_rate", "_accel") if gust_accel else ("", "_rate")
    signals += [(f"gust_{g}", "gust", gust_suffixes) for g in model.gust_names]
    for name, kind, suffixes in signals:
        col = len(names)
        for k, suffix in enumerate(suffixes):
            names.append(name + suffix)
            order.append(k)
            base.append(col)
            kinds.append(kind)
    return InputLayout(tuple(names), np.array(order, int), np.array(base, int), tuple(kinds))


def output_rows(model, n_states: int, n_inputs: int, disp_rows, C_acc=None, D_acc=None):
    """The ROM's output rows (docs/method.md §6), the same for every method.

    The elastic displacements first (the states at ``disp_rows``, named by the elastic modes'
    labels, no feedthrough), then, when the model has stations, their accelerations
    ``C_acc z + D_acc delta`` in paper axes, named ``<station>_acc_X``, ``_Y``, ``_Z``.

    Parameters
    ----------
    model : ModalModel
        The model (its elastic modes and stations).
    n_states, n_inputs : int
        The ROM's sizes.
    disp_rows : sequence of int
        The state of each elastic mode's displacement, in ``model.elastic_indices`` order.
    C_acc, D_acc : numpy.ndarray, shape (3 n_stations, n_states), (3 n_stations, n_inputs)
        The station-acceleration rows (needed when the model has stations).

    Returns
    -------
    (C, D, names)
        C (p, n_states), D (p, n_inputs) and the p output names.

    Examples
    --------
    >>> import numpy as np
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> m = typical_section()
    >>> C, D, names = output_rows(m, 4, 1, [2, 3], np.zeros((3 * len(m.station_names), 4)),
    ...                           np.zeros((3 * len(m.station_names), 1)))
    >>> names[:2], C[:2].tolist()
    (('plunge', 'pitch'), [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    """
    disp = np.asarray(disp_rows, int)
    C_rows = [np.eye(n_states)[disp]]
    D_rows = [np.zeros((disp.size, n_inputs))]
    names = [model.mode_labels[i] for i in model.elastic_indices]
    if model.station_names:
        C_rows.append(np.asarray(C_acc, float))
        D_rows.append(np.asarray(D_acc, float))
        names += [f"{s}_acc_{ax}" for s in model.station_names for ax in "XYZ"]
    return np.vstack(C_rows), np.vstack(D_rows), tuple(names)


@dataclass(eq=False)  # arrays: compare fields explicitly
class ReducedOrderModel:
    """State-space model z_dot = A z + B delta, y = C z + D delta (docs/method.md §6, §16).

    Units are the model's own (SI or US), angles in radians, time in seconds. States and
    inputs are perturbations from the reference flight condition.

    Attributes
    ----------
    A : (n, n) float
        State matrix (1/s).
    B : (n, m) float
        Input matrix.
    C : (p, n) float
        Output matrix.
    D : (p, m) float
        Direct feedthrough.
    state_names, input_names, output_names : tuple of str
        Labels of z, delta and y. Inputs of a p-transform ROM: ``<c>``, ``<c>_rate``,
        ``<c>_accel`` per control (rad, rad/s, rad/s^2), ``gust_<g>``, ``gust_<g>_rate`` per
        gust (w_g/U, its rate). Outputs: elastic displacements ``<mode>``, then station
        accelerations ``<station>_acc_X|Y|Z`` in the paper's axes (X aft, Y starboard, Z up;
        what an accelerometer reads, less gravity).
    axes : str
        ``"mfp"`` or ``"body"``.
    density, velocity, mach : float
        Flight condition (kg/m^3 or slug/ft^3; m/s or ft/s).
    units : str
        ``"SI"`` or ``"US"``.
    roots : (n_roots,) complex
        Eigenvalues of A with Im >= 0 (one per conjugate pair), 1/s. For a p-transform ROM
        the converged roots, one per block, in block order.
    input_order : (m,) int
        Derivative order of each input: 0 static (deflection, gust angle), 1 rate, 2 accel.
    input_base : (m,) int
        Column of the static input each input is (a derivative of); itself for order 0.
    input_kinds : tuple of str
        ``"control"`` or ``"gust"`` per input.
    rigid_states, elastic_states : (n_R,), (n_D,) int
        Indices into the state vector (body axes; in MFP axes the rigid-body modes' rates
        and displacements).
    block_sizes : (n_roots,) int or None
        p-transform blocks: 2 for a complex pair, 1 for a real root.
    fit_omegas : (n_roots,) float or None
        Fit frequency of each block (rad/s).
    T_hat, A_hat, B_hat : (n, n), (n, n), (n, m) float or None
        The p-transform (docs/method.md §4, Eq. 10-11): A = T_hat A_hat T_hat^-1,
        B = T_hat B_hat.
    offdiagonal_coupling : (n_roots,) float or None
        Per block, the scale-free size of the coupling the p-transform neglects.
    D_rate, D_accel : (p, m) float or None
        Feedthrough of the inputs' first and second derivatives (only a model made by
        :meth:`to_static_inputs` carries them).
    filter_states : (n_f,) int
        Input-filter states of the static correction (docs/method.md §10), the last n_f states:
        neither rigid nor elastic, their poles are no aeroelastic roots, and T_hat, A_hat, B_hat
        cover the other n - n_f states only. Empty with ``build_rom(..., static_correction=False)``.

    Fields that do not belong to a model (the p-transform of an interpolated one) are None.
    """

    A: np.ndarray = field(repr=False)
    B: np.ndarray = field(repr=False)
    C: np.ndarray = field(repr=False)
    D: np.ndarray = field(repr=False)
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    axes: str
    density: float
    velocity: float
    mach: float
    units: str
    roots: np.ndarray = field(repr=False)
    input_order: np.ndarray = field(repr=False)
    input_base: np.ndarray = field(repr=False)
    input_kinds: tuple[str, ...] = field(repr=False)
    rigid_states: np.ndarray = field(repr=False)
    elastic_states: np.ndarray = field(repr=False)
    block_sizes: np.ndarray | None = field(default=None, repr=False)
    fit_omegas: np.ndarray | None = field(default=None, repr=False)
    T_hat: np.ndarray | None = field(default=None, repr=False)
    A_hat: np.ndarray | None = field(default=None, repr=False)
    B_hat: np.ndarray | None = field(default=None, repr=False)
    offdiagonal_coupling: np.ndarray | None = field(default=None, repr=False)
    D_rate: np.ndarray | None = field(default=None, repr=False)
    D_accel: np.ndarray | None = field(default=None, repr=False)
    filter_states: np.ndarray = field(default_factory=lambda: np.zeros(0, int), repr=False)

    def __post_init__(self) -> None:
        """Normalise the name tuples and index arrays, then check shapes and input groups."""
        self.state_names = tuple(str(s) for s in self.state_names)
        self.input_names = tuple(str(s) for s in self.input_names)
        self.output_names = tuple(str(s) for s in self.output_names)
        self.input_kinds = tuple(str(s) for s in self.input_kinds)
        self.input_order = np.asarray(self.input_order, dtype=int).reshape(-1)
        self.input_base = np.asarray(self.input_base, dtype=int).reshape(-1)
        self.rigid_states = np.asarray(self.rigid_states, dtype=int).reshape(-1)
        self.elastic_states = np.asarray(self.elastic_states, dtype=int).reshape(-1)
        self.filter_states = np.asarray(self.filter_states, dtype=int).reshape(-1)
        self.roots = np.asarray(self.roots, dtype=complex).reshape(-1)
        _validate(self)

    # -- sizes and names -------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        """Number of states n."""
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of inputs m (static and dynamic)."""
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        """Number of outputs p."""
        return self.C.shape[0]

    @property
    def qbar(self) -> float:
        """Dynamic pressure 0.5 rho U^2 (Pa or psf)."""
        return 0.5 * self.density * self.velocity**2

    @property
    def max_offdiagonal_coupling(self) -> float:
        """Largest neglected p-transform coupling (nan when the model carries none)."""
        c = self.offdiagonal_coupling
        if c is None:
            return float("nan")
        return float(np.max(c)) if c.size else 0.0

    @property
    def static_inputs(self) -> np.ndarray:
        """Columns of the static inputs (order 0: deflections, gust angles), int array."""
        return np.flatnonzero(self.input_order == 0)

    @property
    def dynamic_inputs(self) -> np.ndarray:
        """Columns of the input derivatives (order 1 and 2), int array."""
        return np.flatnonzero(self.input_order > 0)

    def input_derivatives(self) -> tuple[InputGroup, ...]:
        """Per static input, its column and those of its rate and acceleration.

        Returns
        -------
        tuple of InputGroup
            In the order of the static inputs (docs/method.md §16).

        Examples
        --------
        >>> from aeroelastic_jsbsim.sources.examples import typical_section
        >>> from aeroelastic_jsbsim.method.ptransform import build_rom
        >>> rom = build_rom(typical_section(flap=True), 1.225, 30.0)
        >>> [(g.name, g.col, g.col_rate, g.col_accel) for g in rom.input_derivatives()]
        [('flap', 0, 1, 2), ('gust_vertical', 3, 4, None)]
        """
        # one pass over the inputs (a scan per static input made this O(n_inputs^2): 0.07 s of a
        # 26-mode force-path build, whose static correction asks for it once per static input)
        cols: dict[int, dict[int, int]] = {}
        for k, (o, j) in enumerate(zip(self.input_order.tolist(), self.input_base.tolist(), strict=True)):
            cols.setdefault(j, {})[o] = k
        return tuple(
            InputGroup(self.input_names[j], self.input_kinds[j], int(j), cols[j].get(1), cols[j].get(2))
            for j in self.static_inputs.tolist()
        )

    def index(self, name: str, kind: str = "state") -> int:
        """Position of a state, input or output by name.

        Parameters
        ----------
        name : str
            The signal's name.
        kind : {"state", "input", "output"}
            Which name list to search.

        Returns
        -------
        int
            Its index into z, delta or y.

        Raises
        ------
        KeyError
            Naming the signal and the choices, when there is none of that name.
        """
        names = {"state": self.state_names, "input": self.input_names, "output": self.output_names}[kind]
        try:
            return names.index(name)
        except ValueError:
            raise InputKeyError(f"no {kind} named {name!r}; {kind}s are {', '.join(names)}") from None

    # -- roots ------------------------------------------------------------------------------
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A, all of them (conjugates included).

        Returns
        -------
        numpy.ndarray of complex, shape (n,)
            The eigenvalues (1/s).
        """
        return np.linalg.eigvals(self.A)

    def root_error(self) -> float:
        """Largest relative distance from each root to the nearest eigenvalue of A.

        Returns
        -------
        float
            max over ``roots`` of |root - nearest eigenvalue| / max(|root|, 1e-3 max |root|);
            0 without roots.
        """
        eig = self.eigenvalues()
        scale = max(1.0, float(np.max(np.abs(self.roots)))) if self.roots.size else 1.0
        errs = [np.min(np.abs(eig - r)) / max(abs(r), 1e-3 * scale) for r in self.roots]
        return float(max(errs)) if errs else 0.0

    # -- transforms -------------------------------------------------------------------------
    def to_static_inputs(self) -> ReducedOrderModel:
        """Return the equivalent model whose only inputs are the static ones (docs/method.md §16).

        Change of variables z = eta + (B1 + A B2) u + B2 u_dot (u: the static inputs, B1, B2
        the columns of their rates and accelerations): eta_dot = A eta + (B0 + A B1 + A^2 B2) u,
        y = C eta + (D0 + C (B1 + A B2)) u + D_rate u_dot + D_accel u_ddot with
        D_rate = D1 + C B2 and D_accel = D2. The states eta are z less the input terms
        (eta = z when the inputs and their rates are zero, as at trim); the outputs include
        those terms. A, the roots and the p-transform T_hat, A_hat are unchanged; B_hat
        follows (T_hat B_hat = B).

        Returns
        -------
        ReducedOrderModel
            Inputs: the static inputs (m_s of them); B (n, m_s), D, D_rate, D_accel (p, m_s).

        Examples
        --------
        >>> import numpy as np
        >>> from aeroelastic_jsbsim.sources.examples import typical_section
        >>> from aeroelastic_jsbsim.method.ptransform import build_rom
        >>> rom = build_rom(typical_section(flap=True), 1.225, 30.0)
        >>> st = rom.to_static_inputs()
        >>> st.input_names
        ('flap', 'gust_vertical')
        >>> w = np.array([5.0, 20.0])
        >>> bool(np.allclose(st.frequency_response("flap", w), rom.frequency_response("flap", w)))
        True
        """
        if self.dynamic_inputs.size == 0:
            return dataclasses.replace(self)
        if self.D_rate is not None or self.D_accel is not None:
            raise ValueError("the ROM has both input-derivative inputs and D_rate/D_accel feedthrough")
        s = self.static_inputs
        n, ms = self.n_states, s.size
        B1, B2 = np.zeros((n, ms)), np.zeros((n, ms))
        D1, D2 = np.zeros((self.n_outputs, ms)), np.zeros((self.n_outputs, ms))
        Bh1 = Bh2 = None
        if self.B_hat is not None and self.A_hat is not None:
            nh = self.B_hat.shape[0]  # the aeroelastic states (no static-filter states)
            Bh1, Bh2 = np.zeros((nh, ms)), np.zeros((nh, ms))
        pos = {int(j): k for k, j in enumerate(s)}
        for j in self.dynamic_inputs:
            k, o = pos[int(self.input_base[j])], int(self.input_order[j])
            (B1 if o == 1 else B2)[:, k] = self.B[:, j]
            (D1 if o == 1 else D2)[:, k] = self.D[:, j]
            if Bh1 is not None:
                (Bh1 if o == 1 else Bh2)[:, k] = self.B_hat[:, j]
        E1 = B1 + self.A @ B2
        B_hat = None
        if Bh1 is not None:
            B_hat = self.B_hat[:, s] + self.A_hat @ (Bh1 + self.A_hat @ Bh2)
        return dataclasses.replace(
            self,
            B=self.B[:, s] + self.A @ E1,
            D=self.D[:, s] + self.C @ E1,
            input_names=tuple(self.input_names[j] for j in s),
            input_order=np.zeros(ms, int),
            input_base=np.arange(ms),
            input_kinds=tuple(self.input_kinds[j] for j in s),
            B_hat=B_hat,
            D_rate=D1 + self.C @ B2,
            D_accel=D2,
        )

    def frequency_response(self, input: str, omegas, outputs=None) -> np.ndarray:
        """Response of ``outputs`` to the static input ``input`` (docs/method.md §16).

        H(i omega) = C (i omega I - A)^-1 b(i omega) + d(i omega), with b(s) = B0 + s B1 +
        s^2 B2 over the input's own column and those of its rate and acceleration (and
        likewise d from D, plus s D_rate + s^2 D_accel when the model carries them).

        Parameters
        ----------
        input : str
            Name of a static input (a control, per rad, or ``gust_<g>``, per unit w_g/U).
        omegas : (n_omega,) float
            Circular frequencies, rad/s.
        outputs : sequence of str, optional
            Output names (default: all).

        Returns
        -------
        (n_omega, n_outputs) complex
            Output per unit input (model units).

        Examples
        --------
        >>> from aeroelastic_jsbsim.sources.examples import typical_section
        >>> from aeroelastic_jsbsim.method.ptransform import build_rom
        >>> rom = build_rom(typical_section(flap=True), 1.225, 30.0)
        >>> rom.frequency_response("flap", [1.0, 10.0], ["pitch"]).shape
        (2, 1)
        """
        j = self.index(input, "input")
        if self.input_order[j] != 0:
            base = self.input_names[self.input_base[j]]
            raise InputError(
                f"input {input!r} is derivative {self.input_order[j]} of {base!r}: "
                "frequency_response takes a static input"
            )
        omegas = np.asarray(omegas, float).reshape(-1)
        cols = [int(k) for k in np.flatnonzero(self.input_base == j)]
        orders = self.input_order[cols]
        rows = np.arange(self.n_outputs) if outputs is None else [self.index(o, "output") for o in outputs]
        C, D = self.C[rows], self.D[rows]
        extra = [(m[rows, j], k) for m, k in ((self.D_rate, 1), (self.D_accel, 2)) if m is not None]
        out = np.empty((omegas.size, len(rows)), complex)
        eye = np.eye(self.n_states)
        for i, w in enumerate(omegas):
            s = 1j * w
            weights = s**orders
            b = self.B[:, cols] @ weights
            d = D[:, cols] @ weights
            for col, k in extra:
                d = d + s**k * col
            out[i] = C @ np.linalg.solve(s * eye - self.A, b) + d
        return out

    # -- exports ----------------------------------------------------------------------------
    def _check_proper(self, drop_derivative_feedthrough: bool) -> None:
        mats = [(n, m) for n, m in (("D_rate", self.D_rate), ("D_accel", self.D_accel)) if m is not None]
        bad = sorted({self.output_names[i] for _, m in mats for i in np.flatnonzero(np.any(m != 0, axis=1))})
        if bad and not drop_derivative_feedthrough:
            raise InputError(
                f"the model's outputs {', '.join(bad[:4])}{' ...' if len(bad) > 4 else ''} take the "
                "inputs' derivatives (D_rate/D_accel), which a state-space model cannot hold; "
                "pass drop_derivative_feedthrough=True to leave those terms out"
            )

    def to_scipy(self, drop_derivative_feedthrough: bool = False):
        """Export as ``scipy.signal.StateSpace(A, B, C, D)`` (docs/method.md §16).

        Parameters
        ----------
        drop_derivative_feedthrough : bool
            A model from :meth:`to_static_inputs` whose outputs take u_dot or u_ddot
            (``D_rate``, ``D_accel``) raises ValueError unless this is True; the response
            of the exported model then lacks s D_rate + s^2 D_accel.

        Returns
        -------
        scipy.signal.StateSpace
            The continuous-time system (A, B, C, D), signals in this model's order.

        Examples
        --------
        >>> from aeroelastic_jsbsim.sources.examples import typical_section
        >>> from aeroelastic_jsbsim.method.ptransform import build_rom
        >>> sys = build_rom(typical_section(flap=True), 1.225, 30.0).to_scipy()
        >>> sys.A.shape, sys.B.shape  # 4 aeroelastic and 2 static-correction filter states
        ((6, 6), (6, 5))
        """
        import scipy.signal

        self._check_proper(drop_derivative_feedthrough)
        return scipy.signal.StateSpace(self.A, self.B, self.C, self.D)

    def to_control(self, drop_derivative_feedthrough: bool = False):
        """Export as a python-control ``StateSpace`` with named signals (extra ``control``).

        Parameters
        ----------
        drop_derivative_feedthrough : bool
            As in :meth:`to_scipy`.

        Returns
        -------
        control.StateSpace
            States, inputs and outputs named as in this model.

        Raises
        ------
        ImportError
            When python-control is not installed (``pip install aeroelastic-jsbsim[control]``).

        Examples
        --------
        >>> from aeroelastic_jsbsim.sources.examples import typical_section
        >>> from aeroelastic_jsbsim.method.ptransform import build_rom
        >>> sys = build_rom(typical_section(flap=True), 1.225, 30.0).to_control()  # doctest: +SKIP
        >>> sys.input_labels[:2]  # doctest: +SKIP
        ['flap', 'flap_rate']
        """
        try:
            import control
        except ImportError as exc:
            raise ImportError(
                "to_control needs python-control: pip install 'aeroelastic-jsbsim[control]'"
            ) from exc
        self._check_proper(drop_derivative_feedthrough)
        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=list(self.state_names),
            inputs=list(self.input_names),
            outputs=list(self.output_names),
        )

    def save(self, path) -> Path:
        """Write every field to ``path``, ``.npz`` or MATLAB ``.mat`` by extension, atomically.

        The ``.mat`` file holds ``A``, ``B``, ``C``, ``D``, the name lists as cell arrays of
        strings, the input groups (``input_order``, ``input_base``: 0-based columns) and the
        other fields under their attribute names; fields the model does not carry are left
        out (docs/method.md §16).

        Parameters
        ----------
        path : str or os.PathLike
            Ends in ``.npz`` or ``.mat``.

        Returns
        -------
        Path
            The file written.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from aeroelastic_jsbsim.sources.examples import typical_section
        >>> from aeroelastic_jsbsim.method.ptransform import build_rom
        >>> rom = build_rom(typical_section(flap=True), 1.225, 30.0)
        >>> with tempfile.TemporaryDirectory() as d:
        ...     back = load_rom(rom.save(pathlib.Path(d) / "rom.mat"))
        >>> back.input_names == rom.input_names and bool((back.A == rom.A).all())
        True
        """
        path = Path(path)
        suffix = _rom_suffix(path)
        data = {}
        for name, kind in _FIELDS:
            value = getattr(self, name)
            if value is None:
                continue
            if kind == "names":
                value = np.array(value, dtype=object if suffix == ".mat" else str)
                if suffix == ".npz" and value.size == 0:
                    value = np.zeros(0, dtype="<U1")
            elif kind == "str":
                value = np.array(value)
            elif kind == "float":
                value = np.float64(value)
            data[name] = value
        data["format_version"] = np.int64(FILE_FORMAT_VERSION)
        if not path.parent.is_dir():
            raise FileNotFoundError(f"{path}: the folder {path.parent} does not exist")
        from aeroelastic_jsbsim.outputs import open_written

        with open_written(path, "ROM file") as fh:
            if suffix == ".npz":
                np.savez(fh, **data)
            else:
                import scipy.io

                scipy.io.savemat(fh, data, oned_as="row", long_field_names=True)
        return path

    def __repr__(self) -> str:
        """Sizes and flight condition (the matrices are left out)."""
        return (
            f"ReducedOrderModel({self.n_states} states, {self.n_inputs} inputs, {self.n_outputs} outputs, "
            f"axes={self.axes!r}, mach={self.mach:g}, velocity={self.velocity:g}, density={self.density:g}, "
            f"units={self.units!r})"
        )


def _rom_suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in ROM_SUFFIXES:
        raise InputError(f"{path}: a ROM file ends in .npz or .mat, not {path.suffix or '(no extension)'!r}")
    return suffix


def _validate(rom: ReducedOrderModel, where: str = "ReducedOrderModel") -> None:
    """Shapes and input groups consistent; ValueError naming the array otherwise."""

    def fail(name, msg):
        raise ValueError(f"{where}: {name} {msg}")

    n, m, p = len(rom.state_names), len(rom.input_names), len(rom.output_names)
    shapes = {"A": (n, n), "B": (n, m), "C": (p, n), "D": (p, m)}
    for name, shape in shapes.items():
        a = np.asarray(getattr(rom, name), dtype=float)
        if a.size == 0 and 0 in shape:
            a = a.reshape(shape)
        if a.shape != shape:
            fail(name, f"has shape {a.shape}, expected {shape} from {n} states, {m} inputs, {p} outputs")
        if not np.all(np.isfinite(a)):
            fail(name, "has non-finite entries")
        setattr(rom, name, a)
    if rom.axes not in ("mfp", "body"):
        fail("axes", f"must be 'mfp' or 'body', not {rom.axes!r}")
    if rom.units not in ("SI", "US"):
        fail("units", f"must be 'SI' or 'US', not {rom.units!r}")
    for name in ("input_order", "input_base"):
        if getattr(rom, name).shape != (m,):
            fail(name, f"has {getattr(rom, name).size} entries for {m} inputs")
    if len(rom.input_kinds) != m:
        fail("input_kinds", f"has {len(rom.input_kinds)} entries for {m} inputs")
    bad = [k for k in rom.input_kinds if k not in INPUT_KINDS]
    if bad:
        fail("input_kinds", f"holds {bad[0]!r}; kinds are {INPUT_KINDS}")
    order, base = rom.input_order, rom.input_base
    if np.any((order < 0) | (order > 2)):
        fail("input_order", "holds orders outside 0, 1, 2")
    if np.any((base < 0) | (base >= m)):
        fail("input_base", f"holds columns outside 0..{m - 1}")
    for k in range(m):
        b = base[k]
        if order[k] == 0 and b != k:
            fail("input_base", f"of static input {rom.input_names[k]!r} is {b}, not its own column {k}")
        if order[k] > 0 and order[b] != 0:
            target = rom.input_names[b]
            fail("input_base", f"of {rom.input_names[k]!r} points at {target!r}, not a static input")
        if rom.input_kinds[k] != rom.input_kinds[b]:
            fail("input_kinds", f"of {rom.input_names[k]!r} differs from that of its base input")
    pairs = list(zip(base.tolist(), order.tolist(), strict=True))
    if len(set(pairs)) != len(pairs):
        fail("input_order", "gives one static input two columns of the same derivative order")
    for name in ("rigid_states", "elastic_states"):
        idx = getattr(rom, name)
        if np.any((idx < 0) | (idx >= n)):
            fail(name, f"holds indices outside 0..{n - 1}")
    if np.intersect1d(rom.rigid_states, rom.elastic_states).size:
        fail("elastic_states", "overlaps rigid_states")
    nf = rom.filter_states.size
    if nf and not np.array_equal(rom.filter_states, np.arange(n - nf, n)):
        fail("filter_states", f"must be the last {nf} states")
    if np.intersect1d(rom.filter_states, np.r_[rom.rigid_states, rom.elastic_states]).size:
        fail("filter_states", "overlaps the rigid or elastic states")
    if rom.roots.ndim != 1 or not np.all(np.isfinite(rom.roots)):
        fail("roots", "must be a finite 1-D array")
    nr = rom.roots.size
    optional = {
        "block_sizes": (nr,),
        "fit_omegas": (nr,),
        "offdiagonal_coupling": (nr,),
        "T_hat": (n - nf, n - nf),
        "A_hat": (n - nf, n - nf),
        "B_hat": (n - nf, m),
        "D_rate": (p, m),
        "D_accel": (p, m),
    }
    for name, shape in optional.items():
        a = getattr(rom, name)
        if a is None:
            continue
        a = np.asarray(a, dtype=int if name == "block_sizes" else float)
        if a.size == 0 and 0 in shape:
            a = a.reshape(shape)
        if a.shape != shape:
            fail(name, f"has shape {a.shape}, expected {shape}")
        setattr(rom, name, a)


def load_rom(path) -> ReducedOrderModel:
    """Read a ROM written by :meth:`ReducedOrderModel.save` (``.npz`` or ``.mat``).

    Parameters
    ----------
    path : str or os.PathLike
        The file; its suffix (``.npz`` or ``.mat``) selects the format.

    Returns
    -------
    ReducedOrderModel
        The model with every array it was saved with.

    Raises
    ------
    RomFileError
        The file is missing or unreadable, an array is missing or has the wrong shape; the
        message names the file and the array.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> rom = build_rom(typical_section(flap=True), 1.225, 30.0)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     back = load_rom(rom.save(pathlib.Path(d) / "rom.npz"))
    >>> bool(np.array_equal(back.T_hat, rom.T_hat)), back.input_derivatives() == rom.input_derivatives()
    (True, True)
    """
    path = Path(path)
    try:
        suffix = _rom_suffix(path)
    except ValueError as exc:
        raise RomFileError(str(exc)) from None
    if not path.is_file():
        raise RomFileError(f"ROM file {path} does not exist")
    try:
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as z:
                raw = {k: z[k] for k in z.files}
        else:
            import scipy.io

            raw = scipy.io.loadmat(path, squeeze_me=False, chars_as_strings=True)
    except Exception as exc:  # a damaged or foreign file
        raise RomFileError(f"{path}: not a readable {suffix} ROM file ({exc})") from None
    version = raw.get("format_version")
    if version is not None and int(np.asarray(version).reshape(-1)[0]) > FILE_FORMAT_VERSION:
        raise RomFileError(
            f"{path}: format_version {int(np.asarray(version).reshape(-1)[0])} is newer than this "
            f"package reads ({FILE_FORMAT_VERSION})"
        )
    values = {}
    for name, kind in _FIELDS:
        if name not in raw:
            if name in _OPTIONAL:
                values[name] = None
                continue
            hint = (
                " (written by an older version? rebuild it)"
                if name in ("input_order", "filter_states")
                else ""
            )
            raise RomFileError(f"{path}: no array {name!r} in the ROM file{hint}")
        try:
            values[name] = _decode(raw[name], kind, name, suffix)
        except (TypeError, ValueError) as exc:
            raise RomFileError(f"{path}: array {name!r} is malformed ({exc})") from None
    # .mat stores matrices 2-D; give the empty ones their shapes from the name lists
    n, m, p = (len(values[k]) for k in ("state_names", "input_names", "output_names"))
    dims = {
        "A": (n, n),
        "B": (n, m),
        "C": (p, n),
        "D": (p, m),
        "T_hat": (n, n),
        "A_hat": (n, n),
        "B_hat": (n, m),
        "D_rate": (p, m),
        "D_accel": (p, m),
    }
    for name, shape in dims.items():
        a = values[name]
        if a is not None and a.size == 0 and a.size == int(np.prod(shape)):
            values[name] = a.reshape(shape)
    try:
        rom = ReducedOrderModel.__new__(ReducedOrderModel)
        for k, v in values.items():
            setattr(rom, k, v)
        rom.__post_init__()
    except ValueError as exc:
        raise RomFileError(f"{path}: {str(exc).removeprefix('ReducedOrderModel: ')}") from None
    return rom


def _decode(value, kind: str, name: str, suffix: str):
    a = np.asarray(value)
    if kind == "names":
        if suffix == ".mat" and a.dtype == object:
            cells = [np.asarray(e).reshape(-1) for e in a.reshape(-1)]
            return tuple(str(c[0]) if c.size else "" for c in cells)
        return tuple(str(s) for s in a.reshape(-1))
    if kind == "str":
        return str(a.reshape(-1)[0])
    if kind == "float":
        return float(a.reshape(-1)[0])
    if a.dtype.kind not in "biufc":
        raise TypeError(f"dtype {a.dtype} is not numeric")
    one_d = name in ("roots", "block_sizes", "fit_omegas", "offdiagonal_coupling") or name in _INT_FIELDS
    if one_d:
        a = a.reshape(-1)
    if name in _INT_FIELDS:
        if a.size and np.any(a != np.round(a.real)):
            raise ValueError("holds non-integers")
        return a.real.astype(int)
    if name in _COMPLEX_FIELDS:
        return a.astype(complex)
    if a.dtype.kind == "c":
        raise TypeError("is complex")
    return a.astype(float)


def interpolate(rom0: ReducedOrderModel, rom1: ReducedOrderModel, weight: float) -> ReducedOrderModel:
    """Blend two ROMs: (1 - weight) rom0 + weight rom1 in A, B, C, D (docs/method.md §6, §16).

    Legitimate because A, B, C, D are in physical coordinates with the same states in every
    model. The result carries only what belongs to it: roots are the eigenvalues of the
    interpolated A (Im >= 0), Mach is interpolated likewise, and the p-transform fields
    (block_sizes, fit_omegas, T_hat, A_hat, B_hat, offdiagonal_coupling) are None.

    Parameters
    ----------
    rom0, rom1 : ReducedOrderModel
        Same states, inputs (and groups), outputs, axes, units, density and velocity.
    weight : float
        0 gives rom0, 1 gives rom1 (a weight outside [0, 1] extrapolates; ValueError).

    Returns
    -------
    ReducedOrderModel
        The blended model (no p-transform fields).

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> from aeroelastic_jsbsim.method.ptransform import build_rom
    >>> m = typical_section(flap=True)
    >>> r = interpolate(build_rom(m, 1.225, 30.0), build_rom(m, 1.225, 30.0), 0.5)
    >>> r.T_hat is None, r.roots.size  # 2 pairs and the 2 static-correction filter poles
    (True, 4)
    """
    w = float(weight)
    if not (0.0 <= w <= 1.0):
        raise ValueError(f"interpolation weight must be in [0, 1], got {weight}")
    for name in ("state_names", "input_names", "output_names", "input_kinds", "axes", "units"):
        if getattr(rom0, name) != getattr(rom1, name):
            raise ValueError(f"cannot interpolate ROMs with different {name}")
    for name in ("input_order", "input_base", "rigid_states", "elastic_states", "filter_states"):
        if not np.array_equal(getattr(rom0, name), getattr(rom1, name)):
            raise ValueError(f"cannot interpolate ROMs with different {name}")
    for name in ("density", "velocity"):
        a, b = getattr(rom0, name), getattr(rom1, name)
        if abs(a - b) > 1e-12 * max(abs(a), abs(b)):
            raise ValueError(f"cannot interpolate ROMs at different {name} ({a:g}, {b:g})")
    if (rom0.D_rate is None) != (rom1.D_rate is None) or (rom0.D_accel is None) != (rom1.D_accel is None):
        raise ValueError("cannot interpolate a static-input ROM with a full one")

    def mix(name):
        a, b = getattr(rom0, name), getattr(rom1, name)
        return None if a is None else (1.0 - w) * a + w * b

    A = mix("A")
    eig = np.linalg.eigvals(A)
    roots = eig[eig.imag >= 0]
    roots = roots[np.lexsort((roots.real, roots.imag))]
    return ReducedOrderModel(
        A=A,
        B=mix("B"),
        C=mix("C"),
        D=mix("D"),
        state_names=rom0.state_names,
        input_names=rom0.input_names,
        output_names=rom0.output_names,
        axes=rom0.axes,
        density=rom0.density,
        velocity=rom0.velocity,
        mach=(1.0 - w) * rom0.mach + w * rom1.mach,
        units=rom0.units,
        roots=roots,
        input_order=rom0.input_order.copy(),
        input_base=rom0.input_base.copy(),
        input_kinds=rom0.input_kinds,
        rigid_states=rom0.rigid_states.copy(),
        elastic_states=rom0.elastic_states.copy(),
        D_rate=mix("D_rate"),
        D_accel=mix("D_accel"),
        filter_states=rom0.filter_states.copy(),
    )
