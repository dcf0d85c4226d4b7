"""The exact linear reference: the modal equations with the full Q(k) (docs/method.md §14).

Frequency domain: freqresp.direct_response (station accelerations per unit input, the GAF
interpolated in k, no approximation in frequency). Time domain, for a given input history
u(t) sampled at dt from t = 0 (zero before), by inverse FFT:

    y(t) = IFFT[ H(omega) U(omega) ],   omega = 2 pi rfftfreq(n, dt),

with the record zero-padded to ``record_s`` so that the response has died out before it wraps
around (no window). The acceleration transfer vanishes at omega = 0 for a model whose
displacement transfer grows no faster than 1/omega (free rigid-body modes with aerodynamic
damping, or a clamped model); the 0 Hz bin is evaluated at a tiny positive omega instead of
dividing by zero. Above the largest tabulated k the GAF are extrapolated linearly (aero); the
fraction of the input's energy there is returned, and should be negligible.

Convergence is the caller's check (tests/test_exact.py): halving dt and doubling the record
must not change the response. The reference is valid only where the model is stable (the
inverse transform along the imaginary axis of a system with a pole in the right half-plane is
not causal).

The same input drives a state-space model (:func:`rom_time_response`) with the rate and
acceleration inputs taken spectrally from the same padded record, and the state equation
integrated exactly for inputs linear between samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroelastic_jsbsim.errors import InputKeyError
from aeroelastic_jsbsim.method.freqresp import direct_response
from aeroelastic_jsbsim.model.modal import ModalModel


@dataclass(frozen=True)
class TimeResponse:
    """Station accelerations against time (paper axes, model units per second squared).

    Attributes
    ----------
    t : numpy.ndarray, shape (nt,)
        Time (s).
    y : numpy.ndarray, shape (nt, n_outputs)
        The outputs (m/s^2 or ft/s^2, paper axes X aft, Y starboard, Z up).
    output_names : tuple of str
        ``<station>_acc_X|Y|Z``.
    energy_above_table : float
        Fraction of the input's energy above the largest tabulated k (exact reference only;
        0 for a state-space model).
    """

    t: np.ndarray
    y: np.ndarray
    output_names: tuple[str, ...]
    energy_above_table: float = 0.0

    def output(self, name: str) -> np.ndarray:
        """One output's history.

        Parameters
        ----------
        name : str
            An output name, e.g. ``"tip_acc_Z"``.

        Returns
        -------
        numpy.ndarray, shape (nt,)
            Its samples (m/s^2 or ft/s^2).

        Raises
        ------
        KeyError
            Naming the output and the choices, when there is none of that name.
        """
        try:
            return self.y[:, self.output_names.index(name)]
        except ValueError:
            raise InputKeyError(
                f"no output named {name!r}; outputs are {', '.join(self.output_names)}"
            ) from None


def _record(u: np.ndarray, dt: float, record_s: float | None) -> int:
    u = np.asarray(u, float)
    if u.ndim != 1 or u.size < 2 or not np.all(np.isfinite(u)):
        raise ValueError("input history u must be a finite 1-D array of at least 2 samples")
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"time step dt must be positive, got {dt}")
    n_rec = u.size if record_s is None else int(np.ceil(record_s / dt))
    if n_rec < u.size:
        raise ValueError(f"record_s {record_s} is shorter than the input history ({u.size * dt:g} s)")
    return int(2 ** np.ceil(np.log2(n_rec)))


def time_response(
    model: ModalModel,
    density: float,
    velocity: float,
    input_name: str,
    u: np.ndarray,
    dt: float,
    record_s: float | None = None,
    stations=None,
    interpolation: str = "smooth",
) -> TimeResponse:
    """Exact time response of the station accelerations to one input history (module docstring).

    Parameters
    ----------
    model : ModalModel
        The modal model (its own units).
    density, velocity : float
        Flight condition (kg/m^3 and m/s, or slug/ft^3 and ft/s).
    input_name : str
        A control (u in rad) or ``gust_<g>`` (u in wg/U).
    u : numpy.ndarray, shape (nt,)
        Input samples at t = 0, dt, 2 dt, ... (zero before t = 0 and after the last).
    dt : float
        Time step (s).
    record_s : float, optional
        Padded record length (s, >= nt dt; rounded up to a power of two samples).
    stations : sequence of str, optional
        Station names (default all).
    interpolation : {"smooth", "linear"}
        GAF interpolation in k.

    Returns
    -------
    TimeResponse
        Over the input's own window (nt samples).

    Raises
    ------
    ValueError
        For a bad input history, time step or record length (named).

    Examples
    --------
    >>> import numpy as np
    >>> from aeroelastic_jsbsim.sources.examples import typical_section
    >>> t = np.arange(0, 4, 0.01); u = np.where((t > 0.5) & (t < 1.0), 0.01, 0.0)
    >>> r = time_response(typical_section(flap=True), 1.225, 40.0, "flap", u, 0.01, 40.0)
    >>> r.y.shape
    (400, 9)
    """
    n = _record(u, dt, record_s)
    nt = np.size(u)
    U = np.fft.rfft(np.asarray(u, float), n)
    omegas = 2 * np.pi * np.fft.rfftfreq(n, dt)
    om = omegas.copy()
    om[0] = 1e-9 * om[1]
    H = direct_response(model, density, velocity, input_name, om, stations, interpolation)
    y = np.fft.irfft(H * U[:, None], n, axis=0)[:nt]
    names = list(model.station_names) if stations is None else list(stations)
    k_max = model.k[-1] * velocity / model.ref_length
    power = np.abs(U) ** 2
    above = float(power[omegas > k_max].sum() / max(power.sum(), np.finfo(float).tiny))
    return TimeResponse(np.arange(nt) * dt, y, tuple(f"{s}_acc_{a}" for s in names for a in "XYZ"), above)


def spectral_derivatives(u: np.ndarray, dt: float, n: int, order: int = 2) -> list[np.ndarray]:
    """Compute u and its first ``order`` time derivatives on the padded record (by FFT).

    Parameters
    ----------
    u : numpy.ndarray, shape (nt,)
        Samples at t = 0, dt, 2 dt, ... (any unit).
    dt : float
        Time step (s).
    n : int
        Padded record length (samples, >= nt).
    order : int
        Highest derivative.

    Returns
    -------
    list of numpy.ndarray, each shape (nt,)
        u, du/dt, ... (unit of u per s^d), over the input's window.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(64) * 0.1
    >>> u, du, ddu = spectral_derivatives(np.sin(2 * np.pi * t / 6.4), 0.1, 64)
    >>> bool(np.allclose(du, 2 * np.pi / 6.4 * np.cos(2 * np.pi * t / 6.4)))
    True
    """
    U = np.fft.rfft(np.asarray(u, float), n)
    s = 2j * np.pi * np.fft.rfftfreq(n, dt)
    nt = np.size(u)
    return [np.fft.irfft(U * s**d, n)[:nt] for d in range(order + 1)]


def rom_time_response(
    rom, input_name: str, u: np.ndarray, dt: float, record_s: float | None = None, outputs=None
) -> TimeResponse:
    """Response of a state-space model (p-transform or RFA) to the same input history.

    The input's columns and those of its rate and acceleration (the ROM's explicit input
    groups, docs/method.md §16) take u and its spectral derivatives on the padded record, as
    the exact reference sees them; the state equation is integrated exactly for inputs linear
    between samples (scipy.signal.lsim).

    Parameters
    ----------
    rom : ReducedOrderModel
        The state-space model.
    input_name : str
        The static input driven (a control, rad, or ``gust_<g>``, wg/U).
    u : numpy.ndarray, shape (nt,)
        Input samples at t = 0, dt, 2 dt, ...
    dt : float
        Time step (s).
    record_s : float, optional
        Padded record length for the spectral derivatives (s).
    outputs : sequence of str, optional
        Output names (default all station accelerations of the model).

    Returns
    -------
    TimeResponse
        Over the input's window (nt samples); ``energy_above_table`` is 0.

    Raises
    ------
    KeyError
        Naming the input or output, when the model has none of that name.
    """
    from scipy.signal import lsim

    n = _record(u, dt, record_s)
    derivs = spectral_derivatives(u, dt, n)
    groups = {g.name: g for g in rom.input_derivatives()}  # the explicit input groups (§16)
    if input_name not in groups:
        raise InputKeyError(f"no input named {input_name!r}; inputs are {', '.join(groups)}")
    g = groups[input_name]
    pairs = [(c, d) for c, d in ((g.col, 0), (g.col_rate, 1), (g.col_accel, 2)) if c is not None]
    cols, sig = [c for c, _ in pairs], [derivs[d] for _, d in pairs]
    names = [o for o in rom.output_names if "_acc_" in o] if outputs is None else list(outputs)
    rows = [rom.index(o, "output") for o in names]
    nt = np.size(u)
    t = np.arange(nt) * dt
    _, y, _ = lsim((rom.A, rom.B[:, cols], rom.C[rows], rom.D[np.ix_(rows, cols)]), np.column_stack(sig), t)
    return TimeResponse(t, np.reshape(y, (nt, len(rows))), tuple(names))


def peak_error(ref: np.ndarray, other: np.ndarray) -> float:
    """Largest |other - ref| over the record, relative to the peak |ref|.

    Parameters
    ----------
    ref, other : array_like, same shape
        The reference and the compared histories.

    Returns
    -------
    float
        max |other - ref| / max |ref| (dimensionless).

    Examples
    --------
    >>> peak_error([0.0, 2.0, -1.0], [0.0, 2.1, -1.0])
    0.05
    """
    ref, other = np.asarray(ref), np.asarray(other)
    return float(np.max(np.abs(other - ref)) / max(np.max(np.abs(ref)), np.finfo(float).tiny))
