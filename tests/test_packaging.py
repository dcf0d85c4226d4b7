"""The wheel works anywhere: the example aircraft ship as package data and are found by name.

Truth: the repository's own files (every file of ``aircraft/`` a run reads is matched by the
package data setup.py declares) and the loader's behaviour on folders made here. The wheel
itself is built and run from a fresh venv by ``.ci/run`` (the main job by name, outside the
checkout, compared byte for byte with the checkout's).
"""

from __future__ import annotations

import ast
import fnmatch
import tomllib
from pathlib import Path

import pytest

import aeroelastic_jsbsim
from aeroelastic_jsbsim.aircraft.config import (
    AircraftConfigError,
    builtin_aircraft,
    load_aircraft_dir,
    resolve_aircraft_dir,
)

REPO = Path(__file__).resolve().parents[1]


def test_builtin_aircraft_are_the_repositorys_folders():
    on_disk = sorted(d.name for d in (REPO / "aircraft").iterdir() if (d / f"{d.name}.toml").is_file())
    assert list(builtin_aircraft()) == on_disk and "flex737" in on_disk
    for name in on_disk:
        assert resolve_aircraft_dir(name).resolve() == (REPO / "aircraft" / name).resolve()
        assert load_aircraft_dir(name).folder == (REPO / "aircraft" / name).resolve()


def test_a_folder_in_the_working_directory_wins_over_a_builtin_name(tmp_path, monkeypatch):
    mine = tmp_path / "flex737"
    mine.mkdir()
    monkeypatch.chdir(tmp_path)
    assert resolve_aircraft_dir("flex737") == Path("flex737")
    with pytest.raises(AircraftConfigError, match="exactly one .toml"):
        load_aircraft_dir("flex737")  # the empty local folder, not the built-in one


def test_an_unknown_name_lists_the_builtin_aircraft(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(AircraftConfigError, match=r"does not exist \(built-in aircraft: flex737, flex747\)"):
        load_aircraft_dir("flex999")


def _setup_package_data() -> list[str]:
    """The package-data globs of setup.py (read, not run)."""
    tree = ast.parse((REPO / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "package_data":
            return [ast.literal_eval(e) for e in node.value.value.elts]  # the dict comprehension's list
    raise AssertionError("setup.py has no package_data")


def test_every_file_a_run_reads_is_package_data():
    globs = _setup_package_data()
    aircraft = REPO / "aircraft"
    needed = []
    for name in builtin_aircraft():
        cfg = load_aircraft_dir(name)
        needed += [p for _, p in cfg.models] + sorted(cfg.folder.glob("*.toml"))
        needed += sorted((cfg.folder / "cases").glob("*.json"))
    assert len(needed) >= 12
    missing = [p.relative_to(aircraft) for p in needed if not any(fnmatch.fnmatch(p.name, g) for g in globs)]
    assert not missing, f"not shipped in the wheel: {missing}"


def test_the_version_is_written_once():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert "version" not in project["project"] and project["project"]["dynamic"] == ["version"]
    attr = project["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "aeroelastic_jsbsim.__version__"
    assert aeroelastic_jsbsim.__version__.count(".") == 2
