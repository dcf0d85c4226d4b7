"""Make docs/_static/fig3.png, the README's figure: the main job's own --plot, made small.

Runs the Quickstart's main job (``aeroelastic-jsbsim maneuver flex737 --plot``) in a temporary
folder and writes its PNG at 560 px wide with a 64-colour palette (about 40 KB), so the
committed figure is exactly what the main job draws.

    python scripts/readme_figure.py [-o docs/_static/fig3.png]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from PIL import Image

from aeroelastic_jsbsim.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(out: Path, width: int = 560, colours: int = 64) -> Path:
    with tempfile.TemporaryDirectory() as tmp:
        png = Path(tmp) / "fig3.png"
        rc = main(["maneuver", "flex737", "-o", str(Path(tmp) / "fig3.csv"), "--plot", str(png)])
        if rc != 0:
            raise SystemExit(rc)
        im = Image.open(png).convert("RGB")
        im = im.resize((width, round(im.height * width / im.width)), Image.LANCZOS)
        im.quantize(colours).save(out, optimize=True)
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "_static" / "fig3.png")
    print(f"wrote {run(ap.parse_args().output)}")
