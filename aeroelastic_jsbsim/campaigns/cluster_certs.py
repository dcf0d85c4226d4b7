"""Certificates for a Dask cluster over TLS: a CA and its scheduler, worker and client pairs.

``aeroelastic-jsbsim cluster-certs DIR`` writes, with the ``cryptography`` package (the one
Dask's own :meth:`distributed.security.Security.temporary` uses; no hand-rolled crypto):

- ``ca.pem``: a self-signed certificate authority (its key is not kept: no further
  certificate can be signed by it, so a stolen folder cannot mint a new member);
- ``scheduler.pem``/``scheduler-key.pem``, ``worker.pem``/``worker-key.pem``,
  ``client.pem``/``client-key.pem``: one key pair per role, each signed by the CA.

Keys are written mode 0600. Dask checks both ends of every connection against ``ca.pem``
(mutual TLS, ``require_encryption``), so only holders of a certificate of this CA can join
or submit work; Dask does not check host names, so one set serves any hosts.
docs/security.md says how to start the scheduler and the workers with them.
"""

from __future__ import annotations

import datetime
import os
from dataclasses import dataclass
from pathlib import Path

from aeroelastic_jsbsim.errors import InputError

ROLES = ("scheduler", "worker", "client")
CA_FILE = "ca.pem"
VALID_DAYS = 365


class ClusterCertError(InputError):
    """A certificate folder that is missing, incomplete or unreadable (names the file)."""


@dataclass(frozen=True)
class CertFiles:
    """The files of one role: its certificate and key, and the CA's certificate."""

    ca: Path
    cert: Path
    key: Path


def role_files(folder: str | os.PathLike, role: str) -> CertFiles:
    """The paths of ``role``'s certificate and key in ``folder``.

    Parameters
    ----------
    folder : path
        A folder written by :func:`make_certificates`.
    role : str
        'scheduler', 'worker' or 'client'.

    Returns
    -------
    CertFiles
        ``ca.pem``, ``ROLE.pem``, ``ROLE-key.pem``.

    Examples
    --------
    >>> role_files("certs", "client").key.as_posix()
    'certs/client-key.pem'
    """
    if role not in ROLES:
        raise ValueError(f"role must be one of {ROLES}, got {role!r}")
    d = Path(folder)
    return CertFiles(d / CA_FILE, d / f"{role}.pem", d / f"{role}-key.pem")


def make_certificates(folder: str | os.PathLike, days: int = VALID_DAYS) -> list[Path]:
    """Write a CA and a signed certificate for each role into ``folder`` (new or empty).

    Parameters
    ----------
    folder : path
        Where to write (created, mode 0700); refused if it already holds certificates.
    days : int
        Validity of every certificate, from now.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    ClusterCertError
        The folder holds certificates already, or is not a folder.
    ImportError
        Without the ``cryptography`` package.

    Examples
    --------
    >>> import tempfile
    >>> files = make_certificates(tempfile.mkdtemp() + "/certs")
    >>> sorted(p.name for p in files)[:3]
    ['ca.pem', 'client-key.pem', 'client.pem']
    """
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    from aeroelastic_jsbsim.outputs import write_text

    d = Path(folder)
    if d.exists() and not d.is_dir():
        raise ClusterCertError(f"cluster-certs {d}: exists and is not a folder")
    if d.is_dir() and any((d / n).exists() for n in [CA_FILE, *(f"{r}.pem" for r in ROLES)]):
        raise ClusterCertError(f"cluster-certs {d}: holds certificates already; give a new folder")
    d.mkdir(parents=True, exist_ok=True, mode=0o700)
    now = datetime.datetime.now(datetime.UTC)
    span = (now - datetime.timedelta(minutes=5), now + datetime.timedelta(days=days))

    def name(cn: str):
        return x509.Name(
            [
                x509.NameAttribute(NameOID.ORGANIZATION_NAME, "aeroelastic-jsbsim cluster"),
                x509.NameAttribute(NameOID.COMMON_NAME, cn),
            ]
        )

    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = name(f"aeroelastic-jsbsim cluster CA {now:%Y-%m-%d %H:%M:%S}")
    ca = (
        x509.CertificateBuilder()
        .subject_name(ca_name)
        .issuer_name(ca_name)
        .public_key(ca_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(span[0])
        .not_valid_after(span[1])
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(
            x509.KeyUsage(False, False, False, False, False, True, True, False, False), critical=True
        )
        .sign(ca_key, hashes.SHA256())
    )
    pem = serialization.Encoding.PEM
    written = [d / CA_FILE]
    write_text(d / CA_FILE, ca.public_bytes(pem).decode(), option="cluster-certs")
    for role in ROLES:
        key = ec.generate_private_key(ec.SECP256R1())
        usage = [ExtendedKeyUsageOID.CLIENT_AUTH] + (
            [] if role == "client" else [ExtendedKeyUsageOID.SERVER_AUTH]
        )
        cert = (
            x509.CertificateBuilder()
            .subject_name(name(f"dask-{role}"))
            .issuer_name(ca_name)
            .public_key(key.public_key())
            .serial_number(x509.random_serial_number())
            .not_valid_before(span[0])
            .not_valid_after(span[1])
            .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
            .add_extension(x509.ExtendedKeyUsage(usage), critical=False)
            .add_extension(x509.SubjectAlternativeName([x509.DNSName(f"dask-{role}")]), critical=False)
            .sign(ca_key, hashes.SHA256())
        )
        files = role_files(d, role)
        key_text = key.private_bytes(
            pem, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
        ).decode()
        write_text(files.key, key_text, option="cluster-certs")
        os.chmod(files.key, 0o600)
        write_text(files.cert, cert.public_bytes(pem).decode(), option="cluster-certs")
        written += [files.cert, files.key]
    return written


def cluster_security(folder: str | os.PathLike, role: str = "client"):
    """Dask's :class:`distributed.Security` for ``role`` from a :func:`make_certificates` folder.

    Parameters
    ----------
    folder : path
        The certificate folder (``--tls``).
    role : str
        'client' (a batch), 'scheduler' or 'worker'.

    Returns
    -------
    distributed.Security
        Mutual TLS with ``require_encryption``: the peer must present a certificate of
        the same CA.

    Raises
    ------
    ClusterCertError
        Naming the file that is missing or unreadable.
    """
    from distributed.security import Security

    files = role_files(folder, role)
    for p in (files.ca, files.cert, files.key):
        if not p.is_file():
            raise ClusterCertError(
                f"--tls {folder}: {p.name} not found (make the folder with: aeroelastic-jsbsim "
                "cluster-certs DIR)"
            )
        try:
            p.read_bytes()
        except OSError as exc:
            raise ClusterCertError(f"--tls {folder}: {p.name}: {exc.strerror}") from None
    kw = {f"tls_{role}_cert": str(files.cert), f"tls_{role}_key": str(files.key)}
    return Security(tls_ca_file=str(files.ca), require_encryption=True, **kw)
