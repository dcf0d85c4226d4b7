"""Pilot input: JSBSim's property protocol on a TCP socket bound to loopback, served between frames.

JSBSim has an input socket of its own (``<input port="..."/>``, FGInputSocket), but it binds
every interface (INADDR_ANY in src/input_output/FGfdmSocket.cpp) and the address cannot be
chosen from the XML; a connection can set any property, the simulation's own controls
included. So this package serves the same text protocol itself, on 127.0.0.1 unless the user
opens it (``bind``, with a warning), and the aircraft patch strips JSBSim's own input
(:mod:`~.jsbsim_io.aircraft_xml`).

Protocol (JSBSim's, one command per line, CR/LF or LF): ``set PROPERTY VALUE`` (reply
``set successful``, or ``Unknown property PROPERTY``), ``get PROPERTY`` (``PROPERTY = VALUE``),
``help``, ``quit``. The greeting is ``Connected to aeroelastic-jsbsim`` and no prompt is
sent (a script reads one reply line per command).

:meth:`PilotInput.poll` is called once before every frame (JSBSim likewise polls its socket
inside ``Run()``): it accepts connections, reads what has arrived without waiting, and applies
the ``set`` commands at once, so a command acts on the next frame. Each applied command is
recorded (``PilotInput.applied``: frame count, simulated time, property, value). The
socket is non-blocking and polled with ``select`` at zero timeout: no thread.
"""

from __future__ import annotations

import ipaddress
import selectors
import socket
from dataclasses import dataclass

from aeroelastic_jsbsim.errors import InputError
from aeroelastic_jsbsim.jsbsim_io.link import JSBSimLinkError

LOOPBACK = "127.0.0.1"


class PilotInputError(InputError):
    """A bad bind address or port."""


@dataclass(frozen=True)
class AppliedCommand:
    """One ``set`` applied.

    The frame count before the frame it acts on, the simulated time (s), property and value.
    """

    frame: int
    time_s: float
    prop: str
    value: float


def bind_warning(address: str) -> str | None:
    """The warning for a bind address that is not loopback.

    Parameters
    ----------
    address : str
        The address the server listens on.

    Returns
    -------
    str or None
        The warning, None for a loopback address.
    """
    try:
        ip = ipaddress.ip_address(address)
    except ValueError:
        return (
            f"pilot input bound to {address}: reachable from the network, and a connection can set any "
            "JSBSim property; use it on a trusted network only"
        )
    if ip.is_loopback:
        return None
    where = "every interface" if ip.is_unspecified else "the network"
    return (
        f"pilot input bound to {address}: reachable from {where}, "
        "and a connection can set any JSBSim property; use it on a trusted network only"
    )


class PilotInput:
    """A property server on a TCP port for pilot input between frames (module note).

    Parameters
    ----------
    link : JSBSimLink
        The simulation's JSBSim link (properties are looked up and set through it).
    port : int
        TCP port (0: one the system chooses, see ``address``).
    bind : str
        The address to listen on (default loopback, 127.0.0.1).
    frame_count : callable, optional
        The simulation's frame count (for ``applied``).

    Examples
    --------
    >>> srv = PilotInput(sim.link, 0)  # doctest: +SKIP
    >>> srv.address  # doctest: +SKIP
    ('127.0.0.1', 40123)
    >>> srv.poll()  # before every frame  # doctest: +SKIP
    """

    def __init__(self, link, port: int, bind: str = LOOPBACK, frame_count=None):
        if not (isinstance(port, int) and 0 <= port <= 65535):
            raise PilotInputError(f"--input-port {port!r}: must be an integer 0-65535")
        self.link = link
        self._frame = frame_count or (lambda: 0)
        try:
            infos = socket.getaddrinfo(bind, port, type=socket.SOCK_STREAM)
        except socket.gaierror as exc:
            raise PilotInputError(f"--input-bind {bind}: {exc}") from None
        family, _, _, _, addr = infos[0]
        self.warning = bind_warning(addr[0])
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            sock.close()
            raise PilotInputError(f"--input-port {port} on {bind}: {exc.strerror or exc}") from None
        sock.listen(4)
        sock.setblocking(False)
        self._sock = sock
        self.address = sock.getsockname()[:2]
        self._sel = selectors.DefaultSelector()
        self._sel.register(sock, selectors.EVENT_READ, None)
        self._buf: dict[socket.socket, bytes] = {}
        self.applied: list[AppliedCommand] = []

    def poll(self) -> None:
        """Accept, read what has arrived, apply the commands (no waiting)."""
        for key, _ in self._sel.select(0):
            if key.data is None:
                try:
                    conn, _ = self._sock.accept()
                except BlockingIOError:
                    continue
                conn.setblocking(False)
                self._sel.register(conn, selectors.EVENT_READ, "conn")
                self._buf[conn] = b""
                self._send(conn, "Connected to aeroelastic-jsbsim")
                continue
            conn = key.fileobj
            try:
                data = conn.recv(4096)
            except (BlockingIOError, InterruptedError):
                continue
            except OSError:
                data = b""
            if not data:
                self._drop(conn)
                continue
            buf = self._buf[conn] + data
            *lines, self._buf[conn] = buf.split(b"\n")
            for line in lines:
                if self._command(conn, line.decode("utf-8", "replace").strip()) == "quit":
                    self._drop(conn)
                    break

    def _command(self, conn, line: str) -> str | None:
        if not line:
            return None
        words = line.split()
        cmd = words[0].lower()
        if cmd == "quit":
            return "quit"
        if cmd == "help":
            self._send(conn, "commands: set PROPERTY VALUE | get PROPERTY | help | quit")
        elif cmd == "set" and len(words) == 3:
            try:
                value = float(words[2])
            except ValueError:
                self._send(conn, f"bad value {words[2]!r}")
                return None
            try:
                node = self.link.node(words[1])
            except JSBSimLinkError:
                self._send(conn, f"Unknown property {words[1]}")
                return None
            node.set_double_value(value)
            t = self.link.fdm.get_sim_time()
            self.applied.append(AppliedCommand(self._frame(), t, words[1], value))
            self._send(conn, "set successful")
        elif cmd == "get" and len(words) == 2:
            try:
                value = self.link.node(words[1]).get_double_value()
            except JSBSimLinkError:
                self._send(conn, f"Unknown property {words[1]}")
                return None
            self._send(conn, f"{words[1]} = {value!r}")
        else:
            self._send(conn, f"unknown command {line!r} (help lists them)")
        return None

    def _send(self, conn, text: str) -> None:
        try:
            conn.sendall((text + "\r\n").encode())
        except OSError:
            pass

    def _drop(self, conn) -> None:
        self._sel.unregister(conn)
        self._buf.pop(conn, None)
        conn.close()

    def close(self) -> None:
        """Close every connection and the listening socket."""
        for conn in list(self._buf):
            self._drop(conn)
        self._sel.unregister(self._sock)
        self._sock.close()
        self._sel.close()
