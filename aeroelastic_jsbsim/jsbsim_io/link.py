"""A thin wrapper of JSBSim's ``FGFDMExec``.

Bound property nodes, initial conditions, trim, mass properties, the external force and
moment, silenced C++ output.

Units: JSBSim works in ft, slug, lbf, rad, s; every conversion is in :mod:`~.units`.
Verified on JSBSim 1.3.3 (tests/test_jsbsim_link.py pins each item): external-reaction
properties ``external_reactions/NAME/{x,y,z,magnitude,location-[xyz]-in}`` and
``.../{l,m,n,magnitude-lbsft}``, force = magnitude * (x, y, z) not normalised at run time;
only the first ``<external_reactions>`` block is read; ``accelerations/{u,v,w}dot-ft_sec2``
and ``{p,q,r}dot-rad_sec2`` are body-axis derivatives (``{u,v,w}idot`` are inertial-frame
components), so an injected force changes them by exactly F/m and J^-1 M on the same frame.
JSBSim's ``run()`` first integrates the state with the derivatives of the previous frame, then
evaluates all forces at the new state: a force written after reading the state at t_k acts on
the derivatives at t_{k+1} (:mod:`~.coupler` predicts for that).
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import re
import sys
import tempfile
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim import units
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import (
    PUBLISH_ROOT,
    AugmentedAircraft,
    JSBSimInputError,
    JSBSimLinkError,
    build_augmented_aircraft,
    script_aircraft_name,
)
from aeroelastic_jsbsim.model.rigid import MassProperties

try:  # jsbsim is a hard dependency of the package, but keep import errors readable.
    import jsbsim
except ImportError as exc:  # pragma: no cover
    raise ImportError("aeroelastic_jsbsim.jsbsim_io.link needs the 'jsbsim' package (>= 1.3.3)") from exc

__all__ = ["JSBSimInputError", "JSBSimLinkError", "TrimError", "JSBSimLink"]


class TrimError(JSBSimInputError):
    """JSBSim's trim did not converge."""


# ---------------------------------------------------------------------------------------
# 2. The FGFDMExec wrapper
# ---------------------------------------------------------------------------------------

TRIM_MODES = {
    "longitudinal": jsbsim.TrimMode.LONGITUDINAL,
    "level": jsbsim.TrimMode.FULL,
    "full": jsbsim.TrimMode.FULL,
    "ground": jsbsim.TrimMode.GROUND,
    "pullup": jsbsim.TrimMode.PULLUP,
    "pull-up": jsbsim.TrimMode.PULLUP,
    "turn": jsbsim.TrimMode.TURN,
}
"""Trim mode names -> ``jsbsim.TrimMode`` (LONGITUDINAL=0, FULL=1, GROUND=2, PULLUP=3, TURN=5)."""

BODY_STATE_PROPERTIES = (
    "velocities/u-fps",
    "velocities/v-fps",
    "velocities/w-fps",
    "velocities/p-rad_sec",
    "velocities/q-rad_sec",
    "velocities/r-rad_sec",
    "attitude/phi-rad",
    "attitude/theta-rad",
    "attitude/psi-rad",
    "aero/alpha-rad",
    "aero/beta-rad",
)
BODY_ACCEL_PROPERTIES = (
    "accelerations/udot-ft_sec2",
    "accelerations/vdot-ft_sec2",
    "accelerations/wdot-ft_sec2",
    "accelerations/pdot-rad_sec2",
    "accelerations/qdot-rad_sec2",
    "accelerations/rdot-rad_sec2",
    "velocities/phidot-rad_sec",
    "velocities/thetadot-rad_sec",
)
"""Body-axis derivatives: ``{u,v,w}dot`` are d/dt in the body frame of the ground-relative
velocity in body axes (ft/s^2), ``{p,q,r}dot`` likewise (rad/s^2); then Euler angle rates."""
WIND_BODY_PROPERTIES = (
    ("velocities/u-fps", "velocities/u-aero-fps"),
    ("velocities/v-fps", "velocities/v-aero-fps"),
    ("velocities/w-fps", "velocities/w-aero-fps"),
)


@dataclass(frozen=True)
class BodyState:
    """JSBSim body-axis state (x fwd, y right, z down). Velocities relative to the ground."""

    u_fps: float
    v_fps: float
    w_fps: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float
    phi_rad: float
    theta_rad: float
    psi_rad: float
    alpha_rad: float
    beta_rad: float


@dataclass(frozen=True)
class TrimResult:
    """What the trim found. Angles rad; throttles and trim commands normalised (-1..1/0..1)."""

    mode: str
    altitude_ft: float
    kcas: float
    mach: float
    vtrue_fps: float
    qbar_psf: float
    alpha_rad: float
    beta_rad: float
    theta_rad: float
    phi_rad: float
    elevator_rad: float
    pitch_trim_norm: float
    aileron_cmd_norm: float
    rudder_cmd_norm: float
    throttle_norm: tuple[float, ...]
    nz_g: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float


_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_REASON_PATTERNS = ("could not open", "unable to open", "not found", "error", "cannot", "failed")


class CapturedOutput:
    """What JSBSim wrote while silenced (:func:`silenced_output`); ``text`` is filled on exit."""

    text: str = ""

    def reason(self, patterns: Sequence[str] = _REASON_PATTERNS) -> str | None:
        r"""The first line naming JSBSim's reason for a failure (ANSI colours stripped).

        Parameters
        ----------
        patterns : sequence of str
            Lower-case phrases searched for, in order (``"could not open"``, ..., ``"failed"``).

        Returns
        -------
        str or None
            The first line holding the first phrase found; None when none is.

        Examples
        --------
        >>> out = CapturedOutput()
        >>> out.text = "JSBSim startup beginning ...\nCould not open file: x.xml\n"
        >>> out.reason()
        'Could not open file: x.xml'
        """
        lines = [_ANSI.sub("", ln).strip() for ln in self.text.splitlines()]
        for pat in patterns:
            for ln in lines:
                if pat.lower() in ln.lower():
                    return ln
        return None


@contextlib.contextmanager
def silenced_output(stderr: bool = False):
    """Redirect the process's file descriptor 1 (and 2 with ``stderr``) to a temporary file.

    JSBSim writes its banner, trim reports, errors and the 737's socket messages with C++
    streams, whatever the debug level, so silencing it takes the file descriptors; Python's
    ``sys.stdout`` (and ``sys.stderr``) are redirected too, and both are captured.

    Parameters
    ----------
    stderr : bool
        Redirect file descriptor 2 too.

    Yields
    ------
    CapturedOutput
        Its ``text`` holds what was written (for JSBSim's own reason when a call fails),
        filled when the context exits.

    Examples
    --------
    >>> with silenced_output() as out:
    ...     print("Trim Results: failed")
    >>> out.reason()
    'Trim Results: failed'
    """
    captured = CapturedOutput()
    libc = None
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None)
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        fd = 1
    fds = [fd, 2] if stderr else [fd]
    saved = [os.dup(f) for f in fds]
    py = io.StringIO()  # JSBSim's Python module also writes some messages through sys.stdout
    try:
        with tempfile.TemporaryFile() as sink:
            for f in fds:
                os.dup2(sink.fileno(), f)
            try:
                with (
                    contextlib.redirect_stdout(py),
                    contextlib.redirect_stderr(py) if stderr else contextlib.nullcontext(),
                ):
                    yield captured
            finally:
                if libc is not None:
                    libc.fflush(None)
                for f, sv in zip(fds, saved, strict=True):
                    os.dup2(sv, f)
                sink.seek(0)
                captured.text = sink.read(1 << 20).decode("utf-8", "replace") + py.getvalue()
    finally:
        for sv in saved:
            os.close(sv)


def read_mass_properties(fdm) -> MassProperties:
    """JSBSim's current mass properties, as :class:`~.MassProperties`.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        With a model loaded (and usually trimmed).

    Returns
    -------
    MassProperties
        ``mass`` slug; ``cg`` (3,) structural frame (x aft, y right, z up), inches;
        ``inertia`` (3, 3) JSBSim's body-axis inertia matrix J about the CG (``M = J w_dot``,
        x fwd, y right, z down), slug ft^2 (:func:`~.inertia_jsbsim_to_paper` for paper
        axes).

    Examples
    --------
    >>> link = JSBSimLink("737")
    >>> mp = read_mass_properties(link.fdm)
    >>> mp.cg.shape, mp.inertia.shape, mp.mass > 0
    ((3,), (3, 3), True)
    >>> link.close()
    """
    with warnings.catch_warnings():  # get_J returns an np.matrix
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        j = np.asarray(fdm.get_mass_balance().get_J(), dtype=float)
    return MassProperties(
        mass=fdm["inertia/mass-slugs"],
        cg=np.array([fdm[f"inertia/cg-{k}-in"] for k in "xyz"]),
        inertia=np.array(j),
    )


def trimmed_mass_properties(fdm, altitude_ft: float = 20000.0, kcas: float = 280.0) -> MassProperties:
    """Trim JSBSim level and read its mass properties there.

    At ``altitude_ft`` and ``kcas`` with its engines running (``do_trim(1)``, JSBSim's output
    silenced). Raises ``jsbsim.TrimFailureError`` if the trim fails.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        With the model loaded; it is left trimmed.
    altitude_ft : float
        Altitude above sea level (ft).
    kcas : float
        Calibrated airspeed (kt).

    Returns
    -------
    MassProperties
        :func:`read_mass_properties` at the trim.

    Examples
    --------
    JSBSim's stock 737 (its empty weight, crew, payload and fuel):

    >>> import jsbsim
    >>> with silenced_output():
    ...     fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    ...     ok = fdm.load_model("737")
    >>> round(trimmed_mass_properties(fdm).mass, 1)
    3325.7
    """
    fdm["ic/h-sl-ft"] = float(altitude_ft)
    fdm["ic/vc-kts"] = float(kcas)
    fdm["ic/gamma-deg"] = 0.0
    with silenced_output(stderr=True):
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        fdm.do_trim(1)
    return read_mass_properties(fdm)


_TRIM_AXIS = re.compile(
    r"^\s*(?P<control>[A-Za-z][A-Za-z ]*?)\s*:\s*(?P<value>\S+)\s+(?P<axis>\w+)\s*:\s*(?P<residual>\S+)"
    r"\s+Tolerance:\s*(?P<tol>\S+)\s+Failed"
)


def trim_failure_reason(text: str) -> str:
    """JSBSim's trim report (debug level 1) condensed to one line.

    The axes it could not trim ("Sorry, udot doesn't appear to be trimmable") and each failed axis
    with its control's value and the residual against the tolerance.

    Parameters
    ----------
    text : str
        What JSBSim printed during the trim.

    Returns
    -------
    str
        The reasons joined by ``"; "``, or ``"JSBSim gave no reason"``.

    Examples
    --------
    >>> trim_failure_reason("Sorry, udot doesn't appear to be trimmable")
    'udot not trimmable'
    >>> trim_failure_reason("")
    'JSBSim gave no reason'
    """
    text = _ANSI.sub("", text)
    sorry = sorted({m.group(1) for m in re.finditer(r"Sorry, (\w+) doesn't appear to be trimmable", text)})
    failed = [m.groupdict() for ln in text.splitlines() if (m := _TRIM_AXIS.match(ln))]
    parts = []
    if sorry:
        parts.append(f"{', '.join(sorry)} not trimmable")
    if failed:
        seen = {}
        for d in failed:  # the last report of each axis
            seen[d["axis"]] = d
        parts.append(
            "failed axes: "
            + ", ".join(
                f"{d['axis']} {d['residual']} (tolerance {d['tol']}; {d['control']} at {d['value']})"
                for d in seen.values()
            )
        )
    return "; ".join(parts) if parts else "JSBSim gave no reason"


class JSBSimLink:
    """A JSBSim ``FGFDMExec`` on an augmented aircraft, with bound property nodes.

    JSBSim's banner and trim chatter are silenced (what it wrote is kept for the reason of a
    failure). The external force and moment are JSBSim body-axis values at the CG
    (docs/method.md §9); every value is in JSBSim's units (ft, slug, lbf, rad, s).

    Parameters
    ----------
    aircraft : AugmentedAircraft or str
        The aircraft with the external force and moment
        (:class:`~aeroelastic_jsbsim.jsbsim_io.aircraft_xml.AugmentedAircraft`), or a JSBSim
        model name, augmented here by
        :func:`~aeroelastic_jsbsim.jsbsim_io.aircraft_xml.build_augmented_aircraft` (its
        scratch folder is removed by :meth:`close`).
    dt_s : float
        Frame time (s), default 1/120 s.
    output_dir : str or path-like, optional
        JSBSim's output path; default the current folder (JSBSim's own default is its
        installed data root).
    load_model : bool
        Load the aircraft now; False when the caller loads a script instead
        (:meth:`load_script`).

    Raises
    ------
    JSBSimInputError
        JSBSim cannot load the aircraft (or a model name is not one of JSBSim's).

    Examples
    --------
    >>> link = JSBSimLink("737")
    >>> link.set_initial_conditions(20000.0, kcas=280.0)
    >>> link.trim().mode
    'level'
    >>> link.close()
    """

    def __init__(
        self,
        aircraft: AugmentedAircraft | str,
        dt_s: float = units.SEC_PER_FRAME_120HZ,
        output_dir: str | os.PathLike | None = None,
        load_model: bool = True,
    ):
        self._owns_aircraft = isinstance(aircraft, str)
        self.aircraft = build_augmented_aircraft(aircraft) if isinstance(aircraft, str) else aircraft
        previous = os.environ.get("JSBSIM_DEBUG")
        os.environ["JSBSIM_DEBUG"] = "0"
        try:
            self.fdm = jsbsim.FGFDMExec(str(self.aircraft.root_dir))
        finally:
            if previous is None:
                os.environ.pop("JSBSIM_DEBUG", None)
            else:
                os.environ["JSBSIM_DEBUG"] = previous
        self.fdm.set_debug_level(0)
        self.fdm.set_aircraft_path(str(self.aircraft.aircraft_path))
        self.fdm.set_output_path(str(Path(output_dir or os.getcwd()).resolve()))
        self._pm = self.fdm.get_property_manager()
        self._nodes: dict[str, object] = {}
        self.dt_s = float(dt_s)
        self.frames_since_cg_update = 0
        self.cg_update_interval_frames = 120
        if load_model:
            with silenced_output():
                ok = self.fdm.load_model(self.aircraft.model_name)
            if not ok:
                raise JSBSimInputError(f"JSBSim could not load aircraft {self.aircraft.model_name!r}")
            self.fdm.set_dt(self.dt_s)
            self._bind()

    # -- setup ---------------------------------------------------------------------------
    def load_script(self, script_path: str | os.PathLike, dt_s: float = 0.0) -> None:
        """Load a JSBSim script (its aircraft must be this one's model name).

        Parameters
        ----------
        script_path : str or path-like
            The script (.xml).
        dt_s : float
            Frame interval (s); 0 keeps the script's own.

        Raises
        ------
        JSBSimInputError
            The script names another aircraft, or JSBSim cannot load it (with JSBSim's reason).

        Examples
        --------
        >>> import jsbsim
        >>> from pathlib import Path
        >>> link = JSBSimLink("737", load_model=False)
        >>> link.load_script(Path(jsbsim.get_default_root_dir()) / "scripts" / "737_cruise.xml")
        >>> link.dt_s > 0
        True
        >>> link.close()
        """
        name = script_aircraft_name(script_path)
        if name != self.aircraft.model_name:
            raise JSBSimInputError(
                f"script uses aircraft {name!r}, the link has {self.aircraft.model_name!r}"
            )
        with silenced_output() as out:
            ok = self.fdm.load_script(str(Path(script_path).resolve()), dt_s)
        if not ok:
            why = out.reason()
            raise JSBSimInputError(
                f"JSBSim could not load script {script_path}" + (f": {why}" if why else "")
            )
        self.dt_s = self.fdm.get_delta_t()
        self._bind()

    def _bind(self) -> None:
        base_f = f"external_reactions/{self.aircraft.force_name}"
        base_m = f"external_reactions/{self.aircraft.moment_name}"
        self._force_nodes = [self.node(f"{base_f}/{k}") for k in "xyz"]
        self._moment_nodes = [self.node(f"{base_m}/{k}") for k in "lmn"]
        self._loc_nodes = [self.node(f"{base_f}/location-{k}-in") for k in "xyz"]
        self._cg_nodes = [self.node(f"inertia/cg-{k}-in") for k in "xyz"]
        self.node(f"{base_f}/magnitude").set_double_value(1.0)
        self.node(f"{base_m}/magnitude-lbsft").set_double_value(1.0)
        self._state_nodes = [self.node(n) for n in BODY_STATE_PROPERTIES]
        self._accel_nodes = [self.node(n) for n in BODY_ACCEL_PROPERTIES]
        self._wind_nodes = [(self.node(a), self.node(b)) for a, b in WIND_BODY_PROPERTIES]
        self.set_external_force_lbf((0.0, 0.0, 0.0))
        self.set_external_moment_lbft((0.0, 0.0, 0.0))

    def close(self) -> None:
        """Drop the JSBSim instance and the scratch aircraft folder if this link built it.

        The link cannot be used afterwards.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.close()
        >>> link.fdm is None
        True
        """
        self._nodes.clear()
        self.fdm = None
        if self._owns_aircraft:
            self.aircraft.cleanup()

    # -- properties ----------------------------------------------------------------------
    def node(self, name: str, create: bool = False):
        """The bound ``FGPropertyNode`` of a property (cached); an unknown property is an error.

        Parameters
        ----------
        name : str
            The property (``velocities/u-fps``).
        create : bool
            Create it when it does not exist (for ``aeroelastic/`` outputs).

        Returns
        -------
        FGPropertyNode
            The node.

        Raises
        ------
        JSBSimInputError
            The property does not exist and ``create`` is False.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.node("velocities/u-fps").get_name()
        'u-fps'
        >>> link.node("no/such-property")
        Traceback (most recent call last):
        ...
        aeroelastic_jsbsim.jsbsim_io.aircraft_xml.JSBSimInputError: unknown JSBSim property 'no/such-property'
        >>> link.close()
        """
        n = self._nodes.get(name)
        if n is None:
            n = self._pm.get_node(name, create)
            if n is None:
                raise JSBSimInputError(f"unknown JSBSim property {name!r}")
            self._nodes[name] = n
        return n

    def get(self, name: str) -> float:
        """Value of a property through its bound node.

        Parameters
        ----------
        name : str
            The property.

        Returns
        -------
        float
            Its value (JSBSim units).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set("ic/h-sl-ft", 12000.0)
        >>> link.get("ic/h-sl-ft")
        12000.0
        >>> link.close()
        """
        return self.node(name).get_double_value()

    def set(self, name: str, value: float) -> None:
        """Write a property through its bound node (it must exist).

        Parameters
        ----------
        name : str
            The property.
        value : float
            The value (JSBSim units).

        Examples
        --------
        See :meth:`get`.
        """
        self.node(name).set_double_value(float(value))

    def publish(self, name: str, value: float) -> None:
        """Write ``aeroelastic/<name>`` (created on first use).

        E.g. ``publish('eta-1', x)`` or ``publish('pilot/nz', n)``: visible to JSBSim outputs and
        script conditions.

        Parameters
        ----------
        name : str
            The property below ``aeroelastic/``.
        value : float
            The value.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.publish("eta-1", 0.25)
        >>> link.get("aeroelastic/eta-1")
        0.25
        >>> link.close()
        """
        self.node(f"{PUBLISH_ROOT}/{name}", create=True).set_double_value(float(value))

    def declare(self, names: Iterable[str]) -> None:
        """Create ``aeroelastic/<name>`` nodes now (value 0).

        Call before :meth:`load_script` or ``set_output_directive`` so that JSBSim's outputs and
        events can use them.

        Parameters
        ----------
        names : iterable of str
            The properties below ``aeroelastic/``.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.declare(["pilot/nz"])
        >>> link.get("aeroelastic/pilot/nz")
        0.0
        >>> link.close()
        """
        for n in names:
            self.node(f"{PUBLISH_ROOT}/{n}", create=True)

    def publisher(self, names: Iterable[str]) -> Publisher:
        """Bound writers for many ``aeroelastic/<name>`` properties at once.

        Parameters
        ----------
        names : iterable of str
            The properties below ``aeroelastic/`` (created).

        Returns
        -------
        Publisher
            Writes all of them from one array per frame.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> write = link.publisher(["eta-1", "eta-2"])
        >>> write([0.5, -0.5])
        >>> link.get("aeroelastic/eta-2")
        -0.5
        >>> link.close()
        """
        return Publisher([self.node(f"{PUBLISH_ROOT}/{n}", create=True) for n in names])

    # -- initial conditions and trim -----------------------------------------------------
    def set_initial_conditions(
        self,
        altitude_ft: float,
        mach: float | None = None,
        kcas: float | None = None,
        bank_deg: float = 0.0,
        load_factor: float | None = None,
        latitude_deg: float | None = None,
        longitude_deg: float | None = None,
    ) -> None:
        """Set JSBSim's ``ic/`` properties and run the initial condition.

        Level (flight-path angle 0), heading north, sideslip 0, engines running; the
        external force's location follows the CG.

        Parameters
        ----------
        altitude_ft : float
            Altitude above sea level (ft).
        mach : float, optional
            Mach number; give exactly one of ``mach`` and ``kcas``.
        kcas : float, optional
            Calibrated airspeed (kt).
        bank_deg : float
            Bank angle (deg), for a ``turn`` trim.
        load_factor : float, optional
            Sets ``ic/targetNlf``, the load factor of a ``pullup`` trim (g).
        latitude_deg, longitude_deg : float, optional
            Geodetic latitude and geocentric longitude (deg); JSBSim's defaults when None.

        Raises
        ------
        JSBSimInputError
            Neither or both of ``mach`` and ``kcas`` given, or JSBSim's ``run_ic`` failed at the
            condition.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(25000.0, mach=0.7)
        >>> round(link.get("ic/mach"), 3), round(link.get("ic/h-sl-ft"))
        (0.7, 25000)
        >>> link.set_initial_conditions(25000.0)
        Traceback (most recent call last):
        ...
        aeroelastic_jsbsim.jsbsim_io.aircraft_xml.JSBSimInputError: give exactly one of mach, kcas
        >>> link.close()
        """
        if (mach is None) == (kcas is None):
            raise JSBSimInputError("give exactly one of mach, kcas")
        f = self.fdm
        f["ic/h-sl-ft"] = float(altitude_ft)
        if mach is not None:
            f["ic/mach"] = float(mach)
        else:
            f["ic/vc-kts"] = float(kcas)
        f["ic/gamma-deg"] = 0.0
        f["ic/phi-deg"] = float(bank_deg)
        f["ic/psi-true-deg"] = 0.0
        f["ic/beta-deg"] = 0.0
        if latitude_deg is not None:
            f["ic/lat-geod-deg"] = float(latitude_deg)
        if longitude_deg is not None:
            f["ic/long-gc-deg"] = float(longitude_deg)
        if load_factor is not None:
            f["ic/targetNlf"] = float(load_factor)
        with silenced_output():
            if not f.run_ic():
                raise JSBSimInputError("JSBSim's run_ic failed")
        f.get_propulsion().init_running(-1)
        self.update_force_location()

    def trim(self, mode: str = "level") -> TrimResult:
        """JSBSim's own trim (``FGFDMExec.do_trim``).

        The external force and moment are left as they are (trim sees them).

        Parameters
        ----------
        mode : {"level", "full", "longitudinal", "turn", "pullup", "ground"}
            'level'/'full' trim all axes, 'turn' a coordinated turn at the bank of the initial
            condition, 'pullup' the ``load_factor`` of the initial condition.

        Returns
        -------
        TrimResult
            The trimmed state.

        Raises
        ------
        JSBSimInputError
            ``mode`` is not one of :data:`TRIM_MODES`.
        TrimError
            JSBSim could not trim (the message names its reason).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> link.trim("level").mode
        'level'
        >>> link.trim("hover")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        aeroelastic_jsbsim.jsbsim_io.aircraft_xml.JSBSimInputError: unknown trim mode 'hover'; ...
        >>> link.close()
        """
        key = mode.lower()
        if key not in TRIM_MODES:
            raise JSBSimInputError(f"unknown trim mode {mode!r}; expected one of {sorted(TRIM_MODES)}")
        out = CapturedOutput()
        try:
            with silenced_output(stderr=True) as out:
                self.fdm.set_debug_level(1)  # the trim report (which axes failed) is printed from level 1
                try:
                    self.fdm.do_trim(int(TRIM_MODES[key]))
                finally:
                    self.fdm.set_debug_level(0)
        except jsbsim.TrimFailureError as exc:
            raise TrimError(
                f"JSBSim trim ({key}) failed at h = {self.fdm['ic/h-sl-ft']:.0f} ft, "
                f"vc = {self.fdm['ic/vc-kts']:.1f} kt: {exc}: {trim_failure_reason(out.text)}"
            ) from exc
        self.update_force_location()
        return self.trim_result(key)

    def trim_result(self, mode: str = "") -> TrimResult:
        """The current state described as a trim point.

        Parameters
        ----------
        mode : str
            The trim mode to record.

        Returns
        -------
        TrimResult
            Altitude, speeds, angles, controls and throttle of the current state.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> r = link.trim_result("after trim")
        >>> r.mode, round(r.altitude_ft), round(r.kcas)
        ('after trim', 20000, 280)
        >>> link.close()
        """
        f = self.fdm
        n_eng = f.get_propulsion().get_num_engines()
        return TrimResult(
            mode=mode,
            altitude_ft=f["position/h-sl-ft"],
            kcas=f["velocities/vc-kts"],
            mach=f["velocities/mach"],
            vtrue_fps=f["velocities/vt-fps"],
            qbar_psf=f["aero/qbar-psf"],
            alpha_rad=f["aero/alpha-rad"],
            beta_rad=f["aero/beta-rad"],
            theta_rad=f["attitude/theta-rad"],
            phi_rad=f["attitude/phi-rad"],
            elevator_rad=f["fcs/elevator-pos-rad"] if self._pm.hasNode("fcs/elevator-pos-rad") else np.nan,
            pitch_trim_norm=f["fcs/pitch-trim-cmd-norm"],
            aileron_cmd_norm=f["fcs/aileron-cmd-norm"],
            rudder_cmd_norm=f["fcs/rudder-cmd-norm"],
            throttle_norm=tuple(f[f"fcs/throttle-cmd-norm[{i}]"] for i in range(n_eng)),
            nz_g=f["accelerations/Nz"],
            p_rad_s=f["velocities/p-rad_sec"],
            q_rad_s=f["velocities/q-rad_sec"],
            r_rad_s=f["velocities/r-rad_sec"],
        )

    def state_as_ic(self) -> dict[str, float]:
        """The current JSBSim state as ``ic/`` values, for :meth:`reinitialise`.

        Returns
        -------
        dict of str to float
            ``ic/`` property -> value: body velocities and rates, attitude, position.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> ic = link.state_as_ic()
        >>> round(ic["ic/h-sl-ft"]), sorted(k for k in ic if k.endswith("-fps"))
        (20000, ['ic/u-fps', 'ic/v-fps', 'ic/w-fps'])
        >>> link.close()
        """
        f = self.fdm
        ic = {
            "ic/h-sl-ft": f["position/h-sl-ft"],
            "ic/lat-geod-rad": f["position/lat-geod-rad"],
            "ic/long-gc-rad": f["position/long-gc-rad"],
            "ic/psi-true-rad": f["attitude/psi-rad"],
            "ic/phi-rad": f["attitude/phi-rad"],
            "ic/theta-rad": f["attitude/theta-rad"],
        }
        for k in "uvw":
            ic[f"ic/{k}-fps"] = f[f"velocities/{k}-fps"]
        for k in "pqr":
            ic[f"ic/{k}-rad_sec"] = f[f"velocities/{k}-rad_sec"]
        return ic

    def reinitialise(self, ic: Mapping[str, float]) -> None:
        """Set ``ic/`` values and ``run_ic()`` there.

        All models evaluated with dt = 0, integrator histories reset.

        Parameters
        ----------
        ic : mapping of str to float
            ``ic/`` property -> value (e.g. from :meth:`state_as_ic`).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> ic = link.state_as_ic()
        >>> _ = link.step(60)
        >>> link.reinitialise(ic)
        >>> round(link.get("position/h-sl-ft"))
        20000
        >>> link.close()
        """
        f = self.fdm
        for k, v in ic.items():
            f[k] = v
        f.run_ic()

    def trimmed_state(self) -> dict:
        """What :meth:`restore_trimmed_state` needs to put JSBSim back at the current point.

        Taken right after a trim: the state as ``ic/`` values (:meth:`state_as_ic`), the
        trim's command properties (pitch trim, elevator, aileron, rudder, roll and yaw trim,
        throttle and mixture of every engine) and the spool speeds ``n1``, ``n2`` of turbine
        engines.

        Returns
        -------
        dict
            ``{"ic": {ic/ property: value}, "commands": {fcs/ property: value},
            "engines": {propulsion/ property: value}}`` (JSBSim units); the properties the
            aircraft does not have are left out.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(25000.0, mach=0.7)
        >>> _ = link.trim()
        >>> saved = link.trimmed_state()
        >>> sorted(saved)
        ['commands', 'engines', 'ic']
        >>> _ = link.step(120)
        >>> link.restore_trimmed_state(saved)
        >>> link.sim_time_s
        0.0
        >>> link.close()
        """
        f = self.fdm
        n_eng = f.get_propulsion().get_num_engines()
        cmds = [f"fcs/{c}-cmd-norm" for c in ("pitch-trim", "elevator", "aileron", "rudder")]
        cmds += ["fcs/roll-trim-cmd-norm", "fcs/yaw-trim-cmd-norm"]
        cmds += [f"fcs/{c}-cmd-norm[{i}]" for i in range(n_eng) for c in ("throttle", "mixture")]
        spools = [f"propulsion/engine[{i}]/{k}" for i in range(n_eng) for k in ("n1", "n2")]
        return {
            "ic": self.state_as_ic(),
            "commands": {p: f[p] for p in cmds if self._pm.hasNode(p)},
            "engines": {p: f[p] for p in spools if self._pm.hasNode(p)},
        }

    def restore_trimmed_state(self, state: Mapping) -> None:
        """Put JSBSim back at a point saved by :meth:`trimmed_state`, without trimming again.

        ``reset_to_initial_conditions`` (every model re-initialised: tanks full again,
        filters and engines reset, sim time 0), the trim's commands, ``run_ic`` at the saved
        state, the engines running at the saved spool speeds, the gust properties zero. The
        result does not depend on what ran before, except after the very first restore
        following JSBSim's trim, whose engine state differs slightly:
        :class:`~aeroelastic_jsbsim.coupling.simulation.FlexibleSimulation` therefore
        restores once right after the trim (the figures: docs/validation.md, "The JSBSim
        boundary").

        Parameters
        ----------
        state : mapping
            What :meth:`trimmed_state` returned (``ic``, ``commands``, ``engines``).

        Examples
        --------
        See :meth:`trimmed_state`.
        """
        f = self.fdm
        with silenced_output():
            f.reset_to_initial_conditions(0)
        for p, v in state["commands"].items():
            f[p] = v
        for a in ("north", "east", "down"):
            f[f"atmosphere/gust-{a}-fps"] = 0.0
        with silenced_output():
            self.reinitialise(state["ic"])
        f.get_propulsion().init_running(-1)
        for p, v in state["engines"].items():
            f[p] = v
        self.update_force_location()

    # -- reading -------------------------------------------------------------------------
    def body_state(self) -> BodyState:
        """Body-axis state (JSBSim axes, ft/s, rad/s, rad).

        Returns
        -------
        BodyState
            u, v, w, p, q, r, phi, theta, psi, alpha, beta.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> s = link.body_state()
        >>> s.u_fps > 0, abs(s.alpha_rad - link.get("aero/alpha-rad")) < 1e-12
        (True, True)
        >>> link.close()
        """
        return BodyState(*(n.get_double_value() for n in self._state_nodes))

    def body_state_array(self) -> np.ndarray:
        """(u, v, w, p, q, r, phi, theta, psi, alpha, beta) as an array (fast path).

        Returns
        -------
        numpy.ndarray, shape (11,)
            JSBSim body axes, ft/s, rad/s, rad.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> link.body_state_array().shape
        (11,)
        >>> link.close()
        """
        return np.array([n.get_double_value() for n in self._state_nodes])

    def body_accelerations(self) -> np.ndarray:
        """Body-axis accelerations as computed at the end of the last frame.

        Returns
        -------
        numpy.ndarray, shape (8,)
            (udot, vdot, wdot [ft/s^2], pdot, qdot, rdot [rad/s^2], phidot, thetadot [rad/s]).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> link.body_accelerations().shape
        (8,)
        >>> link.close()
        """
        return np.array([n.get_double_value() for n in self._accel_nodes])

    def mass_properties(self) -> MassProperties:
        """Current mass properties (:func:`read_mass_properties`).

        Returns
        -------
        MassProperties
            Mass (slug), CG (in, structural frame), inertia (slug ft^2, body axes).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.mass_properties().mass == link.get("inertia/mass-slugs")
        True
        >>> link.close()
        """
        return read_mass_properties(self.fdm)

    def loading_lbf(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """JSBSim's loading now: every tank's contents and every point mass's weight (lbf).

        Read from ``propulsion/tank[i]/contents-lbs`` and ``inertia/pointmass-weight-lbs[i]``
        (a mass case's loading is written into the augmented aircraft,
        :func:`~aeroelastic_jsbsim.jsbsim_io.aircraft_xml.apply_loading`).

        Returns
        -------
        tanks : tuple of float
        point_masses : tuple of float
        """
        out = []
        for fmt in ("propulsion/tank[{}]/contents-lbs", "inertia/pointmass-weight-lbs[{}]"):
            vals = []
            while self._pm.hasNode(fmt.format(len(vals))):
                vals.append(float(self.fdm[fmt.format(len(vals))]))
            out.append(tuple(vals))
        return out[0], out[1]

    def surface_positions_rad(self, surfaces: Mapping[str, str]) -> dict[str, float]:
        """Surface positions (rad) by name.

        Parameters
        ----------
        surfaces : mapping of str to str
            ``{name: JSBSim property}`` (the aircraft folder's ``[controls]``).

        Returns
        -------
        dict of str to float
            Name -> position (rad).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> pos = link.surface_positions_rad({"elevator": "fcs/elevator-pos-rad"})
        >>> pos["elevator"] == link.get("fcs/elevator-pos-rad")
        True
        >>> link.close()
        """
        return {k: self.get(p) for k, p in surfaces.items()}

    def wind_body_fps(self) -> np.ndarray:
        """Air-mass velocity in JSBSim body axes (ft/s).

        ``u-fps - u-aero-fps`` etc. (steady wind plus gusts and turbulence).

        Returns
        -------
        numpy.ndarray, shape (3,)
            A downward gust has a positive z component.

        Examples
        --------
        Still air, then a 10 ft/s downward gust:

        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> link.wind_body_fps().round(9).tolist()
        [0.0, 0.0, 0.0]
        >>> link.set("atmosphere/gust-down-fps", 10.0)
        >>> _ = link.step()
        >>> bool(link.wind_body_fps()[2] > 0)
        True
        >>> link.close()
        """
        return np.array([a.get_double_value() - b.get_double_value() for a, b in self._wind_nodes])

    # -- writing -------------------------------------------------------------------------
    def set_external_force_lbf(self, force_body_lbf: Sequence[float]) -> None:
        """Body-axis force (JSBSim axes, lbf) applied at the CG from the next frame on.

        Parameters
        ----------
        force_body_lbf : sequence of float, shape (3,)
            Fx, Fy, Fz (lbf), JSBSim body axes (x forward, z down).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_external_force_lbf((0.0, 0.0, -1000.0))
        >>> link.get("external_reactions/{}/z".format(link.aircraft.force_name))
        -1000.0
        >>> link.close()
        """
        for n, v in zip(self._force_nodes, force_body_lbf, strict=True):
            n.set_double_value(float(v))

    def set_external_moment_lbft(self, moment_body_lbft: Sequence[float]) -> None:
        """Body-axis moment (JSBSim axes, lbf ft) from the next frame on.

        Parameters
        ----------
        moment_body_lbft : sequence of float, shape (3,)
            L, M, N (lbf ft), JSBSim body axes.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_external_moment_lbft((0.0, 5000.0, 0.0))
        >>> link.get("external_reactions/{}/m".format(link.aircraft.moment_name))
        5000.0
        >>> link.close()
        """
        for n, v in zip(self._moment_nodes, moment_body_lbft, strict=True):
            n.set_double_value(float(v))

    def wrench_setters(self) -> list:
        """The six bound writers of (Fx, Fy, Fz [lbf], L, M, N [lbf ft]) (JSBSim body axes).

        For a frame loop that writes them without any lookup.

        Returns
        -------
        list of callable
            One ``set_double_value`` per component.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> setters = link.wrench_setters()
        >>> len(setters)
        6
        >>> _ = setters[2](-1000.0)  # Fz (lbf), z down: an upward force
        >>> link.get("external_reactions/{}/z".format(link.aircraft.force_name))
        -1000.0
        >>> link.close()
        """
        return [n.set_double_value for n in self._force_nodes + self._moment_nodes]

    def set_external_wrench(self, force_moment_body: Sequence[float]) -> None:
        """(Fx, Fy, Fz [lbf], L, M, N [lbf ft]) in JSBSim body axes, at the CG.

        Parameters
        ----------
        force_moment_body : sequence of float, shape (6,)
            The force and moment.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_external_wrench([0.0, 0.0, -1000.0, 0.0, 5000.0, 0.0])
        >>> link.get("external_reactions/{}/m".format(link.aircraft.moment_name))
        5000.0
        >>> link.close()
        """
        f = self._force_nodes
        m = self._moment_nodes
        f[0].set_double_value(force_moment_body[0])
        f[1].set_double_value(force_moment_body[1])
        f[2].set_double_value(force_moment_body[2])
        m[0].set_double_value(force_moment_body[3])
        m[1].set_double_value(force_moment_body[4])
        m[2].set_double_value(force_moment_body[5])

    def update_force_location(self) -> None:
        """Move the force's point of application to the current CG (no moment arm).

        Called by :meth:`set_initial_conditions`, :meth:`trim` and every
        ``cg_update_interval_frames`` frames of :meth:`step` (the CG moves as fuel burns).

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.update_force_location()
        >>> f = link.aircraft.force_name
        >>> link.get(f"external_reactions/{f}/location-x-in") == link.get("inertia/cg-x-in")
        True
        >>> link.close()
        """
        for loc, cg in zip(self._loc_nodes, self._cg_nodes, strict=True):
            loc.set_double_value(cg.get_double_value())
        self.frames_since_cg_update = 0

    def step(self, frames: int = 1) -> bool:
        """Run ``frames`` JSBSim frames; False when JSBSim asks to stop (script end).

        Parameters
        ----------
        frames : int
            Number of frames.

        Returns
        -------
        bool
            True while JSBSim runs on.

        Examples
        --------
        >>> link = JSBSimLink("737")
        >>> link.set_initial_conditions(20000.0, kcas=280.0)
        >>> _ = link.trim()
        >>> link.step(120), round(link.sim_time_s, 6)
        (True, 1.0)
        >>> link.close()
        """
        ok = True
        run = self.fdm.run
        for _ in range(frames):
            ok = run()
            self.frames_since_cg_update += 1
            if self.frames_since_cg_update >= self.cg_update_interval_frames:
                self.update_force_location()
            if not ok:
                break
        return ok

    @property
    def sim_time_s(self) -> float:
        """JSBSim's simulation time (s)."""
        return self.fdm.get_sim_time()


class Publisher:
    """Writes a vector of values to pre-bound property nodes (no lookups per frame)."""

    def __init__(self, nodes: list):
        self._nodes = nodes

    def __call__(self, values: Iterable[float]) -> None:
        for n, v in zip(self._nodes, values, strict=True):
            n.set_double_value(float(v))
