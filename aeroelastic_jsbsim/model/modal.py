"""The modal aeroelastic model: the input data of docs/method.md §1.

A :class:`ModalModel` holds, for one Mach number, the generalized mass, stiffness and
damping of N modes and their generalized aerodynamic forces (GAF) Q(k) tabulated over
reduced frequency k = omega b / U, in Nastran's QHH convention: per unit dynamic pressure,
time factor exp(+i omega t), so that the aerodynamic generalized force of harmonic motion
e = e0 exp(i omega t) is ``qbar * Q(k) @ e0``.

Rigid-body coordinates are labelled ``f g h phi theta psi`` (translations along and
rotations about the paper's mean-flight-path axes X aft, Y starboard, Z up; unit motions
about the reference point). Every other label is an elastic mode.

The model is stored as a NumPy ``.npz`` file; see :func:`load_model` for the array names.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.errors import InputError

RIGID_LABELS = ("f", "g", "h", "phi", "theta", "psi")
"""Rigid-body coordinate labels, in the paper's axes (docs/method.md §1)."""

UNKNOWN_RIGID = re.compile(r"rigid[1-9][0-9]*")
"""Labels ``rigid1, rigid2, ...``: rigid-body modes of unknown direction (Nastran's 0 Hz modes).
They are not body-axis coordinates (no kinematics are applied to them); the flutter solver
reports their crossings with kind ``rigid-body``."""

SYMMETRIC_SET = ("f", "h", "theta")
ANTISYMMETRIC_SET = ("phi", "g", "psi")

_REQUIRED = ("mass", "stiffness", "k", "gaf", "ref_length", "mach")
_OPTIONAL = (
    "damping",
    "mode_labels",
    "control_gaf",
    "control_names",
    "control_mass",
    "gust_gaf",
    "gust_names",
    "station_names",
    "station_modes",
    "station_rotations",
    "units",
    "real_root_k",
    "gust_reference_x",
    "fine_k",
    "fine_gaf",
    "fine_control_gaf",
    "fine_gust_gaf",
    "gust_zone_names",
    "gust_zone_x",
    "gust_zone_gaf",
    "monitor_names",
    "monitor_points",
    "monitor_axes",
    "monitor_inertia",
    "monitor_gaf",
    "monitor_control_gaf",
    "monitor_gust_gaf",
    "monitor_gust_zone_gaf",
)
LOAD_COMPONENTS = ("shear", "bending", "torque")
"""The three load components of a monitor station, in the order of the monitor arrays' axis 1
(docs/method.md §12)."""
_UNITS = ("SI", "US")


class ModelError(InputError):
    """A model file or array is malformed. The message names the file and the array."""


@dataclass(frozen=True)
class ModalModel:
    """Modal aeroelastic model at one Mach number (docs/method.md §1).

    Attributes
    ----------
    mass, stiffness, damping : (N, N) float
        Generalized mass mu, stiffness kappa and viscous damping gamma.
    k : (nk,) float
        Reduced frequencies k = omega b / U, strictly increasing, k >= 0.
    gaf : (nk, N, N) complex
        Motion GAF Q(k) per unit dynamic pressure (Nastran QHH convention).
    ref_length : float
        Reference semi-chord b (m or ft, per ``units``).
    mach : float
        Mach number of the aerodynamic data.
    mode_labels : tuple of str
        One label per mode; rigid-body modes use :data:`RIGID_LABELS`.
    control_gaf : (nk, N, nc) complex
        Control GAF per radian of surface rotation.
    control_names : tuple of str
    control_mass : (N, nc) float
        Inertial coupling mu_c of the surfaces (force per unit surface acceleration).
    gust_gaf : (nk, N, ng) complex
        Gust GAF per unit gust angle w_g/U at the gust reference point, penetration phase included.
    gust_names : tuple of str
    station_names : tuple of str
    station_modes : (ns, 3, N) float
        X, Y, Z translation of each station per unit modal coordinate (paper axes).
    station_rotations : (ns, 3, N) float or None
        Rotation (rad, right-handed about the paper's X, Y, Z) of each station per unit modal
        coordinate: the mode slopes that a rate gyro at the station feels (docs/ase.md). None
        when the model has none (a gyro on it is refused).
    units : str
        ``"SI"`` (kg, m, s) or ``"US"`` (slug, ft, s).
    real_root_k : float or None
        Reduced frequency at which real (non-oscillatory) roots are evaluated. ``None``
        (default) takes the k -> 0 limit from the data (docs/method.md §2); strip-theory
        models, whose body-axis quotients diverge like ln k, set their smallest tabulated k
        (docs/method.md §5).
    gust_reference_x : float
        X (paper axes, model length units) of the gust reference point x0, where a gust front
        is at t = 0 (default 0: the nose of a generated aircraft), docs/method.md §11.
    fine_k : (nkf,) float or None
        A finer reduced-frequency table for gusts and loads (docs/method.md §11): when given,
        ``fine_gaf`` (nkf, N, N), ``fine_control_gaf`` (nkf, N, nc) and ``fine_gust_gaf``
        (nkf, N, ng) hold the motion, control and gust GAF on it, and the gust-zone and
        monitor GAF below are tabulated on it instead of on ``k``. :meth:`fine_model` gives
        the model on this table.
    gust_zone_names : tuple of str
        Gust zones along the flight path (vertical gust only), docs/method.md §11.
    gust_zone_x : (nz,) float
        X of each zone's leading edge x_z (model length units); zone z meets the gust
        (x_z - gust_reference_x) / U after the reference point.
    gust_zone_gaf : (nk, N, nz) complex
        Gust GAF of each zone alone per unit gust angle w_g/U along +Z, referenced at its own
        leading edge (phase exp(-i k (x_j - x_z)/b) inside). With the delays put back,
        sum_z gust_zone_gaf[..., z] exp(-i k (x_z - x0)/b) is the vertical gust_gaf column.
    monitor_names : tuple of str
        Monitor stations for section loads (docs/method.md §12).
    monitor_points : (nm, 3) float
        Station points (paper axes, model length units).
    monitor_axes : (nm, 3, 3) float
        Unit vectors (paper axes) of each station's shear direction, bending axis and torque
        axis (rows, :data:`LOAD_COMPONENTS`): shear = the resultant force of the part outboard
        of the station along the first, bending and torque its moment about the station point
        along the second and third.
    monitor_inertia : (nm, 3, N) float
        Loads of the outboard part's inertial forces per unit modal acceleration, with the sign
        of the inertial force: the inertial load is ``-monitor_inertia @ e_ddot`` (and gravity
        ``-g monitor_inertia[..., h]`` for a weight along -Z).
    monitor_gaf, monitor_control_gaf, monitor_gust_gaf, monitor_gust_zone_gaf : complex
        Aerodynamic loads of the outboard boxes per unit dynamic pressure (same convention as
        the GAF), shapes (nk, nm, 3, N), (nk, nm, 3, nc), (nk, nm, 3, ng), (nk, nm, 3, nz).
    source : str
        Where the model came from (a file path, or a builder's name); used in messages.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    k: np.ndarray
    gaf: np.ndarray
    ref_length: float
    mach: float
    damping: np.ndarray | None = None
    mode_labels: tuple[str, ...] = ()
    control_gaf: np.ndarray | None = None
    control_names: tuple[str, ...] = ()
    control_mass: np.ndarray | None = None
    gust_gaf: np.ndarray | None = None
    gust_names: tuple[str, ...] = ()
    station_names: tuple[str, ...] = ()
    station_modes: np.ndarray | None = None
    station_rotations: np.ndarray | None = None
    units: str = "SI"
    real_root_k: float | None = None
    gust_reference_x: float = 0.0
    fine_k: np.ndarray | None = None
    fine_gaf: np.ndarray | None = None
    fine_control_gaf: np.ndarray | None = None
    fine_gust_gaf: np.ndarray | None = None
    gust_zone_names: tuple[str, ...] = ()
    gust_zone_x: np.ndarray | None = None
    gust_zone_gaf: np.ndarray | None = None
    monitor_names: tuple[str, ...] = ()
    monitor_points: np.ndarray | None = None
    monitor_axes: np.ndarray | None = None
    monitor_inertia: np.ndarray | None = None
    monitor_gaf: np.ndarray | None = None
    monitor_control_gaf: np.ndarray | None = None
    monitor_gust_gaf: np.ndarray | None = None
    monitor_gust_zone_gaf: np.ndarray | None = None
    source: str = field(default="<memory>", compare=False)

    def __post_init__(self) -> None:
        n = np.shape(self.mass)[0] if np.ndim(self.mass) == 2 else 0
        if self.damping is None:
            object.__setattr__(self, "damping", np.zeros((n, n)))
        if not self.mode_labels:
            object.__setattr__(self, "mode_labels", tuple(f"mode{i + 1}" for i in range(n)))
        nk = np.shape(self.k)[0] if np.ndim(self.k) == 1 else 0
        if self.control_gaf is None:
            object.__setattr__(self, "control_gaf", np.zeros((nk, n, 0), complex))
        if self.control_mass is None:
            object.__setattr__(self, "control_mass", np.zeros((n, len(self.control_names))))
        if self.gust_gaf is None:
            object.__setattr__(self, "gust_gaf", np.zeros((nk, n, 0), complex))
        if self.station_modes is None:
            object.__setattr__(self, "station_modes", np.zeros((0, 3, n)))
        nz, nm = len(self.gust_zone_names), len(self.monitor_names)
        nk = self.n_load_k if np.ndim(self.k) == 1 else nk
        defaults = {
            "gust_zone_x": np.zeros(nz),
            "gust_zone_gaf": np.zeros((nk, n, nz), complex),
            "monitor_points": np.zeros((nm, 3)),
            "monitor_axes": np.zeros((nm, 3, 3)),
            "monitor_inertia": np.zeros((nm, 3, n)),
            "monitor_gaf": np.zeros((nk, nm, 3, n), complex),
            "monitor_control_gaf": np.zeros((nk, nm, 3, np.shape(self.control_gaf)[2]), complex),
            "monitor_gust_gaf": np.zeros((nk, nm, 3, np.shape(self.gust_gaf)[2]), complex),
            "monitor_gust_zone_gaf": np.zeros((nk, nm, 3, nz), complex),
        }
        for name, value in defaults.items():
            # empty arrays follow the model's current shapes (e.g. after replace(gust_gaf=...))
            given = getattr(self, name)
            if given is None or (np.size(given) == 0 and value.size == 0):
                object.__setattr__(self, name, value)
        for name in (
            "mode_labels",
            "control_names",
            "gust_names",
            "station_names",
            "gust_zone_names",
            "monitor_names",
        ):
            object.__setattr__(self, name, tuple(str(s) for s in getattr(self, name)))
        validate(self)

    # ------------------------------------------------------------------ views
    @property
    def n_modes(self) -> int:
        """Number of modes N."""
        return self.mass.shape[0]

    @property
    def n_controls(self) -> int:
        """Number of controls nc."""
        return self.control_gaf.shape[2]

    @property
    def n_gusts(self) -> int:
        """Number of gust inputs ng."""
        return self.gust_gaf.shape[2]

    @property
    def load_k(self) -> np.ndarray:
        """The k table of the gust-zone and monitor GAF: ``fine_k`` if given, else ``k``."""
        return np.asarray(self.k if self.fine_k is None else self.fine_k, float)

    @property
    def n_load_k(self) -> int:
        """Number of reduced frequencies of the gust-zone and load tables."""
        return int(np.size(self.load_k))

    def fine_model(self) -> ModalModel:
        """The model on its ``fine_k`` table (itself when it has none).

        k, gaf, control_gaf and gust_gaf replaced by their fine versions (docs/method.md §11).

        Returns
        -------
        ModalModel
            The model on the fine table, or this model.
        """
        if self.fine_k is None:
            return self
        return self.replace(
            k=self.fine_k,
            gaf=self.fine_gaf,
            control_gaf=self.fine_control_gaf,
            gust_gaf=self.fine_gust_gaf,
            fine_k=None,
            fine_gaf=None,
            fine_control_gaf=None,
            fine_gust_gaf=None,
        )

    @property
    def n_gust_zones(self) -> int:
        """Number of gust zones."""
        return len(self.gust_zone_names)

    @property
    def n_monitors(self) -> int:
        """Number of monitor stations."""
        return len(self.monitor_names)

    @property
    def rigid_indices(self) -> np.ndarray:
        """Indices of the rigid-body modes, in model order."""
        return np.array([i for i, s in enumerate(self.mode_labels) if s in RIGID_LABELS], int)

    @property
    def elastic_indices(self) -> np.ndarray:
        """Indices of the elastic modes, in model order."""
        return np.array([i for i, s in enumerate(self.mode_labels) if s not in RIGID_LABELS], int)

    def index_of(self, label: str) -> int | None:
        """Index of the mode labelled ``label``, or None.

        Parameters
        ----------
        label : str
            A mode label (``h``, ``theta``, ``e01_sym_wing_bending_1``).

        Returns
        -------
        int or None
            Its position in model order.
        """
        try:
            return self.mode_labels.index(label)
        except ValueError:
            return None

    def in_vacuo_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies (rad/s) of all modes, in model order (0 for rigid).

        Returns
        -------
        numpy.ndarray, shape (N,)
            The square roots of the eigenvalues of (stiffness, mass), rad/s, each assigned to the
            mode its eigenvector is most made of.
        """
        # Modes are not assumed uncoupled: solve the generalized problem and assign each
        # eigenvector to the mode it is most made of.
        import scipy.linalg

        w2, vec = scipy.linalg.eigh(self.stiffness, self.mass)
        w2 = np.clip(w2, 0.0, None)
        out = np.zeros(self.n_modes)
        weight = np.abs(vec) ** 2
        taken = np.zeros(self.n_modes, bool)
        for j in np.argsort(w2):
            col = np.where(taken, -1.0, weight[:, j])
            i = int(np.argmax(col))
            taken[i] = True
            out[i] = np.sqrt(w2[j])
        return out

    def replace(self, **changes) -> ModalModel:
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes
            Field name -> new value.

        Returns
        -------
        ModalModel
            The changed copy.

        Raises
        ------
        ModelError
            The changed model does not validate.
        """
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data.update(changes)
        return ModalModel(**data)

    # ------------------------------------------------------------------ I/O
    def save(self, path: str | Path) -> None:
        """Write the model to ``path`` (``.npz``), atomically (write then rename).

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (docs/reference/model-file.md gives its arrays).
        """
        path = Path(path)
        arrays = {
            "mass": self.mass,
            "stiffness": self.stiffness,
            "damping": self.damping,
            "k": self.k,
            "gaf": self.gaf,
            "ref_length": np.float64(self.ref_length),
            "mach": np.float64(self.mach),
            "mode_labels": np.array(self.mode_labels, dtype=str),
            "units": np.array(self.units),
        }
        if self.n_controls:
            arrays.update(
                control_gaf=self.control_gaf,
                control_names=np.array(self.control_names, dtype=str),
                control_mass=self.control_mass,
            )
        if self.n_gusts:
            arrays.update(gust_gaf=self.gust_gaf, gust_names=np.array(self.gust_names, dtype=str))
        if self.station_names:
            arrays.update(
                station_names=np.array(self.station_names, dtype=str),
                station_modes=self.station_modes,
            )
            if self.station_rotations is not None:
                arrays["station_rotations"] = self.station_rotations
        if self.real_root_k is not None:
            arrays["real_root_k"] = np.float64(self.real_root_k)
        if self.gust_reference_x != 0.0:
            arrays["gust_reference_x"] = np.float64(self.gust_reference_x)
        if self.fine_k is not None:
            arrays.update(fine_k=self.fine_k, fine_gaf=self.fine_gaf)
            if self.n_controls:
                arrays["fine_control_gaf"] = self.fine_control_gaf
            if self.n_gusts:
                arrays["fine_gust_gaf"] = self.fine_gust_gaf
        if self.n_gust_zones:
            arrays.update(
                gust_zone_names=np.array(self.gust_zone_names, dtype=str),
                gust_zone_x=self.gust_zone_x,
                gust_zone_gaf=self.gust_zone_gaf,
            )
        if self.n_monitors:
            arrays["monitor_names"] = np.array(self.monitor_names, dtype=str)
            for name in ("monitor_points", "monitor_axes", "monitor_inertia", "monitor_gaf"):
                arrays[name] = getattr(self, name)
            if self.n_controls:
                arrays["monitor_control_gaf"] = self.monitor_control_gaf
            if self.n_gusts:
                arrays["monitor_gust_gaf"] = self.monitor_gust_gaf
            if self.n_gust_zones:
                arrays["monitor_gust_zone_gaf"] = self.monitor_gust_zone_gaf
        from aeroelastic_jsbsim.outputs import open_written

        with open_written(path, "model file") as fh:
            np.savez_compressed(fh, **arrays)


def load_model(path: str | Path) -> ModalModel:
    """Read and validate a model file (docs/method.md §1).

    Parameters
    ----------
    path : str or Path
        The ``.npz`` model file.

    Returns
    -------
    ModalModel
        The model, in the file's units (``units``), its ``source`` the path.

    Notes
    -----
    Arrays in the ``.npz`` file:

    required
        ``mass`` (N,N), ``stiffness`` (N,N), ``k`` (nk,) increasing reduced frequencies,
        ``gaf`` (nk,N,N) complex per unit dynamic pressure, ``ref_length`` (semi-chord b),
        ``mach``.
    optional
        ``damping`` (N,N); ``mode_labels`` (N,) strings; ``control_gaf`` (nk,N,nc) with
        ``control_names`` (nc,) and ``control_mass`` (N,nc); ``gust_gaf`` (nk,N,ng) with
        ``gust_names`` (ng,); ``station_names`` (ns,) with ``station_modes`` (ns,3,N) and
        ``station_rotations`` (ns,3,N);
        ``units`` ('SI' or 'US'); ``real_root_k`` (scalar); ``gust_reference_x`` (scalar);
        a finer table ``fine_k`` (nkf,) with ``fine_gaf`` (nkf,N,N), ``fine_control_gaf``
        (nkf,N,nc), ``fine_gust_gaf`` (nkf,N,ng), on which the following are then tabulated;
        gust zones ``gust_zone_names`` (nz,), ``gust_zone_x`` (nz,), ``gust_zone_gaf``
        (nk,N,nz); monitor stations ``monitor_names`` (nm,), ``monitor_points`` (nm,3),
        ``monitor_axes`` (nm,3,3), ``monitor_inertia`` (nm,3,N), ``monitor_gaf`` (nk,nm,3,N),
        ``monitor_control_gaf`` (nk,nm,3,nc), ``monitor_gust_gaf`` (nk,nm,3,ng),
        ``monitor_gust_zone_gaf`` (nk,nm,3,nz). See :class:`ModalModel` for their meaning.

    Raises
    ------
    ModelError
        naming the file and the array, for any missing, malformed or inconsistent array.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     typical_section().save(Path(tmp) / "section.npz")
    ...     model = load_model(Path(tmp) / "section.npz")
    >>> model.mode_labels, model.n_modes, model.units
    (('plunge', 'pitch'), 2, 'SI')
    """
    path = Path(path)
    src = str(path)
    if not path.is_file():
        raise ModelError(f"{src}: no such model file")
    import zipfile

    if not zipfile.is_zipfile(path):
        raise ModelError(
            f"{src}: not a model file (a model file is a .npz archive of arrays; this is not one)"
        )
    try:
        with np.load(path, allow_pickle=False) as npz:
            data = {name: npz[name] for name in npz.files}
    except ValueError as exc:  # numpy refuses object arrays; its advice to load them unsafely is not given
        if "pickle" in str(exc):
            raise ModelError(
                f"{src}: holds pickled (object) data, which is never loaded: not a model file"
            ) from None
        raise ModelError(f"{src}: not a readable .npz model file ({exc})") from None
    except Exception as exc:  # zip or format error
        raise ModelError(f"{src}: not a readable .npz model file ({type(exc).__name__})") from None
    missing = [name for name in _REQUIRED if name not in data]
    if missing:
        raise ModelError(f"{src}: missing required array(s) {', '.join(missing)}")
    unknown = sorted(set(data) - set(_REQUIRED) - set(_OPTIONAL))
    if unknown:
        raise ModelError(f"{src}: unknown array(s) {', '.join(unknown)}")

    def scalar(name):
        a = data[name]
        if a.shape != () and a.shape != (1,):
            raise ModelError(f"{src}: array '{name}' must be a scalar, has shape {a.shape}")
        if not np.issubdtype(a.dtype, np.number) or np.iscomplexobj(a):
            raise ModelError(f"{src}: array '{name}' must be a real number, has dtype {a.dtype}")
        return float(a.reshape(()))

    def strings(name):
        if name not in data:
            return ()
        a = data[name]
        if a.ndim != 1 or a.dtype.kind not in "US":
            raise ModelError(f"{src}: array '{name}' must be a 1-D array of strings")
        return tuple(str(s) for s in a)

    def real(name):
        a = data.get(name)
        if a is None:
            return None
        if np.iscomplexobj(a):
            raise ModelError(f"{src}: array '{name}' must be real, is complex")
        if not np.issubdtype(a.dtype, np.number):
            raise ModelError(f"{src}: array '{name}' must be numeric, has dtype {a.dtype}")
        return np.asarray(a, float)

    def cplx(name):
        a = data.get(name)
        if a is None:
            return None
        if not np.issubdtype(a.dtype, np.number):
            raise ModelError(f"{src}: array '{name}' must be numeric, has dtype {a.dtype}")
        return np.asarray(a, complex)

    units = "SI"
    if "units" in data:
        units = str(data["units"].reshape(()))
    real_root_k = scalar("real_root_k") if "real_root_k" in data else None
    return ModalModel(
        mass=real("mass"),
        stiffness=real("stiffness"),
        damping=real("damping"),
        k=real("k"),
        gaf=cplx("gaf"),
        ref_length=scalar("ref_length"),
        mach=scalar("mach"),
        mode_labels=strings("mode_labels"),
        control_gaf=cplx("control_gaf"),
        control_names=strings("control_names"),
        control_mass=real("control_mass"),
        gust_gaf=cplx("gust_gaf"),
        gust_names=strings("gust_names"),
        station_names=strings("station_names"),
        station_modes=real("station_modes"),
        station_rotations=real("station_rotations"),
        units=units,
        real_root_k=real_root_k,
        gust_reference_x=scalar("gust_reference_x") if "gust_reference_x" in data else 0.0,
        fine_k=real("fine_k"),
        fine_gaf=cplx("fine_gaf"),
        fine_control_gaf=cplx("fine_control_gaf"),
        fine_gust_gaf=cplx("fine_gust_gaf"),
        gust_zone_names=strings("gust_zone_names"),
        gust_zone_x=real("gust_zone_x"),
        gust_zone_gaf=cplx("gust_zone_gaf"),
        monitor_names=strings("monitor_names"),
        monitor_points=real("monitor_points"),
        monitor_axes=real("monitor_axes"),
        monitor_inertia=real("monitor_inertia"),
        monitor_gaf=cplx("monitor_gaf"),
        monitor_control_gaf=cplx("monitor_control_gaf"),
        monitor_gust_gaf=cplx("monitor_gust_gaf"),
        monitor_gust_zone_gaf=cplx("monitor_gust_zone_gaf"),
        source=src,
    )


def validate(model: ModalModel) -> None:
    """Check shapes, values and consistency; raise :class:`ModelError` naming the array.

    Parameters
    ----------
    model : ModalModel
        The model to check.

    Raises
    ------
    ModelError
        The first array found wrong: missing, wrong shape, NaN or inf, k not increasing, mass
        not symmetric positive definite, unknown or duplicated labels.
    """
    src = model.source

    def fail(name, what):
        raise ModelError(f"{src}: array '{name}' {what}")

    def check_finite(name, a):
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(np.asarray(a)))[0]
            fail(name, f"has a NaN or infinite value (first at index {tuple(int(i) for i in bad)})")

    for name in ("mass", "stiffness", "damping"):
        a = getattr(model, name)
        if np.iscomplexobj(a):
            fail(name, "must be real, is complex")
    mass = np.asarray(model.mass)
    if mass.ndim != 2 or mass.shape[0] != mass.shape[1] or mass.shape[0] == 0:
        fail("mass", f"must be a square (N,N) matrix, has shape {mass.shape}")
    n = mass.shape[0]
    for name in ("mass", "stiffness", "damping"):
        a = np.asarray(getattr(model, name))
        if a.shape != (n, n):
            fail(name, f"must have shape ({n},{n}) like 'mass', has shape {a.shape}")
        check_finite(name, a)
    for name in ("mass", "stiffness", "damping"):
        a = np.asarray(getattr(model, name))
        scale = max(np.max(np.abs(a)), np.finfo(float).tiny)
        asym = np.max(np.abs(a - a.T)) / scale
        if asym > 1e-8:
            fail(name, f"must be symmetric (largest relative asymmetry {asym:.2e})")
    try:
        np.linalg.cholesky(mass)
    except np.linalg.LinAlgError:
        fail("mass", "must be positive definite (Cholesky factorization failed)")

    k = np.asarray(model.k)
    if k.ndim != 1 or k.size < 2:
        fail("k", f"must be a 1-D array of at least 2 reduced frequencies, has shape {k.shape}")
    check_finite("k", k)
    if np.iscomplexobj(k):
        fail("k", "must be real, is complex")
    if k[0] < 0:
        fail("k", f"must be non-negative, starts at {k[0]}")
    d = np.diff(k)
    if np.any(d <= 0):
        i = int(np.argmax(d <= 0))
        word = "duplicated" if d[i] == 0 else "not increasing"
        fail("k", f"is {word} at positions {i} and {i + 1} (k = {k[i]}, {k[i + 1]})")
    nk = k.size
    gaf = np.asarray(model.gaf)
    if gaf.shape != (nk, n, n):
        fail("gaf", f"must have shape (nk,N,N) = ({nk},{n},{n}), has shape {gaf.shape}")
    check_finite("gaf", gaf)

    for name, value in (("ref_length", model.ref_length), ("mach", model.mach)):
        if not np.isfinite(value):
            fail(name, f"must be finite, is {value}")
    if model.ref_length <= 0:
        fail("ref_length", f"must be positive, is {model.ref_length}")
    if model.mach < 0:
        fail("mach", f"must be non-negative, is {model.mach}")
    if model.units not in _UNITS:
        fail("units", f"must be one of {_UNITS}, is {model.units!r}")
    if model.real_root_k is not None and not (0 <= model.real_root_k and np.isfinite(model.real_root_k)):
        fail("real_root_k", f"must be a finite non-negative reduced frequency, is {model.real_root_k}")

    labels = model.mode_labels
    if len(labels) != n:
        fail("mode_labels", f"must have N = {n} entries, has {len(labels)}")
    seen = set()
    for lab in labels:
        if lab in seen:
            fail("mode_labels", f"has the label {lab!r} twice")
        seen.add(lab)
        if not lab or lab.strip() != lab:
            fail("mode_labels", f"has an empty or blank-padded label {lab!r}")
    # A label that looks like a rigid-body kind but is not one (e.g. 'Theta', 'roll') is an
    # error: it would silently become an elastic mode.
    for lab in labels:
        low = lab.lower()
        if UNKNOWN_RIGID.fullmatch(lab):
            continue  # a rigid-body mode of unknown direction (import-nastran), not a typo
        if low in RIGID_LABELS and lab not in RIGID_LABELS:
            fail("mode_labels", f"has {lab!r}: rigid-body labels are lower case ({', '.join(RIGID_LABELS)})")
        if low.startswith("rigid") or low in (
            "x",
            "y",
            "z",
            "roll",
            "pitch",
            "yaw",
            "plunge",
            "surge",
            "sway",
            "heave",
        ):
            if lab not in RIGID_LABELS and _looks_rigid(model, labels.index(lab)):
                fail(
                    "mode_labels",
                    f"has {lab!r}, an unknown rigid-body kind: label rigid-body modes "
                    f"as one of {', '.join(RIGID_LABELS)}",
                )

    nc = len(model.control_names)
    cg = np.asarray(model.control_gaf)
    if cg.shape != (nk, n, nc):
        fail(
            "control_gaf",
            f"must have shape (nk,N,nc) = ({nk},{n},{nc}) for {nc} control_names, has {cg.shape}",
        )
    check_finite("control_gaf", cg)
    cm = np.asarray(model.control_mass)
    if cm.shape != (n, nc):
        fail("control_mass", f"must have shape (N,nc) = ({n},{nc}), has {cm.shape}")
    check_finite("control_mass", cm)
    if np.iscomplexobj(cm):
        fail("control_mass", "must be real, is complex")
    if len(set(model.control_names)) != nc:
        fail("control_names", "has a duplicated name")

    ng = len(model.gust_names)
    gg = np.asarray(model.gust_gaf)
    if gg.shape != (nk, n, ng):
        fail("gust_gaf", f"must have shape (nk,N,ng) = ({nk},{n},{ng}) for {ng} gust_names, has {gg.shape}")
    check_finite("gust_gaf", gg)
    if len(set(model.gust_names)) != ng:
        fail("gust_names", "has a duplicated name")

    ns = len(model.station_names)
    sm = np.asarray(model.station_modes)
    if sm.shape != (ns, 3, n):
        fail(
            "station_modes", f"must have shape (ns,3,N) = ({ns},3,{n}) for {ns} station_names, has {sm.shape}"
        )
    check_finite("station_modes", sm)
    if np.iscomplexobj(sm):
        fail("station_modes", "must be real, is complex")
    if len(set(model.station_names)) != ns:
        fail("station_names", "has a duplicated name")
    if model.station_rotations is not None:
        sr = np.asarray(model.station_rotations)
        if sr.shape != (ns, 3, n):
            fail(
                "station_rotations",
                f"must have shape (ns,3,N) = ({ns},3,{n}) for {ns} station_names, has {sr.shape}",
            )
        check_finite("station_rotations", sr)
        if np.iscomplexobj(sr):
            fail("station_rotations", "must be real, is complex")

    if model.fine_k is not None:
        fk = np.asarray(model.fine_k)
        if (
            fk.ndim != 1
            or fk.size < 2
            or not np.all(np.isfinite(fk))
            or fk[0] < 0
            or np.any(np.diff(fk) <= 0)
        ):
            fail("fine_k", "must be a 1-D array of at least 2 increasing non-negative reduced frequencies")
        nkf = fk.size
        for name, shape in (
            ("fine_gaf", (nkf, n, n)),
            ("fine_control_gaf", (nkf, n, nc)),
            ("fine_gust_gaf", (nkf, n, ng)),
        ):
            a = getattr(model, name)
            if a is None and shape[2] == 0:
                object.__setattr__(model, name, np.zeros(shape, complex))
                continue
            if a is None or np.shape(a) != shape:
                fail(name, f"must have shape {shape} for fine_k of {nkf} values, has {np.shape(a)}")
            check_finite(name, a)
    else:
        for name in ("fine_gaf", "fine_control_gaf", "fine_gust_gaf"):
            if getattr(model, name) is not None:
                fail(name, "is given without fine_k")
    _validate_zones_and_monitors(model, model.n_load_k, n, nc, ng)


def _validate_zones_and_monitors(model: ModalModel, nk: int, n: int, nc: int, ng: int) -> None:
    """The gust-zone and monitor arrays (docs/method.md §11, §12)."""
    src = model.source

    def fail(name, what):
        raise ModelError(f"{src}: array '{name}' {what}")

    if not np.isfinite(model.gust_reference_x):
        fail("gust_reference_x", f"must be finite, is {model.gust_reference_x}")
    nz, nm = model.n_gust_zones, model.n_monitors
    for names, label in ((model.gust_zone_names, "gust_zone_names"), (model.monitor_names, "monitor_names")):
        if len(set(names)) != len(names):
            fail(label, "has a duplicated name")
        if any(not s or s.strip() != s for s in names):
            fail(label, "has an empty or blank-padded name")
    shapes = {
        "gust_zone_x": (nz,),
        "gust_zone_gaf": (nk, n, nz),
        "monitor_points": (nm, 3),
        "monitor_axes": (nm, 3, 3),
        "monitor_inertia": (nm, 3, n),
        "monitor_gaf": (nk, nm, 3, n),
        "monitor_control_gaf": (nk, nm, 3, nc),
        "monitor_gust_gaf": (nk, nm, 3, ng),
        "monitor_gust_zone_gaf": (nk, nm, 3, nz),
    }
    what = {"gust_zone": f"{nz} gust_zone_names", "monitor": f"{nm} monitor_names"}
    for name, shape in shapes.items():
        a = np.asarray(getattr(model, name))
        if a.shape != shape:
            why = what["gust_zone" if name.startswith("gust_zone") else "monitor"]
            fail(name, f"must have shape {shape} (nk={nk}, N={n}, nc={nc}, ng={ng}) for {why}, has {a.shape}")
        if not np.all(np.isfinite(a)):
            fail(name, "has a NaN or infinite value")
        if name in ("gust_zone_x", "monitor_points", "monitor_axes", "monitor_inertia") and np.iscomplexobj(
            a
        ):
            fail(name, "must be real, is complex")
    if nm:
        ax = np.asarray(model.monitor_axes)
        norms = np.linalg.norm(ax, axis=2)
        if np.max(np.abs(norms - 1.0)) > 1e-6:
            fail("monitor_axes", "must hold unit vectors (shear direction, bending axis, torque axis)")


def _looks_rigid(model: ModalModel, i: int) -> bool:
    """True when mode i has (numerically) no stiffness: a rigid-body mode."""
    kii = abs(model.stiffness[i, i])
    scale = max(np.max(np.abs(np.diag(model.stiffness))), np.finfo(float).tiny)
    return kii <= 1e-9 * scale


def blend_mach(m0: ModalModel, m1: ModalModel, weight: float) -> ModalModel:
    """The model between two Mach numbers of one table (docs/method.md §16).

    Every aerodynamic table (the fields whose name holds ``gaf``) and the Mach number are
    linear in ``weight``; the structure, the k grids and everything else must be the same in
    both.

    A p-k solution or p-transform ROM of the blend has the converged roots of that
    aerodynamics, unlike a blend of two ROMs (:func:`~.method.statespace.interpolate`, whose
    roots are the eigenvalues of the blended A).

    Parameters
    ----------
    m0, m1 : ModalModel
        Same modes, k, structure, stations and monitors.
    weight : float
        0 gives ``m0``, 1 gives ``m1`` (in [0, 1]).

    Returns
    -------
    ModalModel

    Raises
    ------
    ModelError
        Naming the field, when the two differ outside their aerodynamic tables.

    Examples
    --------
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> m = typical_section()
    >>> float(blend_mach(m, m.replace(mach=0.5), 0.25).mach)
    0.125
    """
    w = float(weight)
    if not 0.0 <= w <= 1.0:
        raise ModelError(f"Mach blend weight {w} is outside [0, 1]")
    changes = {"mach": (1.0 - w) * float(m0.mach) + w * float(m1.mach)}
    for f in fields(m0):
        a, b = getattr(m0, f.name), getattr(m1, f.name)
        if f.name in ("mach", "source"):
            continue
        if "gaf" in f.name and a is not None:
            if b is None or np.shape(a) != np.shape(b):
                raise ModelError(f"{m1.source}: {f.name} has shape {np.shape(b)}, {m0.source} {np.shape(a)}")
            changes[f.name] = (1.0 - w) * np.asarray(a) + w * np.asarray(b)
        elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            if a is None or b is None or np.shape(a) != np.shape(b) or not np.array_equal(a, b):
                raise ModelError(f"{m0.source} and {m1.source} differ in {f.name}: cannot blend in Mach")
        elif a != b:
            raise ModelError(f"{m0.source} and {m1.source} differ in {f.name}: cannot blend in Mach")
    changes["source"] = f"{m0.source} ({1.0 - w:.3f}) + {m1.source} ({w:.3f})"
    return m0.replace(**changes)
