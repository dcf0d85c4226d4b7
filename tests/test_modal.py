"""Model files: round trip, and a clear message for each kind of malformed input."""

from __future__ import annotations

import numpy as np
import pytest

from aeroelastic_jsbsim.model.modal import ModelError, load_model
from aeroelastic_jsbsim.sources.examples import strip_aircraft


@pytest.fixture(scope="module")
def good():
    return strip_aircraft("symmetric")


def _arrays(model):
    return {
        "mass": model.mass,
        "stiffness": model.stiffness,
        "damping": model.damping,
        "k": model.k,
        "gaf": model.gaf,
        "ref_length": np.float64(model.ref_length),
        "mach": np.float64(model.mach),
        "mode_labels": np.array(model.mode_labels),
        "control_gaf": model.control_gaf,
        "control_names": np.array(model.control_names),
        "control_mass": model.control_mass,
        "station_names": np.array(model.station_names),
        "station_modes": model.station_modes,
        "units": np.array("SI"),
    }


def test_round_trip(tmp_path, good):
    path = tmp_path / "m.npz"
    good.save(path)
    back = load_model(path)
    for name in ("mass", "stiffness", "damping", "k", "gaf", "control_gaf", "station_modes"):
        assert np.array_equal(getattr(back, name), getattr(good, name))
    assert back.mode_labels == good.mode_labels
    assert back.real_root_k == good.real_root_k
    assert not list(tmp_path.glob("*.partial"))


def _write(tmp_path, arrays):
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    return path


def _mutate(good, **changes):
    a = _arrays(good)
    for key, value in changes.items():
        if value is None:
            a.pop(key)
        else:
            a[key] = value
    return a


def _sym_bad(m):
    m = m.copy()
    m[0, 1] += 1.0
    return m


def _nan(a):
    a = a.copy()
    a.flat[3] = np.nan
    return a


CASES = {
    "missing gaf": (lambda g: _mutate(g, gaf=None), r"missing required array\(s\) gaf"),
    "missing mach": (lambda g: _mutate(g, mach=None), r"missing required array\(s\) mach"),
    "mass not square": (lambda g: _mutate(g, mass=g.mass[:, :-1]), "'mass' must be a square"),
    "stiffness wrong shape": (
        lambda g: _mutate(g, stiffness=g.stiffness[:-1, :-1]),
        "'stiffness' must have shape",
    ),
    "gaf wrong shape": (lambda g: _mutate(g, gaf=g.gaf[:, :-1]), "'gaf' must have shape"),
    "NaN in stiffness": (lambda g: _mutate(g, stiffness=_nan(g.stiffness)), "'stiffness' has a NaN"),
    "inf in gaf": (
        lambda g: _mutate(g, gaf=np.where(np.arange(g.gaf.size).reshape(g.gaf.shape) == 5, np.inf, g.gaf)),
        "'gaf' has a NaN or infinite",
    ),
    "k not increasing": (lambda g: _mutate(g, k=g.k[::-1]), "'k' is not increasing"),
    "k duplicated": (lambda g: _mutate(g, k=np.r_[g.k[:3], g.k[2:-1]]), "'k' is duplicated"),
    "mass not symmetric": (lambda g: _mutate(g, mass=_sym_bad(g.mass)), "'mass' must be symmetric"),
    "mass not positive definite": (lambda g: _mutate(g, mass=-g.mass), "'mass' must be positive definite"),
    "stiffness not symmetric": (
        lambda g: _mutate(g, stiffness=_sym_bad(g.stiffness)),
        "'stiffness' must be symmetric",
    ),
    "labels duplicated": (
        lambda g: _mutate(g, mode_labels=np.array(["f", "h", "h", *g.mode_labels[3:]])),
        "'mode_labels' has the label 'h' twice",
    ),
    "unknown rigid kind": (
        lambda g: _mutate(g, mode_labels=np.array(["f", "h", "Theta", *g.mode_labels[3:]])),
        "'mode_labels' has 'Theta'",
    ),
    "complex mass": (lambda g: _mutate(g, mass=g.mass + 0j), "'mass' must be real, is complex"),
    "complex stiffness": (lambda g: _mutate(g, stiffness=g.stiffness * (1 + 1j)), "'stiffness' must be real"),
    "complex station modes": (
        lambda g: _mutate(g, station_modes=g.station_modes + 1j),
        "'station_modes' must be real",
    ),
    "control names mismatch": (
        lambda g: _mutate(g, control_names=np.array(["a", "b"])),
        "'control_gaf' must have shape",
    ),
    "bad units": (lambda g: _mutate(g, units=np.array("imperial")), "'units' must be one of"),
    "negative ref_length": (
        lambda g: _mutate(g, ref_length=np.float64(-1.0)),
        "'ref_length' must be positive",
    ),
    "unknown array": (lambda g: {**_arrays(g), "foo": np.zeros(2)}, r"unknown array\(s\) foo"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_malformed_model_gives_clear_error(tmp_path, good, case):
    make, pattern = CASES[case]
    path = _write(tmp_path, make(good))
    with pytest.raises(ModelError, match=pattern) as info:
        load_model(path)
    assert str(path) in str(info.value)  # the message names the file


def test_not_a_file(tmp_path):
    with pytest.raises(ModelError, match="no such model file"):
        load_model(tmp_path / "nothere.npz")
    p = tmp_path / "junk.npz"
    p.write_text("not a zip")
    with pytest.raises(ModelError, match="not a model file"):
        load_model(p)


@pytest.mark.parametrize("content", ["csv", "png", "pickled_npz"])
def test_a_file_that_is_not_a_model_is_named_and_never_loaded_unsafely(tmp_path, content):
    import numpy as np

    p = tmp_path / "m.npz"
    if content == "csv":
        p.write_text("time_s,x\n0,1\n")
    elif content == "png":
        p.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(64))
    else:
        np.savez(p, mass=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ModelError) as info:
        load_model(p)
    msg = str(info.value)
    assert str(p) in msg and "not a model file" in msg and "allow_pickle" not in msg and "unsafe" not in msg
