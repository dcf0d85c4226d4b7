"""Linear response to a vertical gust: the zones' force kernel, the ROM driven by it, the exact solution.

docs/method.md §11, §12, §14. The gust is upward (+Z, paper axes), its front at the model's
gust reference point x0 at ``start_s``; zone z meets it tau_z = (x_z - x0)/U later.

The ROM path: the p-transform ROM (mean-flight-path axes) of the model on its fine table
(``ModalModel.fine_model``) with the monitor loads as output rows
(:func:`aeroelastic_jsbsim.gusts.loads.add_load_outputs`), integrated exactly for inputs linear
between samples (scipy.signal.lsim), driven by the gust's generalized forces
(:func:`force_input_rom`, :func:`gust_force_histories`, :func:`convolution_gust_response`):
qbar IFFT[sum_z Q_g,z(k) exp(-i omega tau_z) W/U] (:func:`zone_transfer`, the one kernel of
the force path, also the coupled loop's) and the direct aerodynamic loads are computed exactly
without states; the ROM supplies the motion-induced aerodynamics (each root's first-order fit,
docs/method.md §4).

Exact (:func:`exact_gust_response`): the modal equations with the full Q(k) at every
frequency of the padded record,

    [-omega^2 mu + i omega gamma + kappa - qbar Q(k)] e = qbar sum_z Q_g,z(k) exp(-i omega tau_z) W(omega)/U,

station accelerations -omega^2 Phi_s e, loads qbar [Q_L e + sum_z Q_Lg,z exp(-i omega tau_z) W/U]
+ omega^2 M_L e, then an inverse FFT (the rfft of the sampled gust at x0, zero-padded to
``record_s`` so that the response has died out before it wraps around). The zones' delays are
exact phases and the phase left inside each zone is in its GAF, so this is the per-box exact
penetration phase at every tabulated k (sum_z Q_g,z exp(-i k (x_z - x0)/b) is the nose-
referenced gust GAF to round-off). The GAF are interpolated in k (cubic spline) on the fine
table; above its largest k they are extrapolated linearly and the input energy there is
reported. As in the ROM, the k = 0 force of steady translations and roll (f, g, h, phi) is
taken as zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.gusts.fields import GustField, OneMinusCosineField
from aeroelastic_jsbsim.gusts.loads import add_load_outputs, load_output_names
from aeroelastic_jsbsim.method.aero import GafTable
from aeroelastic_jsbsim.method.flutter import ZERO_STEADY_FORCE
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.statespace import ReducedOrderModel
from aeroelastic_jsbsim.model.modal import ModalModel

MIN_DT_S = 1e-5
"""Smallest gust time step (s): 100 kHz, far above any mode of a GAF table."""

MAX_SAMPLES = 2_000_000
"""Most samples of a gust time history (``duration_s / dt_s``), checked before anything runs."""

BYTES_PER_SAMPLE = 16 * 1024
"""Memory per sample of the exact and ROM responses (complex spectra of every output), bytes."""


@dataclass(frozen=True)
class GustCase:
    """A vertical gust on a time grid: a 1-cosine gust, or any gust field.

    Gradient H and peak velocity W (model units) of a 1-cosine gust, or ``field`` (any
    :class:`~aeroelastic_jsbsim.gusts.fields.GustField` in model units, its x = 0 at the gust
    reference point at start_s; gradient and amplitude are then unused); sampled over
    duration_s at dt_s.
    """

    gradient: float
    amplitude: float
    duration_s: float = 3.0
    dt_s: float = 0.002
    start_s: float = 0.5
    field: GustField | None = None

    def __post_init__(self):
        for name in ("gradient", "duration_s", "dt_s"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be positive and finite, got {v}")
        if not np.isfinite(self.amplitude):
            raise InputError(f"amplitude must be finite, got {self.amplitude}")
        if not (np.isfinite(self.start_s) and 0 <= self.start_s < self.duration_s):
            raise InputError(f"start_s must lie in [0, duration_s), got {self.start_s}")
        if self.duration_s / self.dt_s < 4:
            raise InputError(
                f"duration_s / dt_s must give at least 4 samples, got {self.duration_s / self.dt_s:g}"
            )
        if self.dt_s < MIN_DT_S:
            raise InputError(f"dt_s {self.dt_s:g} s is below the limit of {MIN_DT_S:g} s")
        if self.duration_s / self.dt_s > MAX_SAMPLES:
            raise InputError(
                f"duration_s / dt_s gives {self.duration_s / self.dt_s:.3g} samples, beyond the limit of "
                f"{MAX_SAMPLES:,} (each takes about {BYTES_PER_SAMPLE // 1024} kB: "
                f"{self.duration_s / self.dt_s * BYTES_PER_SAMPLE / 2**30:.3g} GiB)"
            )

    @property
    def gust_field(self) -> GustField:
        """The field: ``field``, or the 1-cosine gust of (gradient, amplitude) from x = 0."""
        return self.field if self.field is not None else OneMinusCosineField(self.gradient, self.amplitude)

    @property
    def time(self) -> np.ndarray:
        """Time grid (s), 0 to duration_s in steps of dt_s."""
        return np.arange(int(round(self.duration_s / self.dt_s)) + 1) * self.dt_s

    def velocity_at(self, t: np.ndarray, velocity: float, delay_s: float = 0.0) -> np.ndarray:
        """Gust velocity w_g (model units) at time t at a point delay_s behind x0.

        Parameters
        ----------
        t : numpy.ndarray
            Times (s).
        velocity : float
            U, true airspeed (model units per second): the field position is
            x = U (t - start_s - delay_s).
        delay_s : float
            The point's delay behind the gust reference point x0 (s).

        Returns
        -------
        numpy.ndarray, shape of ``t``
            w_g, + up (model units per second).

        Examples
        --------
        >>> case = GustCase(gradient=100.0, amplitude=10.0)
        >>> float(case.velocity_at(np.array([0.7]), 500.0)[0])  # x = 100 = H: the peak
        10.0
        """
        return self.gust_field.derivatives(velocity * (np.asarray(t) - self.start_s - delay_s))[0]

    def rate_at(self, t: np.ndarray, velocity: float, delay_s: float = 0.0) -> np.ndarray:
        """D w_g / dt at time t (model units per second squared): U dw/dx.

        Parameters
        ----------
        t : numpy.ndarray
            Times (s).
        velocity : float
            U, true airspeed (model units per second).
        delay_s : float
            The point's delay behind the gust reference point x0 (s).

        Returns
        -------
        numpy.ndarray, shape of ``t``
            dw_g/dt (model units per second squared).

        Examples
        --------
        >>> case = GustCase(gradient=100.0, amplitude=10.0)
        >>> abs(float(case.rate_at(np.array([0.7]), 500.0)[0])) < 1e-9  # zero at the peak
        True
        """
        x = velocity * (np.asarray(t) - self.start_s - delay_s)
        return velocity * self.gust_field.derivatives(x)[1]


@dataclass(frozen=True)
class GustResponse:
    """time (nt,) s; names; y (nt, n) model units; energy_above_table (exact only)."""

    time: np.ndarray
    names: tuple[str, ...]
    y: np.ndarray
    energy_above_table: float = 0.0

    def output(self, name: str) -> np.ndarray:
        """Time history of output ``name``.

        Parameters
        ----------
        name : str
            One of ``names``.

        Returns
        -------
        numpy.ndarray, shape (nt,)
            The output (model units).

        Raises
        ------
        KeyError
            An unknown output (the message names the outputs).
        """
        try:
            return self.y[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no output named {name!r}; outputs are {', '.join(self.names)}") from None


def _check_model(model: ModalModel) -> None:
    if not model.n_gust_zones:
        raise ValueError(f"{model.source}: the model has no gust zones (gust_zone_names)")


def zone_delays(model: ModalModel, velocity: float) -> np.ndarray:
    """tau_z = (x_z - x0) / U (s) of every zone.

    Parameters
    ----------
    model : ModalModel
        A model with gust zones.
    velocity : float
        True airspeed U (model units).

    Returns
    -------
    numpy.ndarray, shape (n_zones,)
        Delays (s).
    """
    return (np.asarray(model.gust_zone_x) - model.gust_reference_x) / velocity


def output_names(model: ModalModel) -> tuple[str, ...]:
    """``<station>_acc_Z``, the elastic coordinates by label, then the monitor loads.

    Parameters
    ----------
    model : ModalModel
        The model.

    Returns
    -------
    tuple of str
        The output names of the gust responses.
    """
    el = tuple(model.mode_labels[i] for i in model.elastic_indices)
    loads = load_output_names(model) if model.n_monitors else ()
    return tuple(f"{s}_acc_Z" for s in model.station_names) + el + loads


def exact_gust_response(
    model: ModalModel,
    density: float,
    velocity: float,
    case: GustCase,
    record_s: float | None = None,
    interpolation: str = "smooth",
    chunk: int = 1024,
) -> GustResponse:
    """The exact frequency-domain solution on the case's time grid (module docstring).

    Parameters
    ----------
    model : ModalModel
        A model with gust zones.
    density : float
        Air density (model units).
    velocity : float
        True airspeed (model units).
    case : GustCase
        The gust.
    record_s : float, optional
        Padded record (s), default max(8 duration, 60 s), rounded up to 2^n samples.
    interpolation : {"smooth", "linear"}
        GAF interpolation in k.
    chunk : int
        Frequencies solved per batch (memory).

    Returns
    -------
    GustResponse
        The outputs of :func:`output_names` and ``energy_above_table``.
    """
    return _spectral(model, density, velocity, case, record_s, interpolation, chunk, forces_only=False)


def gust_force_histories(
    model: ModalModel,
    density: float,
    velocity: float,
    case: GustCase,
    record_s: float | None = None,
    interpolation: str = "smooth",
    chunk: int = 1024,
) -> GustResponse:
    """The gust's own forces, exactly, by frequency-domain convolution (docs/method.md §11).

    The generalized forces ``force_<label>`` = qbar IFFT[sum_z Q_g,z(k) exp(-i omega tau_z) W/U]
    of every mode, and the direct aerodynamic gust loads of the monitors (load output names), on
    the case's time grid. No states: the gust is known in advance.

    Parameters
    ----------
    model : ModalModel
        A model with gust zones.
    density : float
        Air density (model units).
    velocity : float
        True airspeed (model units).
    case : GustCase
        The gust.
    record_s : float, optional
        Padded record (s), as :func:`exact_gust_response`.
    interpolation : {"smooth", "linear"}
        GAF interpolation in k.
    chunk : int
        Frequencies per batch.

    Returns
    -------
    GustResponse
        ``force_<label>`` per mode and the monitors' direct gust loads.
    """
    return _spectral(model, density, velocity, case, record_s, interpolation, chunk, forces_only=True)


def spectral_record(case: GustCase, velocity: float, record_s: float | None = None):
    """The padded record of the exact solutions: its length, the gust's spectrum, the frequencies.

    Parameters
    ----------
    case : GustCase
        The gust (its time grid and shape).
    velocity : float
        True airspeed (model units).
    record_s : float, optional
        Padded record (s), default max(8 duration, 60 s), rounded up to 2^n samples.

    Returns
    -------
    n : int
        Samples of the padded record.
    W : numpy.ndarray, shape (n // 2 + 1,)
        ``rfft`` of the gust velocity on the padded record.
    omegas : numpy.ndarray, shape (n // 2 + 1,)
        Its frequencies (rad/s).
    om : numpy.ndarray, shape (n // 2 + 1,)
        The same with the zero frequency moved to 1e-9 of the first (the quasi-steady limit).

    Examples
    --------
    >>> n, W, omegas, om = spectral_record(GustCase(50.0, 10.0, 1.0, 0.01, 0.2), 600.0)
    >>> n, float(omegas[0]), bool(om[0] > 0)
    (8192, 0.0, True)
    """
    nt, dt = case.time.size, case.dt_s
    rec = max(8 * case.duration_s, 60.0) if record_s is None else record_s
    n = int(2 ** np.ceil(np.log2(max(rec / dt, nt))))
    W = np.fft.rfft(case.velocity_at(np.arange(n) * dt, velocity))
    omegas = 2 * np.pi * np.fft.rfftfreq(n, dt)
    om = omegas.copy()
    om[0] = 1e-9 * om[1]
    return n, W, omegas, om


def unsteady_gaf(table: GafTable, k: np.ndarray, zero_cols) -> np.ndarray:
    """The table at ``k`` with its k = 0 value taken out of the columns ``zero_cols``.

    The columns of :data:`~aeroelastic_jsbsim.method.flutter.ZERO_STEADY_FORCE` (rigid-body
    coordinates whose steady displacement makes no aerodynamic force: f, g, h, phi) keep only
    their unsteady part (docs/method.md §2).

    Parameters
    ----------
    table : GafTable
        The GAF table.
    k : numpy.ndarray, shape (nk,)
        Reduced frequencies.
    zero_cols : sequence of int
        Columns whose R0 is removed (may be empty).

    Returns
    -------
    numpy.ndarray, shape (nk, rows, cols)
        Complex GAFs.
    """
    Q = table(k)
    if zero_cols:
        Q[:, :, zero_cols] -= table.lowk.R0[None, :, zero_cols]
    return Q


def _spectral(model, density, velocity, case, record_s, interpolation, chunk, forces_only):
    _check_model(model)
    fm = model.fine_model()
    t = case.time
    nt = t.size
    n, W, omegas, om = spectral_record(case, velocity, record_s)
    b, qbar = fm.ref_length, 0.5 * density * velocity**2
    N = fm.n_modes
    tabs = {"Q": GafTable(fm.k, fm.gaf, interpolation)}
    nm = fm.n_monitors
    gust_f = qbar * zone_transfer(fm, velocity, om, interpolation=interpolation, chunk=chunk)
    if nm:
        tabs["QL"] = GafTable(fm.k, fm.monitor_gaf.reshape(fm.k.size, 3 * nm, N), interpolation)
        qlz = fm.monitor_gust_zone_gaf.reshape(fm.k.size, 3 * nm, fm.n_gust_zones)
        gust_l = qbar * zone_transfer(fm, velocity, om, qlz, interpolation, chunk)
        M_L = fm.monitor_inertia.reshape(3 * nm, N)
    zero_cols = [i for i in (fm.index_of(lab) for lab in ZERO_STEADY_FORCE) if i is not None]
    phi_z = fm.station_modes[:, 2, :]
    el = fm.elastic_indices
    if forces_only:
        names = tuple(f"force_{lab}" for lab in fm.mode_labels) + (load_output_names(fm) if nm else ())
    else:
        names = output_names(fm)
    H = np.empty((om.size, len(names)), complex)
    for s0 in range(0, om.size, chunk):
        w = om[s0 : s0 + chunk]
        kr = w * b / velocity
        F = gust_f[s0 : s0 + chunk]
        direct = gust_l[s0 : s0 + chunk] if nm else None
        if forces_only:
            H[s0 : s0 + chunk] = F if not nm else np.hstack([F, direct])
            continue
        Q = unsteady_gaf(tabs["Q"], kr, zero_cols)
        Z = -(w**2)[:, None, None] * fm.mass + 1j * w[:, None, None] * fm.damping + fm.stiffness - qbar * Q
        e = np.linalg.solve(Z, F[:, :, None])[:, :, 0]
        parts = [-(w**2)[:, None] * (e @ phi_z.T), e[:, el]]
        if nm:
            QL = unsteady_gaf(tabs["QL"], kr, zero_cols)
            parts.append(qbar * np.einsum("wln,wn->wl", QL, e) + direct + (w**2)[:, None] * (e @ M_L.T))
        H[s0 : s0 + chunk] = np.hstack(parts)
    y = np.fft.irfft(H * W[:, None], n, axis=0)[:nt]
    k_max = fm.k[-1] * velocity / b
    power = np.abs(W) ** 2
    above = float(power[omegas > k_max].sum() / max(power.sum(), np.finfo(float).tiny))
    return GustResponse(t, names, y, above)


def force_input_rom(
    model: ModalModel,
    density: float,
    velocity: float,
    interpolation: str = "smooth",
    static_correction: bool = True,
) -> ReducedOrderModel:
    """The p-transform ROM (mfp axes, fine table) driven by generalized forces.

    Its inputs are ``gust_force_<label>`` (per unit qbar: a unit input is a generalized force qbar on that
    mode), with the monitor loads as outputs (their inertial part only for these inputs: the
    direct aerodynamic gust loads come with the forces, :func:`gust_force_histories`).
    ``static_correction``: :func:`~aeroelastic_jsbsim.method.ptransform.build_rom`'s.
    ``docs/method.md §7, §11``.

    Parameters
    ----------
    model : ModalModel
        A model with gust zones (its fine table is used, :func:`force_input_model`).
    density : float
        Air density (model units).
    velocity : float
        U, true airspeed (model units).
    interpolation : str
        The GAF table's interpolation in k.
    static_correction : bool
        Apply the ROM's static correction.

    Returns
    -------
    ReducedOrderModel
        Inputs ``gust_force_<label>``, one per mode; outputs with the monitor loads when the
        model has monitors.

    Raises
    ------
    ConvergenceError, ValueError
        As :func:`~aeroelastic_jsbsim.method.ptransform.build_rom`: naming the mode and the
        condition, when the ROM cannot be built.
    """
    fake = force_input_model(model)
    rom = build_rom(fake, density, velocity, "mfp", interpolation, static_correction=static_correction)
    return add_load_outputs(rom, fake, interpolation) if fake.n_monitors else rom


def force_input_model(model: ModalModel) -> ModalModel:
    """The fine-table model whose gust inputs are unit generalized forces.

    One gust column ``force_<label>`` per mode, the identity at every k (a unit input is a
    generalized force qbar on that mode, in the model's units), no direct gust loads at the
    monitors; the ROM built from it (any axes) is :func:`force_input_rom` or, in body axes, the
    coupled loop's ROM on the force path (docs/method.md §7, §11).

    Parameters
    ----------
    model : ModalModel
        A model with gust zones.

    Returns
    -------
    ModalModel
        The force-input model.
    """
    fm = model.fine_model()
    n, nk = fm.n_modes, fm.k.size
    return fm.replace(
        gust_gaf=np.broadcast_to(np.eye(n, dtype=complex), (nk, n, n)).copy(),
        gust_names=tuple(f"force_{lab}" for lab in fm.mode_labels),
        monitor_gust_gaf=np.zeros((nk, fm.n_monitors, 3, n), complex),
    )


def fft_length(nt: int, dt_s: float, pad_s: float = 10.0) -> int:
    """The FFT length of :func:`zone_force_history`: a power of two >= nt + pad_s / dt_s.

    Parameters
    ----------
    nt : int
        Samples in the record.
    dt_s : float
        Sample time (s).
    pad_s : float
        Zero padding after the record (s), so that the response dies out before it wraps.

    Returns
    -------
    int
        The FFT length (at least 4).

    Examples
    --------
    >>> fft_length(1500, 0.002)  # 1500 + 5000 samples -> 8192
    8192
    """
    return int(2 ** np.ceil(np.log2(max(nt + pad_s / dt_s, 4))))


def zone_transfer(
    model: ModalModel,
    velocity: float,
    omega: np.ndarray,
    zone_gaf: np.ndarray | None = None,
    interpolation: str = "smooth",
    chunk: int = 1024,
) -> np.ndarray:
    """The zones' gust force per unit qbar and unit gust velocity: the one kernel of the force path.

    H_n(omega) = sum_z Q_g,z(k) exp(-i omega tau_z) / U (docs/method.md §11): the force on mode n
    over qbar for a unit gust velocity met at the gust reference point, each zone delayed by
    tau_z = (x_z - x0) / U (:func:`zone_delays`) and referenced at its own leading edge; the
    zone GAF of the fine table (:meth:`~.ModalModel.fine_model`) interpolated in k
    (:class:`~aeroelastic_jsbsim.method.aero.GafTable`, linear beyond the table's k_max).

    Parameters
    ----------
    model : ModalModel
        A model with gust zones.
    velocity : float
        U, true airspeed (model units).
    omega : numpy.ndarray, shape (nw,)
        Angular frequencies (rad/s), > 0 (k = omega b / U).
    zone_gaf : numpy.ndarray, shape (nk_fine, n_out, n_zones), optional
        Another zone GAF on the fine table in place of ``gust_zone_gaf`` (the monitors'
        ``monitor_gust_zone_gaf`` reshaped: the direct gust loads).
    interpolation : str
        The GAF table's interpolation in k.
    chunk : int
        Frequencies evaluated at a time.

    Returns
    -------
    numpy.ndarray, shape (nw, n_out)
        Complex; n_out = n_modes by default.
    """
    _check_model(model)
    fm = model.fine_model()
    om = np.asarray(omega, float)
    tau = zone_delays(fm, velocity)
    tab = GafTable(fm.k, fm.gust_zone_gaf if zone_gaf is None else zone_gaf, interpolation)
    out = np.empty((om.size, tab.table.shape[1]), complex)
    for s0 in range(0, om.size, chunk):
        w = om[s0 : s0 + chunk]
        delay = np.exp(-1j * w[:, None] * tau[None, :]) / velocity
        out[s0 : s0 + chunk] = np.einsum("wnz,wz->wn", tab(w * fm.ref_length / velocity), delay)
    return out


@dataclass(frozen=True)
class ZoneForceKernel:
    """The force path's kernel on one FFT grid: sampled gust at the reference point -> forces.

    ``transfer`` (n // 2 + 1, n_out) is :func:`zone_transfer` (optionally a weighted sum over
    the Mach table's models) on the rfft frequencies of n samples of dt_s; :meth:`history`
    applies it to a record shorter than n (zero-padded).
    """

    transfer: np.ndarray
    n: int
    dt_s: float

    @classmethod
    def build(cls, models_weights, velocity: float, dt_s: float, n: int, zone_gaf=None) -> ZoneForceKernel:
        """The kernel of the models (a sequence of (ModalModel, weight)) for n samples of dt_s.

        Parameters
        ----------
        models_weights : sequence of (ModalModel, float)
            Models with gust zones and their weights (the Mach interpolation's; sum 1).
        velocity : float
            U, true airspeed (model units).
        dt_s : float
            Sample time (s).
        n : int
            FFT length (:func:`fft_length`).
        zone_gaf : numpy.ndarray, shape (nk_fine, n_out, n_zones), optional
            Another zone GAF in place of the models' ``gust_zone_gaf`` (:func:`zone_transfer`).

        Returns
        -------
        ZoneForceKernel
            ``transfer`` of shape (n // 2 + 1, n_out).
        """
        om = 2 * np.pi * np.fft.rfftfreq(int(n), dt_s)
        om[0] = 1e-9 * om[1]
        h = sum(w * zone_transfer(m, velocity, om, zone_gaf) for m, w in models_weights)
        return cls(np.asarray(h), int(n), float(dt_s))

    def history(self, w_ref: np.ndarray, orders: int = 3) -> np.ndarray:
        """[s, s_dot, s_ddot] of the record ``w_ref`` (nt <= n samples, 0 before).

        Only the first ``orders`` are computed (the others stay 0).

        Parameters
        ----------
        w_ref : numpy.ndarray, shape (nt,)
            Gust velocity at the gust reference point, sampled at ``dt_s`` (model units).
        orders : int
            How many of s, s_dot, s_ddot to compute (1 to 3).

        Returns
        -------
        numpy.ndarray, shape (nt, n_out, 3)
            The generalized gust forces per unit qbar and their first two time derivatives.

        Raises
        ------
        ValueError
            A record longer than the kernel's n samples.

        Examples
        --------
        A unit transfer (the force is the gust itself) returns the record:

        >>> kernel = ZoneForceKernel(np.ones((33, 1), complex), 64, 0.01)
        >>> w = np.sin(np.linspace(0.0, np.pi, 20)) ** 2
        >>> bool(np.allclose(kernel.history(w, orders=1)[:, 0, 0], w))
        True
        """
        w_ref = np.asarray(w_ref, float).reshape(-1)
        nt = w_ref.size
        if nt > self.n:
            raise ValueError(f"a record of {nt} samples is longer than the kernel's {self.n}")
        # the spectra one row per output (n_out, n // 2 + 1): each inverse FFT on contiguous
        # lines, about twice as fast as along the first axis, and the same bits
        spec = np.multiply(self.transfer.T, np.fft.rfft(w_ref, self.n)[None, :], order="C")
        iw = 2j * np.pi * np.fft.rfftfreq(self.n, self.dt_s)
        iw[-1] = 0.0  # the Nyquist line's derivative is not real: dropped (n is even)
        out = np.zeros((nt, spec.shape[0], 3))
        for j in range(orders):
            out[:, :, j] = np.fft.irfft(spec, self.n, axis=1)[:, :nt].T
            if j + 1 < orders:
                spec *= iw
        return out


def zone_force_history(
    model: ModalModel,
    velocity: float,
    w_ref: np.ndarray,
    dt_s: float,
    pad_s: float = 10.0,
    zone_gaf: np.ndarray | None = None,
    transfer: np.ndarray | None = None,
    orders: int = 3,
) -> np.ndarray:
    """Generalized gust forces per unit qbar, and their two time derivatives, of a sampled gust.

    s_n(t) = IFFT[sum_z Q_g,z(k) exp(-i omega tau_z) W(omega) / U] (docs/method.md §11,
    :func:`zone_transfer`), the force on mode n over qbar, from the vertical gust ``w_ref``
    met at the gust reference point (zero before its first sample), by FFT on the zero-padded
    record (:class:`ZoneForceKernel`); s_dot and s_ddot by i omega and -omega^2 on the same
    spectrum.

    Parameters
    ----------
    model : ModalModel
        A model with gust zones (``gust_zone_names``).
    velocity : float
        U, true airspeed (model units).
    w_ref : numpy.ndarray, shape (nt,)
        Vertical gust (+Z up) at the reference point at times i dt_s (model units).
    dt_s : float
        Sample time (s).
    pad_s : float
        Zeros appended (s) before the FFT, so that the response dies out before it wraps.
    interpolation : {"smooth", "linear"}
        GAF interpolation in k.
    chunk : int
        Frequencies per batch.
    zone_gaf : numpy.ndarray, shape (nk_fine, n_out, n_zones), optional
        Another zone GAF on the fine table in place of ``gust_zone_gaf`` (e.g. the monitor
        loads' ``monitor_gust_zone_gaf`` reshaped): then n_out columns instead of n_modes.
    transfer : numpy.ndarray, shape (n // 2 + 1, n_out), optional
        The transfer function already computed (:func:`zone_transfer` for this U, dt_s and
        an even n >= nt, e.g. :func:`fft_length`, or a Mach blend of them); then ``model``,
        ``zone_gaf`` and ``pad_s`` are not used (n is the transfer's).
    orders : int
        How many of [s, s_dot, s_ddot] to compute (1 to 3); the others are left zero.

    Returns
    -------
    numpy.ndarray, shape (nt, n_out, 3)
        [s, s_dot, s_ddot] per mode (dimensionless, 1/s, 1/s^2), modes in model order.

    Examples
    --------
    >>> from aeroelastic_jsbsim.model.modal import load_model  # doctest: +SKIP
    >>> m = load_model("aircraft/flex737/flex737_M060.npz")  # doctest: +SKIP
    >>> zone_force_history(m, 622.0, np.ones(100), 0.002).shape  # doctest: +SKIP
    (100, 26, 3)
    """
    w_ref = np.asarray(w_ref, float).reshape(-1)
    if transfer is None:
        n = fft_length(w_ref.size, dt_s, pad_s)
        return ZoneForceKernel.build([(model, 1.0)], velocity, dt_s, n, zone_gaf).history(w_ref, orders)
    n = 2 * (transfer.shape[0] - 1)  # the grid the transfer was computed on (n even)
    return ZoneForceKernel(np.asarray(transfer), n, float(dt_s)).history(w_ref, orders)


def convolution_gust_response(
    model: ModalModel,
    rom: ReducedOrderModel,
    forces: GustResponse,
    density: float,
    velocity: float,
    names=None,
) -> GustResponse:
    """Response of :func:`force_input_rom` to the gust forces of :func:`gust_force_histories`.

    The motion-induced aerodynamics from the ROM, the gust's own forces and direct loads exact.

    Parameters
    ----------
    model : ModalModel
        The model with gust zones.
    rom : ReducedOrderModel
        Its :func:`force_input_rom`.
    forces : GustResponse
        From :func:`gust_force_histories`.
    density : float
        Air density (model units).
    velocity : float
        True airspeed (model units).
    names : sequence of str, optional
        Outputs (default :func:`output_names`).

    Returns
    -------
    GustResponse
        The outputs on the forces' time grid.
    """
    from scipy.signal import lsim

    qbar = 0.5 * density * velocity**2
    t = forces.time
    labels = model.mode_labels
    cols = [rom.input_names.index(f"gust_force_{lab}") for lab in labels]
    u = np.column_stack([forces.output(f"force_{lab}") / qbar for lab in labels])
    names = output_names(model) if names is None else tuple(names)
    rows = [rom.index(o, "output") for o in names]
    _, y, _ = lsim((rom.A, rom.B[:, cols], rom.C[rows], rom.D[np.ix_(rows, cols)]), u, t)
    y = np.reshape(y, (t.size, len(rows))).copy()
    for j, name in enumerate(names):
        if name in forces.names:  # direct aerodynamic gust loads
            y[:, j] += forces.output(name)
    return GustResponse(t, names, y)


def compare(rom: GustResponse, exact: GustResponse) -> dict:
    """Peak and largest errors of every output, relative to the exact peak.

    Parameters
    ----------
    rom : GustResponse
        The ROM's response.
    exact : GustResponse
        The exact one (same outputs and grid).

    Returns
    -------
    dict
        ``peak_error``: output -> signed (max|rom| - max|exact|)/max|exact|; ``largest_error``:
        output -> max|rom - exact| / max|exact|.
    """
    out = {"peak_error": {}, "largest_error": {}}
    for name in exact.names:
        ref, y = exact.output(name), rom.output(name)
        peak = max(np.max(np.abs(ref)), np.finfo(float).tiny)
        out["peak_error"][name] = float((np.max(np.abs(y)) - peak) / peak)
        out["largest_error"][name] = float(np.max(np.abs(y - ref)) / peak)
    return out


def loop_increment_reference(
    rom: ReducedOrderModel,
    increments,
    model: ModalModel,
    inputs: np.ndarray,
    input_names,
    time_s: np.ndarray,
    stations,
) -> np.ndarray:
    """The linear counterpart of the coupled loop's flexible-minus-rigid station accelerations.

    The body-axis ROM's response (its ``<station>_acc_Z`` rows) to the inputs, minus the
    rigid-body accelerations at the stations of its quasi-steady system (A_QS, B_QS,
    docs/method.md §7: the elastic states residualized, rigid-body motion only, as the rigid
    run publishes), both integrated exactly for inputs linear between samples.

    Parameters
    ----------
    rom : ReducedOrderModel
        Body-axis ROM (states u v w p q r phi theta and the elastic ones).
    increments : increments.Increments
        ``dynamic_increments(rom)``.
    model : ModalModel
        The modal model (station translations of the rigid modes).
    inputs : numpy.ndarray, shape (nt, n_in)
        Static input histories (for the force path: the generalized forces per unit qbar).
    input_names : sequence of str
        The ROM inputs they drive.
    time_s : numpy.ndarray, shape (nt,)
        Uniform time grid (s), from 0.
    stations : sequence of str
        Station names.

    Returns
    -------
    numpy.ndarray, shape (nt, n_stations)
        Vertical acceleration increments (paper Z up, model units per s^2).
    """
    from scipy.signal import lsim

    f = np.asarray(inputs, float)
    t = np.asarray(time_s, float)
    cols = [rom.input_names.index(n) for n in input_names]
    rows = [rom.index(f"{s}_acc_Z", "output") for s in stations]
    _, y_full, _ = lsim((rom.A, rom.B[:, cols], rom.C[rows], rom.D[np.ix_(rows, cols)]), f, t)
    inc = increments
    s_pos = [list(inc.s_idx).index(c) for c in cols]
    b_qs = inc.B_QS[:, s_pos]
    nr = inc.r_idx.size
    _, _, z_r = lsim((inc.A_QS, b_qs, np.eye(nr), np.zeros((nr, len(cols)))), f, t)
    z_r = np.reshape(z_r, (t.size, nr))
    zdot = z_r @ inc.A_QS.T + f @ b_qs.T
    rn = [rom.state_names[i] for i in inc.r_idx]
    u = rom.velocity

    def col(a, name):
        return a[:, rn.index(name)] if name in rn else np.zeros(t.size)

    # rigid-mode accelerations (docs/method.md §6): f = u', g = v' - U r, h = w' + U q; rotations p', q', r'
    acc = {
        "f": col(zdot, "u"),
        "g": col(zdot, "v") - u * col(z_r, "r"),
        "h": col(zdot, "w") + u * col(z_r, "q"),
        "phi": col(zdot, "p"),
        "theta": col(zdot, "q"),
        "psi": col(zdot, "r"),
    }
    names = list(model.station_names)
    y_qs = np.zeros((t.size, len(rows)))
    for j, s in enumerate(stations):
        for lab, a in acc.items():
            i = model.index_of(lab)
            if i is not None:
                y_qs[:, j] += model.station_modes[names.index(s), 2, i] * a
    return np.reshape(y_full, (t.size, len(rows))) - y_qs
