"""Packaging beyond what pyproject.toml can say: the example aircraft as package data.

The repository keeps its example aircraft at the top level (``aircraft/flex737``, ...); the
wheel ships them as the data package ``aeroelastic_jsbsim.data.aircraft`` (each aircraft folder
a sub-package of data files), so that an installed package finds them by name
(``aeroelastic-jsbsim maneuver flex737``; ``aircraft.config.resolve_aircraft_dir``). Everything
else is in pyproject.toml.
"""

from pathlib import Path

from setuptools import find_packages, setup

DATA = "aeroelastic_jsbsim.data.aircraft"
AIRCRAFT = Path(__file__).resolve().parent / "aircraft"
folders = sorted(p for p in AIRCRAFT.rglob("*") if p.is_dir() and p.name != "__pycache__")
data_packages = [DATA] + [".".join((DATA, *p.relative_to(AIRCRAFT).parts)) for p in folders]

setup(
    packages=find_packages(include=["aeroelastic_jsbsim", "aeroelastic_jsbsim.*"]) + data_packages,
    package_dir={DATA: "aircraft"},
    package_data={pkg: ["*.toml", "*.npz", "*.md", "*.json"] for pkg in data_packages},
)
