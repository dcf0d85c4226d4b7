"""Campaigns (campaigns/envelope.py, store.py, correlated.py): a condition's cases share one
trimmed simulation and still do not depend on what ran before; the envelope command; a
scheduler and a worker in another folder with another HOME give the local run's files byte
for byte; a worker killed mid-campaign loses and duplicates no case; the correlated loads'
critical points lie on the hull and in their case's CSV at the stated time."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns import envelope
from aeroelastic_jsbsim.campaigns.gust_loads import (
    certification_from_config,
    envelope_grid,
    equivalent_airspeed_kt,
    gust_cases,
)
from aeroelastic_jsbsim.campaigns.maneuvers import run_maneuver
from aeroelastic_jsbsim.cli import main

AC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"
ENV = {**os.environ, "OMP_NUM_THREADS": "1"}
ENVELOPE = ["--altitudes-ft", "25000,34000", "--machs", "0.7,0.9", "--gradients-ft", "50,250"]
COMPARED = ("*.csv", "histories.parquet")  # summary.* and timings.json hold wall times


def _files(folder: Path) -> dict[str, bytes]:
    out = {}
    for pat in COMPARED:
        for p in sorted(folder.glob(pat)):
            if not p.name.startswith("summary"):
                out[p.name] = p.read_bytes()
    return out


def test_envelope_grid_clipped_to_vc_mc_and_vd_md():
    w = certification_from_config(load_aircraft_dir(AC))
    assert (w.vc_keas, w.mc, w.vd_keas, w.md) == (340.0, 0.82, 400.0, 0.89)
    # ISA hand check: Mach 0.7 at 25,000 ft, a = 1016.1 ft/s, sigma = 0.44812
    assert equivalent_airspeed_kt(25000.0, 0.7) == pytest.approx(
        0.7 * 1016.1 * 0.44812**0.5 / 1.68781, rel=1e-3
    )
    # the envelope reaches V_D/M_D (U_ref interpolated between V_C and V_D, CS-25.341(a)(5)(iii)):
    # 10,000 ft Mach 0.65 is 356 kt EAS, 34,000 ft Mach 0.85 above M_C, both inside V_D/M_D
    points, skipped = envelope_grid(w, [10000.0, 34000.0], [0.65, 0.85, 0.9])
    why = dict((p.name, r) for p, r in skipped)
    assert [p.name for p in points] == ["h10000_M0.650", "h34000_M0.650", "h34000_M0.850"]
    assert "EAS above V_D = 400" in why["h10000_M0.850"] and "above M_D = 0.89" in why["h34000_M0.900"]
    points, _ = envelope_grid(w, [34000.0], [0.85], at_vd=True)
    assert [p.name for p in points] == ["h34000_M0.850"]


@pytest.fixture(scope="module")
def payload():
    return envelope.pack_aircraft(AC)


def test_cases_of_a_condition_do_not_depend_on_what_ran_before(payload):
    cfg = load_aircraft_dir(AC)
    cases = gust_cases(cfg, "/unused", 25000.0, 0.7, gradients_ft=(50.0, 250.0))
    envelope._SIMS.clear()
    alone = envelope.run_chunk(payload, [cases[3]])[0]
    envelope._SIMS.clear()
    after = envelope.run_chunk(payload, cases)
    assert [o.status for o in after] == ["ok"] * 4
    assert np.array_equal(after[3].history, alone.history)  # bit for bit
    # against a fresh process-style run (trim, attach, run): the restored trim differs from
    # JSBSim's trimmed state only by its engine state; the peak wing-root bending increment
    # agrees to 1e-4 of itself
    fresh = run_maneuver(cases[3][1])
    j = fresh.columns.index("wing_root_right_bending_lbft")
    d_fresh = fresh.history[:, j] - fresh.history[0, j]
    d_camp = after[3].history[:, j] - after[3].history[0, j]
    assert after[3].history.shape == fresh.history.shape
    assert np.max(np.abs(d_camp)) == pytest.approx(np.max(np.abs(d_fresh)), rel=1e-4)


def test_unpack_is_keyed_by_content(payload, tmp_path):
    a = envelope.unpack_aircraft(payload, tmp_path)
    assert a.name == "flex737" and (a / "flex737.toml").read_bytes() == (AC / "flex737.toml").read_bytes()
    assert envelope.unpack_aircraft(payload, tmp_path) == a
    assert load_aircraft_dir(a).name == "flex737"


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    rc = main(["gust-loads", str(AC), *ENVELOPE, "--jobs", "2", "-o", str(out)])
    assert rc == 0
    return out


def test_envelope_command_outputs(local_run):
    out = local_run
    rows = list(csv.DictReader((out / "conditions.csv").open()))
    assert [(r["point"], r["status"]) for r in rows] == [
        ("h25000_M0.700", "run"),
        ("h34000_M0.700", "run"),
        ("h25000_M0.900", "skipped"),
        ("h34000_M0.900", "skipped"),
    ]
    names = sorted(p.stem for p in out.glob("h*.csv"))
    assert len(names) == 8 and names[0] == "h25000_M0.700_H050_down"
    import pandas as pd

    df = pd.read_parquet(out / "histories.parquet")
    assert sorted(df["case"].unique()) == names
    for n in names:  # every case's CSV is its rows of the store, value for value
        one = df[df["case"] == n]
        head = (out / f"{n}.csv").read_text().splitlines()[0].split(",")
        data = np.loadtxt(out / f"{n}.csv", delimiter=",", skiprows=1)
        assert one.shape[0] == data.shape[0]
        np.testing.assert_allclose(one[head].to_numpy(), data, rtol=1e-8, atol=0)
    assert set(df["gradient_ft"]) == {50.0, 250.0} and set(df["sense"]) == {1.0, -1.0}
    import dask.dataframe as dd

    ddf = dd.read_parquet(out / "histories.parquet", filters=[("case", "==", names[0])])
    assert len(ddf.compute()) == len(df[df["case"] == names[0]])


def test_critical_point_on_the_hull_and_in_its_case_csv(local_run):
    from scipy.spatial import ConvexHull

    out = local_run
    rows = list(csv.DictReader((out / "critical.csv").open()))
    root = [r for r in rows if r["monitor"] == "wing_root_right"]
    assert [(r["component"], r["extreme"]) for r in root] == [
        (c, e) for c in ("shear_lbf", "bending_lbft", "torque_lbft") for e in ("max", "min")
    ]
    bmax = next(r for r in root if r["component"] == "bending_lbft" and r["extreme"] == "max")
    # in its case's CSV at the stated time, with the other components of that instant
    with open(out / f"{bmax['case']}.csv") as f:
        data = list(csv.DictReader(f))
    at = next(r for r in data if r["time_s"] == bmax["time_s"])
    for k in ("shear_lbf", "bending_lbft", "torque_lbft"):
        assert at[f"wing_root_right_{k}"] == bmax[k]
    # the maximum over every frame of every case, and a vertex of the (bending, torque) hull
    pts = []
    for p in sorted(out.glob("h*.csv")):
        with open(p) as f:
            for r in csv.DictReader(f):
                pts.append(
                    (float(r["wing_root_right_bending_lbft"]), float(r["wing_root_right_torque_lbft"]))
                )
    pts = np.array(pts)
    assert float(bmax["value"]) == pts[:, 0].max()
    hull = pts[ConvexHull(pts).vertices]
    assert any((h == (float(bmax["bending_lbft"]), float(bmax["torque_lbft"]))).all() for h in hull)
    assert (out / "potato_wing_root_right_bending_torque.png").stat().st_size > 10000


def _start_cluster(tmp: Path, n_workers: int):
    """A scheduler and workers (no nanny) started in their own folder with their own HOME."""
    work = tmp / "cluster_cwd"
    home = tmp / "cluster_home"
    for d in (work, home):
        d.mkdir()
    # the package from this tree (where the installed one may point elsewhere), nothing else shared
    env = {
        **ENV,
        "HOME": str(home),
        "TMPDIR": str(home),
        "PYTHONPATH": str(Path(__file__).resolve().parents[1]),
    }
    sfile = work / "scheduler.json"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env, "cwd": work}
    dask = [sys.executable, "-m", "dask"]
    sched = subprocess.Popen(
        [
            *dask,
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(sfile),
        ],
        **quiet,
    )
    procs = [sched]
    for _ in range(300):
        if sfile.exists() and sfile.stat().st_size:
            break
        time.sleep(0.05)
    address = json.loads(sfile.read_text())["address"]
    for _ in range(n_workers):
        procs.append(
            subprocess.Popen(
                [*dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"], **quiet
            )
        )
    return address, procs


def _stop(procs):
    for p in reversed(procs):
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


def test_remote_cluster_in_another_folder_gives_identical_files(local_run, tmp_path, monkeypatch):
    address, procs = _start_cluster(tmp_path, 1)
    try:
        client = tmp_path / "client"
        shutil.copytree(AC, client / "aircraft" / "flex737")
        monkeypatch.chdir(client)  # relative paths, from the client's folder only
        rc = main(["gust-loads", "aircraft/flex737", *ENVELOPE, "-o", "out", "--scheduler", address])
        assert rc == 0
        assert _files(client / "out") == _files(local_run)
        summary = json.loads((client / "out" / "summary.json").read_text())
        assert summary["n_workers"] == 1 and {c["status"] for c in summary["cases"]} == {"ok"}
        assert not (tmp_path / "cluster_cwd" / "out").exists()  # the worker wrote nothing there
    finally:
        _stop(procs)


def test_killed_worker_cases_rerun_elsewhere_none_lost_or_duplicated(local_run, tmp_path, monkeypatch):
    address, procs = _start_cluster(tmp_path, 2)
    try:
        out = tmp_path / "out"
        cmd = [sys.executable, "-m", "aeroelastic_jsbsim", "gust-loads", str(AC), *ENVELOPE]
        client = subprocess.Popen(
            [*cmd, "-o", str(out), "--scheduler", address],
            env=ENV,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        from distributed import Client

        with Client(address, timeout="20s", set_as_default=False) as watch:
            watch.wait_for_workers(2, timeout=60)
            pids = watch.run(os.getpid)  # worker address -> pid (no nanny: our process)
            deadline = time.time() + 300
            busy = []
            while not busy and time.time() < deadline and client.poll() is None:
                busy = [
                    a for a, ks in watch.processing().items() if any(str(k).startswith("cases-") for k in ks)
                ]
                time.sleep(0.02)
            assert busy, "no worker ever ran a task"
            victim = next(p for p in procs[1:] if p.pid == pids[busy[0]])
            victim.send_signal(signal.SIGKILL)  # a worker with a task in hand, mid-campaign
            victim.wait(timeout=20)
        stdout, stderr = client.communicate(timeout=600)
        assert client.returncode == 0, stderr.decode()[-2000:]
        assert not list(out.glob("*.partial*"))
        summary = json.loads((out / "summary.json").read_text())
        names = [c["case"] for c in summary["cases"]]
        assert len(names) == len(set(names)) == 8 and {c["status"] for c in summary["cases"]} == {"ok"}
        assert _files(out) == _files(local_run)
    finally:
        _stop(procs)
