#!/usr/bin/env python
"""Rebuild aircraft/flex737 from its spec: a thin wrapper of ``aeroelastic-jsbsim build-aircraft``.

    python scripts/build_flex737.py            # full: aircraft/flex737 (a few minutes on 2 cores)
    python scripts/build_flex737.py --coarse --out /tmp/flex737c   # seconds, for tests

The generator lives in :mod:`aeroelastic_jsbsim.aircraft.generator`; the spec is
``aircraft/flex737/spec.toml`` (keys in docs/generator.md).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from aeroelastic_jsbsim.cli import main as cli_main

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--coarse", action="store_true", help="coarse panels, Mach 0.6 only")
    ap.add_argument("--out", type=Path, default=REPO / "aircraft" / "flex737", help="output folder")
    args = ap.parse_args(argv)
    extra = ["--coarse"] if args.coarse else []
    spec = REPO / "aircraft" / "flex737" / "spec.toml"
    return cli_main(["build-aircraft", str(spec), "-o", str(args.out), *extra])


if __name__ == "__main__":
    sys.exit(main())
