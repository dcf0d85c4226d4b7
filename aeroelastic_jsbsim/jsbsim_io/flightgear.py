"""FlightGear's native FDM packet: JSBSim's own FLIGHTGEAR output, sent by UDP to one named host.

JSBSim writes FlightGear's ``FGNetFDM`` packet itself (src/input_output/FGOutputFG.cpp,
net_fdm.hxx): version 24, 408 bytes, every field big-endian. :func:`flightgear_output`
gives a running simulation that output through JSBSim's ``<output type="FLIGHTGEAR"
protocol="UDP">`` directive (``FGFDMExec.set_output_directive``), addressed to the one host
and port the user names (JSBSim sends to the ``name`` of the directive and nowhere else; the
host is resolved here first so that a bad name is an error before the run, and a broadcast
or multicast address is refused). The rate is JSBSim's: a whole divisor of the frame rate,
int(0.5 + 1 / (dt rate)) frames per packet (60 Hz at 120 Hz frames: every second frame).
``cur_time`` carries the simulated time in ms (``<time type="simulation"
resolution="0.001"/>``), so a listener can match packets to the CSV.

:func:`decode_native_fdm` reads the fields a visual system needs (a listener, the tests).
FlightGear itself: ``fgfs --fdm=null --native-fdm=socket,in,60,,PORT,udp`` (docs/realtime.md).
"""

from __future__ import annotations

import ipaddress
import os
import socket
import struct
from pathlib import Path
from xml.sax.saxutils import quoteattr

from aeroelastic_jsbsim.errors import InputError

FG_NET_FDM_VERSION = 24
"""The FGNetFDM version JSBSim 1.3 writes and FlightGear accepts (JSBSim PR #1234)."""
PACKET_BYTES = 408
_HEAD = struct.Struct(">II3df5f")  # version, padding, lon, lat, alt, agl, phi theta psi alpha beta
_CUR_TIME = struct.Struct(">I")
_CUR_TIME_OFFSET = 356


class FlightGearError(InputError):
    """A bad ``--flightgear`` address or rate."""


def parse_host_port(text: str) -> tuple[str, int]:
    """``HOST:PORT`` (``[v6]:PORT`` for IPv6) as (host, port).

    Parameters
    ----------
    text : str

    Returns
    -------
    (str, int)

    Raises
    ------
    FlightGearError
        When malformed.
    """
    host, sep, port = text.rpartition(":")
    host = host[1:-1] if host.startswith("[") and host.endswith("]") else host
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise FlightGearError(f"--flightgear {text!r}: expected HOST:PORT with a port 1-65535")
    return host, int(port)


def resolve_host(host: str) -> str:
    """The one address ``host`` names (unicast only).

    Parameters
    ----------
    host : str
        A host name or address.

    Returns
    -------
    str
        Its address.

    Raises
    ------
    FlightGearError
        When it does not resolve, or is a broadcast, multicast or unspecified address.
    """
    try:
        addr = socket.getaddrinfo(host, None, type=socket.SOCK_DGRAM)[0][4][0]
    except socket.gaierror as exc:
        raise FlightGearError(f"--flightgear host {host!r}: {exc}") from None
    ip = ipaddress.ip_address(addr)
    if ip.is_multicast or ip.is_unspecified or (ip.version == 4 and addr.endswith(".255")):
        raise FlightGearError(f"--flightgear host {host!r} ({addr}): not one host (broadcast or multicast)")
    return addr


def flightgear_directive(host: str, port: int, rate_hz: float) -> str:
    """JSBSim's ``<output>`` directive for the native FDM packet by UDP to ``host:port``.

    Parameters
    ----------
    host : str
        The receiving address.
    port : int
        Its UDP port.
    rate_hz : float
        Packets per second.

    Returns
    -------
    str
        The directive file's text.
    """
    return (
        f'<?xml version="1.0"?>\n<output name={quoteattr(host)} type="FLIGHTGEAR" protocol="UDP" '
        f'port="{int(port)}" rate="{float(rate_hz)!r}">\n'
        '  <time type="simulation" resolution="0.001"/>\n</output>\n'
    )


def flightgear_output(
    link, host: str, port: int, rate_hz: float = 60.0, folder: str | os.PathLike = "."
) -> str:
    """Send the native FDM packet of ``link``'s JSBSim to ``host:port`` from now on.

    Parameters
    ----------
    link : JSBSimLink
        A loaded JSBSim (model or script).
    host : str
        The receiving host (resolved first: :func:`resolve_host`).
    port : int
        Its UDP port.
    rate_hz : float
        Packets per second (at most the frame rate; JSBSim rounds to a whole frame divisor).
    folder : path
        Where the directive file is written.

    Returns
    -------
    str
        The address packets go to.
    """
    if not 0 < rate_hz <= 1.0 / link.dt_s + 1e-9:
        raise FlightGearError(f"--flightgear-rate {rate_hz:g}: must be > 0 and at most the frame rate")
    addr = resolve_host(host)
    path = Path(folder) / "flightgear_output.xml"
    path.write_text(flightgear_directive(addr, port, rate_hz))
    if not link.fdm.set_output_directive(str(path)):
        raise FlightGearError(f"JSBSim refused the FlightGear output directive {path}")
    return addr


def decode_native_fdm(packet: bytes) -> dict:
    r"""The leading fields of a native FDM packet (SI and radians, as FlightGear's).

    Parameters
    ----------
    packet : bytes
        One packet (408 bytes).

    Returns
    -------
    dict
        version, longitude_rad, latitude_rad (geodetic), altitude_m (above sea level),
        agl_m, phi_rad, theta_rad, psi_rad, alpha_rad, beta_rad, cur_time (the simulated
        time in ms with JSBSim's ``<time type="simulation" resolution="0.001">``).

    Examples
    --------
    >>> pkt = _HEAD.pack(24, 0, 0.1, 0.9, 3048.0, 3000.0, 0.0, 0.05, 1.0, 0.04, 0.0).ljust(408, b"\0")
    >>> decode_native_fdm(pkt)["altitude_m"]
    3048.0
    """
    if len(packet) < PACKET_BYTES:
        raise ValueError(f"native FDM packet of {len(packet)} bytes, expected {PACKET_BYTES}")
    v = _HEAD.unpack_from(packet)
    names = (
        "version",
        "padding",
        "longitude_rad",
        "latitude_rad",
        "altitude_m",
        "agl_m",
        "phi_rad",
        "theta_rad",
        "psi_rad",
        "alpha_rad",
        "beta_rad",
    )
    out = dict(zip(names, v, strict=True))
    out.pop("padding")
    out["cur_time"] = _CUR_TIME.unpack_from(packet, _CUR_TIME_OFFSET)[0]
    return out
