"""Report: the generator's structural modes with 1 and 2 BLAS threads (docs/generator.md).

Builds the stick model and its modes of an aircraft spec (no panels, no DLM) in two child
processes, one with ``OMP_NUM_THREADS=OPENBLAS_NUM_THREADS=1`` and one with 2, and prints the
largest relative difference of the elastic frequencies and of the mode shapes (scaled to a
largest translation of 1 ft), and the modes whose sign differs.

    PYTHONPATH=$PWD python scripts/generator_modes_threads.py [aircraft/flex737/spec.toml]
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def modes_to(spec_path: str, out: str) -> None:
    from aeroelastic_jsbsim.aircraft.generator.geometry import build_geometry
    from aeroelastic_jsbsim.aircraft.generator.jsbsim_data import read_jsbsim_aircraft
    from aeroelastic_jsbsim.aircraft.generator.modes import build_modes
    from aeroelastic_jsbsim.aircraft.generator.spec import load_spec
    from aeroelastic_jsbsim.aircraft.generator.structure import build_structure

    spec = load_spec(spec_path)
    jsb = read_jsbsim_aircraft(spec)
    st, _ = build_structure(spec, jsb, build_geometry(spec, jsb))
    ms = build_modes(st, jsb.cg_ft, spec.max_frequency_hz, spec.min_elastic_modes, spec.modal_damping_ratio)
    np.savez(out, f=ms.frequency_hz, phi=ms.phi)


def main(argv: list[str]) -> int:
    if argv and argv[0] == "--child":
        modes_to(argv[1], argv[2])
        return 0
    spec = argv[0] if argv else "aircraft/flex737/spec.toml"
    res = {}
    with tempfile.TemporaryDirectory() as d:
        for n in (1, 2):
            env = dict(
                os.environ, OMP_NUM_THREADS=str(n), OPENBLAS_NUM_THREADS=str(n), MKL_NUM_THREADS=str(n)
            )
            out = str(Path(d) / f"m{n}.npz")
            subprocess.run([sys.executable, __file__, "--child", spec, out], check=True, env=env)
            with np.load(out) as z:
                res[n] = (z["f"], z["phi"])
    f1, p1 = res[1]
    f2, p2 = res[2]
    df = np.max(np.abs(f2 / f1 - 1))
    scale = np.max(np.abs(p1), axis=0)
    dphi = np.max(np.abs(p2 - p1), axis=0) / scale
    flips = np.flatnonzero(np.max(np.abs(p2 + p1), axis=0) < np.max(np.abs(p2 - p1), axis=0))
    print(f"{spec}: {f1.size} elastic modes; max |f2/f1 - 1| = {df:.2e}; max shape change {dphi.max():.2e}")
    print(f"  modes whose sign differs between 1 and 2 threads: {flips.tolist()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
