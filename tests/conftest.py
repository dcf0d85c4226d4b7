"""Shared fixtures: the bah_plane Nastran case (tests/data/bah_plane, from pyNastran, BSD-3)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"
BAH = DATA / "bah_plane"
BAH_VELOCITIES = np.linspace(30.0, 450.0, 30)  # FLFACT 6: 30. THRU 450. 30


def skip_if_built_before_the_conditioned_solve(folder: Path) -> None:
    """Skip a committed-structure comparison while the aircraft's committed model files predate
    the well-conditioned structural solve (docs/generator.md): those were written uncompressed
    by the old solve, whose modes differ from today's; regenerate them with
    ``aeroelastic-jsbsim build-aircraft <folder>/spec.toml -o <folder>``."""
    import zipfile

    f = sorted(folder.glob("*.npz"))[0]
    with zipfile.ZipFile(f) as z:
        if all(i.compress_type == zipfile.ZIP_STORED for i in z.infolist()):
            pytest.skip(
                f"{folder.name}'s committed model files predate the conditioned solve: regenerate them"
            )


@pytest.fixture(scope="session")
def bah_model():
    from aeroelastic_jsbsim.sources.nastran import import_nastran

    return import_nastran(
        BAH / "bah_plane_qhh.bdf", BAH / "bah_plane_qhh.op4", 0.2, f06_path=BAH / "bah_plane_qhh.f06"
    )


@pytest.fixture(scope="session")
def bah_nastran_table():
    """Nastran's FLUTTER SUMMARY at Mach 0.2: {(point, velocity): (frequency_hz, damping_g)}."""
    out = {}
    with open(BAH / "flutter_summary_f06.csv") as fh:
        for row in csv.DictReader(fh):
            if float(row["mach"]) == 0.2:
                out[(int(row["point"]), float(row["velocity"]))] = (
                    float(row["frequency"]),
                    float(row["damping"]),
                )
    return out


@pytest.fixture(scope="session")
def flex737_coarse(tmp_path_factory):
    """flex737 built from its spec with the coarse panels (Mach 0.6; a few seconds): the
    generator's BuildResult and the model file's ModalModel."""
    from aeroelastic_jsbsim.aircraft.generator import build_aircraft, load_spec
    from aeroelastic_jsbsim.model.modal import load_model

    spec = load_spec(Path(__file__).resolve().parents[1] / "aircraft" / "flex737" / "spec.toml")
    out = tmp_path_factory.mktemp("flex737_coarse")
    res = build_aircraft(spec, out, coarse=True)
    return res, load_model(out / res.files[0][1])
