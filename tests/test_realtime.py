"""Real time, FlightGear's native packet, pilot input on loopback.

coupling/realtime.py, coupling/pilot_input.py, jsbsim_io/flightgear.py.
"""

from __future__ import annotations

import csv
import os
import re
import socket
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_error, run_cli

from aeroelastic_jsbsim.coupling.pilot_input import bind_warning
from aeroelastic_jsbsim.coupling.realtime import Pacer
from aeroelastic_jsbsim.jsbsim_io.aircraft_xml import augment_aircraft_tree
from aeroelastic_jsbsim.jsbsim_io.flightgear import decode_native_fdm, parse_host_port

REPO = Path(__file__).resolve().parent.parent
FLEX = REPO / "aircraft" / "flex737"


def _read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    cols = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {c: data[:, i] for i, c in enumerate(cols)}


# ------------------------------------------------------------------------------- pacing
class FakeClock:
    """A wall clock the test advances: sleeping moves it, a frame's work moves it."""

    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t

    def sleep(self, s):
        self.t += s + 1e-5  # the sleep's overshoot: 10 us


def test_pacer_counts_lateness_overruns_and_slips():
    """Frames of 1 ms work at 10 ms frames are on time; a 25 ms frame is one overrun and makes
    the next two frames late (caught up back to back); a 0.5 s stall is a slip (the clock is
    re-based, not caught up in a burst); the real-time factor is wall over simulated time."""
    clk = FakeClock()
    p = Pacer(0.01, late_s=1e-3, max_behind_s=0.25, clock=clk, sleep=clk.sleep)
    p.start()
    work = [0.001] * 10 + [0.025] + [0.001] * 10 + [0.5] + [0.001] * 10
    for w in work:
        p.tick()
        clk.t += w
    r = p.stop()
    assert r.frames == len(work)
    assert r.overruns == 2  # the 25 ms frame and the 0.5 s one
    assert r.slips == 1 and r.slipped_s == pytest.approx(0.5 - 0.01 + 1e-5, abs=1e-9)
    # late: after the 25 ms frame two frames start late (15 ms, 6 ms), after the stall one (the slip)
    assert r.late_frames == 3
    assert r.max_lateness_s == pytest.approx(0.5 - 0.01 + 1e-5, abs=1e-9)
    assert r.real_time_factor == pytest.approx((clk.t - 100.0) / (len(work) * 0.01))


# ------------------------------------------------------------------------------- XML patch
def test_patch_keeps_network_outputs_only_when_asked_and_always_strips_the_input():
    xml = (
        '<fdm_config><input port="1137"/><output name="localhost" type="FLIGHTGEAR" port="5550" '
        'protocol="UDP" rate="60"/><output name="out.csv" type="CSV" rate="10"/></fdm_config>'
    )
    root = ET.fromstring(xml)
    removed, _ = augment_aircraft_tree(root, location_in=(0, 0, 0))
    assert [o.get("type") for o in root.findall("output")] == ["CSV"] and root.find("input") is None
    assert len(removed) == 2
    root = ET.fromstring(xml)
    removed, _ = augment_aircraft_tree(root, location_in=(0, 0, 0), keep_network_outputs=True)
    assert [o.get("type") for o in root.findall("output")] == ["FLIGHTGEAR", "CSV"]
    assert root.find("input") is None and removed == ["<input port=1137 type=SOCKET>"]


def test_bad_live_options_are_one_line_errors(capsys):
    one_line_error(*run_cli(["maneuver", FLEX, "--flightgear", "nohostport"], capsys)[::2], "HOST:PORT")
    one_line_error(*run_cli(["maneuver", FLEX, "--input-bind", "0.0.0.0"], capsys)[::2], "--input-port")
    for addr in ("255.255.255.255", "224.0.0.1", "0.0.0.0"):  # not one host: refused before any run
        one_line_error(
            *run_cli(["maneuver", FLEX, "--flightgear", f"{addr}:5550"], capsys)[::2], "not one host"
        )
    assert parse_host_port("[::1]:5550") == ("::1", 5550)
    assert bind_warning("127.0.0.1") is None and bind_warning("::1") is None
    assert "every interface" in bind_warning("0.0.0.0")


# ------------------------------------------------------------------------------- FlightGear
def test_flightgear_packets_at_the_asked_rate_match_the_csv(tmp_path):
    """A UDP listener on loopback decodes JSBSim's native FDM packets: version 24, one every
    2 frames at 60 Hz (cur_time, the simulated time in ms, steps by 1/60 s), and altitude,
    pitch and bank equal to the CSV's at that time (the packet's f32 angles to 1e-6 rad)."""
    from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverCase, run_maneuver
    from aeroelastic_jsbsim.coupling.realtime import LiveOptions

    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(0.5)
    port = rx.getsockname()[1]
    packets, stop = [], threading.Event()

    def listen():
        while not stop.is_set():
            try:
                packets.append(decode_native_fdm(rx.recv(2048)))
            except TimeoutError:
                pass

    th = threading.Thread(target=listen, daemon=True)
    th.start()
    csv_path = tmp_path / "fg.csv"
    live = LiveOptions(flightgear=f"127.0.0.1:{port}", flightgear_rate_hz=60.0)
    run_maneuver(ManeuverCase(str(FLEX), duration_s=3.0, csv=str(csv_path)), live)
    time.sleep(0.3)
    stop.set()
    th.join()
    rx.close()
    h = _read_csv(csv_path)
    run = [p for p in packets if p["cur_time"] > 0]  # after the trim (its packets carry time 0)
    assert {p["version"] for p in packets} == {24}
    t_ms = np.array([p["cur_time"] for p in run])
    assert len(run) >= 175 and set(np.diff(t_ms)) <= {16, 17}  # 1/60 s in whole ms
    for p in run[:: len(run) // 10]:
        i = int(np.argmin(np.abs(h["time_s"] - p["cur_time"] / 1000.0)))
        assert abs(h["time_s"][i] * 1000.0 - p["cur_time"]) < 1.0
        assert p["altitude_m"] == pytest.approx(h["altitude_ft"][i] * 0.3048, abs=1e-3)
        assert np.degrees(p["theta_rad"]) == pytest.approx(h["theta_deg"][i], abs=1e-4)
        assert np.degrees(p["phi_rad"]) == pytest.approx(h["phi_deg"][i], abs=1e-4)


# ------------------------------------------------------------------------------- pilot input
def _listening(pid):
    """The TCP addresses process ``pid`` listens on, from the operating system (psutil, else
    ``ss -ltnp``): [(ip, port)]."""
    try:
        import psutil
    except ImportError:
        out = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
        rows = [r.split() for r in out.splitlines() if f"pid={pid}," in r]
        return [tuple(r[3].rsplit(":", 1)) for r in rows]
    return [
        (c.laddr.ip, c.laddr.port)
        for c in psutil.Process(pid).net_connections(kind="tcp")
        if c.status == "LISTEN"
    ]


def test_pilot_input_on_loopback_commands_a_step_in_real_time(tmp_path):
    """A real-time run with --input-port 0: the operating system shows it listening on
    127.0.0.1 only; a client sets the elevator command; the run's elevator takes it on the
    frame after the command was applied (within one frame); the flexible response equals the
    same step given with --input in a run that is not paced (same frames)."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(REPO)}
    rt_csv, ref_csv = tmp_path / "rt.csv", tmp_path / "ref.csv"
    # --frozen-rom in both: paced, a ROM switch waits for its build (its frame depends on the
    # wall clock, by design), so only the frozen ROM makes the two runs frame for frame alike
    cmd = [
        sys.executable,
        "-m",
        "aeroelastic_jsbsim",
        "maneuver",
        str(FLEX),
        "--duration-s",
        "4",
        "--frozen-rom",
    ]
    proc = subprocess.Popen(
        [*cmd, "--realtime", "--input-port", "0", "-o", str(rt_csv)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    try:
        line = ""
        while "listening on" not in line:
            line = proc.stderr.readline()
            assert line, "the run ended before its pilot input listened"
        host, port = re.search(r"listening on (\S+):(\d+)", line).groups()
        assert host == "127.0.0.1"
        addrs = _listening(proc.pid)
        assert addrs and all(ip == "127.0.0.1" for ip, _ in addrs), addrs
        with socket.create_connection(("127.0.0.1", int(port)), timeout=20) as s:
            f = s.makefile("rw", newline="\r\n")
            assert "Connected" in f.readline()
            f.write("get fcs/elevator-cmd-norm\n")
            f.flush()
            trim_cmd = float(f.readline().split("=")[1])
            time.sleep(1.5)
            f.write(f"set fcs/elevator-cmd-norm {trim_cmd + 0.05!r}\n")
            f.flush()
            assert f.readline().strip() == "set successful"
            f.write("quit\n")
            f.flush()
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    t_cmd = float(re.search(r"pilot input: t = (\S+) s", out).group(1))
    assert "real time:" in out
    h = _read_csv(rt_csv)
    k = int(np.argmin(np.abs(h["time_s"] - t_cmd)))  # the row of the frame before the command acts
    de = np.diff(h["elevator_deg"])
    moved = np.flatnonzero(np.abs(de) > 1e-9)
    assert moved.size == 1 and moved[0] == k, (moved, k)  # the next frame has it
    gain_deg = 0.3 * 180.0 / np.pi  # 737: elevator range +-0.3 rad per unit command
    amp = 0.05 * gain_deg
    spec = f"elevator-step:amplitude_deg={amp!r},start_s={t_cmd - 1 / 240!r},ramp_s=0"
    ref = subprocess.run(
        [*cmd, "--input", spec, "-o", str(ref_csv)], env=env, cwd=tmp_path, capture_output=True
    )
    assert ref.returncode == 0, ref.stderr
    r = _read_csv(ref_csv)
    n = min(len(r["time_s"]), len(h["time_s"]))
    for c in (
        "elevator_deg",
        "nz_pilot_g",
        "nz_cg_g",
        "az_right_wing_tip_ft_s2",
        "e01_sym_wing_bending_1_ft",
    ):
        scale = np.max(np.abs(r[c][:n] - r[c][0])) + 1e-12
        err = np.max(np.abs(h[c][:n] - r[c][:n])) / scale
        print(f"{c}: paced pilot step against the --input step, largest difference / peak change {err:.1e}")
        assert err < 1e-6, c
