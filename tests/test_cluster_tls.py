"""A Dask cluster over TLS with certificates of `cluster-certs`, on loopback: the batch gives
the local run's CSVs byte for byte; without a certificate, or with another CA's, it is refused
with one line and nothing runs. The local cluster listens on loopback only."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from aeroelastic_jsbsim.campaigns.batch import BatchSetupError, _probe_scheduler, dask_client
from aeroelastic_jsbsim.cli import main

pytest.importorskip("cryptography")

AC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"
ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def _csvs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.csv")) if not p.name.startswith("summary")}


def _tls_scheduler(tmp_path, certs: Path):
    sfile = tmp_path / "scheduler.json"
    tls = ["--tls-ca-file", str(certs / "ca.pem")]
    sched = subprocess.Popen(
        [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--protocol", "tls"]
        + ["--no-dashboard", "--scheduler-file", str(sfile), *tls]
        + ["--tls-cert", str(certs / "scheduler.pem"), "--tls-key", str(certs / "scheduler-key.pem")],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )
    for _ in range(600):
        if sfile.exists() and sfile.stat().st_size:
            break
        time.sleep(0.05)
    address = json.loads(sfile.read_text())["address"]
    worker = subprocess.Popen(
        [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1", "--no-dashboard", *tls]
        + ["--tls-cert", str(certs / "worker.pem"), "--tls-key", str(certs / "worker-key.pem")],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
    )
    return sched, worker, address


def _stop(*procs):
    for p in procs:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    d = tmp_path_factory.mktemp("tls")
    cases = [{"name": f"M{round(m * 100)}", "mach": m} for m in (0.6, 0.7)]
    f = d / "cases.json"
    doublet = "elevator-doublet:amplitude_deg=2,start_s=0.2,period_s=0.6,ramp_s=0.1"
    f.write_text(json.dumps({"defaults": {"duration_s": 0.8, "input": [doublet]}, "cases": cases}))
    return f


def test_cluster_certs_writes_a_ca_and_three_signed_pairs_keys_private(tmp_path, capsys):
    from cryptography import x509

    assert main(["cluster-certs", str(tmp_path / "certs")]) == 0
    names = sorted(p.name for p in (tmp_path / "certs").iterdir())
    assert names == sorted(
        ["ca.pem"] + [f"{r}{s}.pem" for r in ("scheduler", "worker", "client") for s in ("", "-key")]
    )
    ca = x509.load_pem_x509_certificate((tmp_path / "certs" / "ca.pem").read_bytes())
    for role in ("scheduler", "worker", "client"):
        cert = x509.load_pem_x509_certificate((tmp_path / "certs" / f"{role}.pem").read_bytes())
        cert.verify_directly_issued_by(ca)  # signed by the CA (raises otherwise)
        assert (tmp_path / "certs" / f"{role}-key.pem").stat().st_mode & 0o077 == 0
    rc = main(["cluster-certs", str(tmp_path / "certs")])  # never over an existing set
    assert rc == 2 and "holds certificates already" in capsys.readouterr().err


def test_tls_batch_byte_identical_to_local_and_refused_without_the_right_certificate(spec, tmp_path, capsys):
    certs, other = tmp_path / "certs", tmp_path / "other"
    assert main(["cluster-certs", str(certs)]) == 0
    assert main(["cluster-certs", str(other)]) == 0
    local = tmp_path / "local"
    assert main(["maneuver", str(AC), "--batch", str(spec), "-o", str(local), "--jobs", "1"]) == 0
    ref = _csvs(local)
    assert len(ref) == 2
    sched, worker, address = _tls_scheduler(tmp_path, certs)
    try:
        assert address.startswith("tls://127.0.0.1:")
        capsys.readouterr()
        base = ["maneuver", str(AC), "--batch", str(spec), "--scheduler", address]
        assert main([*base, "-o", str(tmp_path / "tls"), "--tls", str(certs)]) == 0
        assert _csvs(tmp_path / "tls") == ref  # byte for byte
        # refused, one line, nothing written: no --tls; another CA's client pair; no client pair
        nocert = tmp_path / "nocert"
        nocert.mkdir()
        shutil.copy(certs / "ca.pem", nocert / "ca.pem")
        for extra, needle in (
            ([], "needs --tls DIR"),
            (["--tls", str(other)], "cannot connect"),
            (["--tls", str(nocert)], "client.pem not found"),
        ):
            capsys.readouterr()
            out = tmp_path / f"refused{len(extra)}{needle[:4]}"
            rc = main([*base, "-o", str(out), *extra])
            err = capsys.readouterr().err.strip().splitlines()
            assert rc == 2 and len(err) == 1 and needle in err[0] and "Traceback" not in err[0], err
            assert not out.exists()  # nothing ran
        # the scheduler itself refuses a client with the CA but no certificate of its own
        from distributed.security import Security

        with pytest.raises(BatchSetupError, match="cannot connect"):
            _probe_scheduler(
                address, Security(tls_ca_file=str(certs / "ca.pem"), require_encryption=True), 5.0
            )
    finally:
        _stop(worker, sched)


def test_local_cluster_listens_on_loopback_only():
    with dask_client(None, 1) as client:
        pids = {os.getpid(), *client.run(os.getpid).values()}
        for pid in list(pids):
            pids |= {c.pid for c in psutil.Process(pid).children(recursive=True)}
        listening = [
            c.laddr
            for pid in pids
            for c in psutil.Process(pid).net_connections(kind="inet")
            if c.status == psutil.CONN_LISTEN
        ]
    assert len(listening) >= 3  # scheduler, nanny, worker (and the scheduler's HTTP routes)
    assert {a.ip for a in listening} == {"127.0.0.1"}, listening
