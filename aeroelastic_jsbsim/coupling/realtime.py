"""Real time: the frames paced to the wall clock, every late frame counted.

JSBSim's own ``--realtime`` lives in its executable (src/JSBSim.cpp), not in the library:
the Python module has nothing for it. :class:`Pacer` does it for the coupled frame loop.
Frame k (simulated time t0_sim + k dt) is due at wall time D_k = t0 + k dt: before each frame
the loop sleeps until its due time (``time.sleep``; no spinning, the machine is shared),
then runs it. What is measured, per frame:

- lateness: the start S_k minus D_k (the sleep's overshoot, or the previous frame's work);
- a late frame: lateness above ``late_s`` (default 1 ms, well above the sleep's overshoot and
  well below a 120 Hz frame of 8.3 ms);
- an overrun: a frame whose own work (the coupled step, its logging, a ROM switch waiting for
  its build, pilot input) took longer than the frame time;
- a slip: when the loop is more than ``max_behind_s`` behind, the clock is re-based (the run
  falls behind for good by that much) instead of running a burst of frames to catch up; the
  slips and the time lost are counted. A shorter lag is caught up by running the frames
  back to back.

The real-time factor is wall time over simulated time for the whole run. While pacing, the
interpreter's thread switch interval is lowered to 0.5 ms so that a ROM build in its worker
thread (:mod:`~.coupling.schedule`) gives the frame loop the interpreter back quickly.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class PacingReport:
    """How a paced run kept time (module note); times in s."""

    frames: int
    sim_s: float
    wall_s: float
    real_time_factor: float
    max_lateness_s: float
    late_frames: int
    late_s: float
    overruns: int
    slips: int
    slipped_s: float

    @property
    def late_share(self) -> float:
        """Share of the frames that were late."""
        return self.late_frames / self.frames if self.frames else 0.0

    def summary(self) -> str:
        """One line for the end of a run.

        Returns
        -------
        str
        """
        return (
            f"real time: {self.frames} frames, {self.sim_s:.2f} s simulated in {self.wall_s:.2f} s "
            f"(real-time factor {self.real_time_factor:.5f}); largest lateness "
            f"{1e3 * self.max_lateness_s:.2f} ms, {self.late_frames} frames late by more than "
            f"{1e3 * self.late_s:g} ms ({100 * self.late_share:.3f} %), {self.overruns} overruns, "
            f"{self.slips} slips ({self.slipped_s:.3f} s lost)"
        )

    def to_json(self) -> dict:
        """The fields and the late share.

        Returns
        -------
        dict
        """
        return {**asdict(self), "late_share": self.late_share}


class Pacer:
    """Paces a frame loop to the wall clock (module note).

    Parameters
    ----------
    dt_s : float
        Frame time, s (JSBSim's time step).
    late_s : float
        Lateness above which a frame counts as late, s.
    max_behind_s : float
        Lag beyond which the clock is re-based (a slip), s.
    clock, sleep : callable
        The monotonic clock (s) and the sleep (default ``time.perf_counter``, ``time.sleep``).

    Examples
    --------
    >>> p = Pacer(0.01)
    >>> p.start()
    >>> for _ in range(3):
    ...     wall = p.tick()  # sleeps until the frame is due; then run the frame
    >>> p.report().frames
    3
    """

    def __init__(
        self,
        dt_s: float,
        late_s: float = 1e-3,
        max_behind_s: float = 0.25,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ):
        if not dt_s > 0:
            raise ValueError(f"frame time must be positive, got {dt_s!r}")
        self.dt_s = float(dt_s)
        self.late_s = float(late_s)
        self.max_behind_s = float(max_behind_s)
        self._clock, self._sleep = clock, sleep
        self._t0 = None

    def start(self) -> None:
        """The wall clock starts at the simulated time of now (frame 0)."""
        self._switch = sys.getswitchinterval()
        sys.setswitchinterval(5e-4)
        self._t0 = self._begin = self._clock()
        self._k = 0
        self._start = self._t0
        self._max_late = 0.0
        self._late = self._overruns = self._slips = 0
        self._slipped = 0.0
        self.wall_s = 0.0

    def tick(self) -> float:
        """Before each frame: sleep until it is due; the frame's start, s from :meth:`start`.

        Counts the previous frame's overrun and this frame's lateness.

        Returns
        -------
        float
            The frame's start on the wall clock, s from :meth:`start`.
        """
        if self._t0 is None:
            raise RuntimeError("Pacer.tick before start")
        now = self._clock()
        k = self._k = self._k + 1
        due = self._t0 + k * self.dt_s
        if k > 1 and now - self._start > self.dt_s:
            self._overruns += 1
        if now < due:
            self._sleep(due - now)
            now = self._clock()
        late = now - due
        if late > self.max_behind_s:
            self._slips += 1
            self._slipped += late
            self._t0 += late
        if late > self.late_s:
            self._late += 1
        self._max_late = max(self._max_late, late)
        self._start = now
        self.wall_s = now - self._begin
        return self.wall_s

    def stop(self) -> PacingReport:
        """End of the run: restore the interpreter's switch interval.

        Returns
        -------
        PacingReport
        """
        if self._t0 is not None and hasattr(self, "_switch"):
            sys.setswitchinterval(self._switch)
        return self.report()

    def report(self) -> PacingReport:
        """The pacing so far (the last frame's end is now).

        Returns
        -------
        PacingReport
        """
        wall = self._clock() - self._begin
        sim = self._k * self.dt_s
        return PacingReport(
            frames=self._k,
            sim_s=sim,
            wall_s=wall,
            real_time_factor=wall / sim if sim > 0 else float("nan"),
            max_lateness_s=self._max_late,
            late_frames=self._late,
            late_s=self.late_s,
            overruns=self._overruns,
            slips=self._slips,
            slipped_s=self._slipped,
        )


@dataclass(frozen=True)
class LiveOptions:
    """A run for a pilot and a visual system (docs/realtime.md).

    ``realtime``: pace to the wall clock (:class:`Pacer`); ``flightgear``: ``HOST:PORT``
    for FlightGear's native FDM packet by UDP (:mod:`~.jsbsim_io.flightgear`) at
    ``flightgear_rate_hz``; ``input_port``: the pilot-input server's TCP port
    (:mod:`~.coupling.pilot_input`, 0: the system's choice) on ``input_bind`` (default loopback);
    ``keep_aircraft_outputs``: keep the JSBSim aircraft's own network outputs.
    """

    realtime: bool = False
    flightgear: str | None = None
    flightgear_rate_hz: float = 60.0
    input_port: int | None = None
    input_bind: str = "127.0.0.1"
    keep_aircraft_outputs: bool = False

    def check(self) -> None:
        """Errors in the options before anything runs (ValueError naming the option)."""
        from aeroelastic_jsbsim.jsbsim_io.flightgear import FlightGearError, parse_host_port, resolve_host

        if self.flightgear is not None:
            host, _ = parse_host_port(self.flightgear)
            resolve_host(host)
            if not self.flightgear_rate_hz > 0:
                raise FlightGearError(f"--flightgear-rate {self.flightgear_rate_hz:g}: must be positive")
        if self.input_port is not None and not 0 <= self.input_port <= 65535:
            raise ValueError(f"--input-port {self.input_port}: must be 0-65535")


class LiveSession:
    """The live parts of one run: FlightGear output, pilot input, pacing.

    Parameters
    ----------
    sim : FlexibleSimulation
        A loaded simulation (before its run).
    options : LiveOptions
    folder : path
        A scratch folder (the FlightGear directive file).
    announce : callable, optional
        Called with one line when the pilot input listens, and for each warning.

    Call :meth:`start` when the run starts, :meth:`before_frame` before every frame and
    :meth:`close` at the end (the pacing report, or None).
    """

    def __init__(self, sim, options: LiveOptions, folder, announce: Callable[[str], None] | None = None):
        from aeroelastic_jsbsim.coupling.pilot_input import PilotInput
        from aeroelastic_jsbsim.jsbsim_io.flightgear import flightgear_output, parse_host_port

        say = announce or (lambda _line: None)
        self.options = options
        self.pacer = Pacer(sim.link.dt_s) if options.realtime else None
        if self.pacer is not None and sim.schedule_settings is not None:
            # paced: a ROM build not done by its frame defers the switch, never stalls a frame
            sim.schedule_settings = dataclasses.replace(sim.schedule_settings, block=False)
        self.pilot = None
        self.flightgear_to = None
        if options.flightgear is not None:
            host, port = parse_host_port(options.flightgear)
            addr = flightgear_output(sim.link, host, port, options.flightgear_rate_hz, folder)
            self.flightgear_to = (addr, port)
        if options.input_port is not None:
            self.pilot = PilotInput(
                sim.link, options.input_port, options.input_bind, frame_count=lambda: sim.frame_count
            )
            if self.pilot.warning:
                sim.warnings.append(self.pilot.warning)
                say(f"warning: {self.pilot.warning}")
            host, port = self.pilot.address
            say(f"pilot input listening on {host}:{port}")
        self.wall_s = 0.0

    def start(self) -> None:
        """The run starts now (the pacer's clock)."""
        if self.pacer is not None:
            self.pacer.start()

    def before_frame(self) -> None:
        """Sleep until the frame is due, then apply the pilot's commands."""
        if self.pacer is not None:
            self.wall_s = self.pacer.tick()
        if self.pilot is not None:
            self.pilot.poll()

    def close(self) -> PacingReport | None:
        """Stop: close the pilot input.

        Returns
        -------
        PacingReport or None
            The pacing (None when not paced).
        """
        if self.pilot is not None:
            self.pilot.close()
        return self.pacer.stop() if self.pacer is not None and self.pacer._t0 is not None else None
