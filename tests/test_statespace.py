"""The ROM as a state-space object: input groups, static-input model, files, exports, Mach blend."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.signal

from aeroelastic_jsbsim.cli import main
from aeroelastic_jsbsim.method.aero import Aerodynamics
from aeroelastic_jsbsim.method.body_axes import BodyAxisSystem
from aeroelastic_jsbsim.method.increments import dynamic_increments
from aeroelastic_jsbsim.method.ptransform import build_rom
from aeroelastic_jsbsim.method.statespace import ReducedOrderModel, RomFileError, interpolate, load_rom
from aeroelastic_jsbsim.model.modal import load_model
from aeroelastic_jsbsim.sources.examples import strip_aircraft, typical_section

REPO = Path(__file__).resolve().parents[1]
FLEX = REPO / "aircraft" / "flex737"
RHO_20KFT = 0.0012673  # slug/ft^3
A_20KFT = 1036.9  # speed of sound, ft/s


@pytest.fixture(scope="module")
def flex_rom():
    return build_rom(load_model(FLEX / "flex737_M060.npz"), RHO_20KFT, 622.0, axes="body")


def _columns(rom, control):
    """The test's own knowledge of the p-transform input layout: <c>, <c>_rate, <c>_accel."""
    names = list(rom.input_names)
    return [names.index(n) if n in names else None for n in (control, f"{control}_rate", f"{control}_accel")]


def _full_response(rom, control, omegas):
    """C (sI - A)^-1 (B0 + s B1 + s^2 B2) + D0 + s D1 + s^2 D2, from the matrices directly."""
    cols = _columns(rom, control)
    out = []
    for w in omegas:
        s = 1j * w
        b = sum(s**k * rom.B[:, j] for k, j in enumerate(cols) if j is not None)
        d = sum(s**k * rom.D[:, j] for k, j in enumerate(cols) if j is not None)
        out.append(rom.C @ np.linalg.solve(s * np.eye(rom.n_states) - rom.A, b) + d)
    return np.array(out)


def _static_response(st, control, omegas):
    j = st.input_names.index(control)
    out = []
    for w in omegas:
        s = 1j * w
        h = st.C @ np.linalg.solve(s * np.eye(st.n_states) - st.A, st.B[:, j]) + st.D[:, j]
        out.append(h + s * st.D_rate[:, j] + s**2 * st.D_accel[:, j])
    return np.array(out)


def _rel(got, ref):
    """Largest error per output, relative to that output's largest response magnitude."""
    scale = np.abs(ref).max(axis=0)
    keep = scale > 1e-12 * scale.max()
    return float((np.abs(got - ref).max(axis=0)[keep] / scale[keep]).max())


# ------------------------------------------------------------------------- input groups
def test_input_groups_are_explicit_so_a_control_named_x_rate_works():
    """Renaming the strip aircraft's elevator 'x_rate' changes names only: same matrices,
    same static/dynamic split, same increments, same frequency response."""
    model = strip_aircraft("symmetric")
    odd = dataclasses.replace(model, control_names=("x_rate",))
    ref = build_rom(model, 1.225, 60.0, axes="body")
    rom = build_rom(odd, 1.225, 60.0, axes="body")
    assert rom.input_names == ("x_rate", "x_rate_rate", "x_rate_accel", "gust_vertical", "gust_vertical_rate")
    assert np.array_equal(rom.A, ref.A) and np.array_equal(rom.B, ref.B) and np.array_equal(rom.D, ref.D)
    assert rom.static_inputs.tolist() == [0, 3] and rom.dynamic_inputs.tolist() == [1, 2, 4]
    g = rom.input_derivatives()
    assert [(x.name, x.kind, x.col, x.col_rate, x.col_accel) for x in g] == [
        ("x_rate", "control", 0, 1, 2),
        ("gust_vertical", "gust", 3, 4, None),
    ]
    inc, inc_ref = dynamic_increments(rom), dynamic_increments(ref)
    assert inc.s_idx.tolist() == inc_ref.s_idx.tolist() == [0, 3]
    assert inc.input_groups == g
    assert np.array_equal(inc.dGB, inc_ref.dGB) and np.array_equal(inc.B_QS, inc_ref.B_QS)
    w = np.linspace(1.0, 100.0, 7)
    assert np.array_equal(rom.frequency_response("x_rate", w), ref.frequency_response("elevator", w))
    st = rom.to_static_inputs()
    assert st.input_names == ("x_rate", "gust_vertical")
    assert np.array_equal(st.B, ref.to_static_inputs().B)
    with pytest.raises(ValueError, match="'x_rate_rate' is derivative 1 of 'x_rate'"):
        rom.frequency_response("x_rate_rate", w)


def test_groups_are_validated():
    rom = build_rom(typical_section(flap=True), 1.225, 30.0)
    with pytest.raises(ValueError, match="input_base of 'flap_rate' points at 'flap_accel'"):
        dataclasses.replace(rom, input_base=np.array([0, 2, 0, 3, 3]))
    with pytest.raises(ValueError, match="input_order gives one static input two columns"):
        dataclasses.replace(rom, input_order=np.array([0, 1, 1, 0, 1]))
    # 6 states: 4 aeroelastic, 2 static-correction filters (flap, gust)
    with pytest.raises(ValueError, match=r"B has shape \(6, 4\), expected \(6, 5\)"):
        dataclasses.replace(rom, B=rom.B[:, :4])


# ------------------------------------------------------------------- static-input model
def test_static_input_model_response_equals_full_model_with_rates(flex_rom):
    """flex737 (Mach 0.6, 20000 ft, 622 ft/s, body axes), every control and gust, every
    output, 0.1-150 rad/s: the static-input model equals the full ROM driven by (u, s u,
    s^2 u) to 1e-10, each computed here from the matrices."""
    st = flex_rom.to_static_inputs()
    assert st.input_names == ("elevator", "aileron", "rudder", "gust_vertical", "gust_lateral")
    assert np.array_equal(st.A, flex_rom.A) and np.array_equal(st.roots, flex_rom.roots)
    w = np.geomspace(0.1, 150.0, 60)
    worst = 0.0
    for c in st.input_names:
        ref = _full_response(flex_rom, c, w)
        worst = max(worst, _rel(_static_response(st, c, w), ref))
        assert _rel(st.frequency_response(c, w), ref) < 1e-10
        assert _rel(flex_rom.frequency_response(c, w), ref) < 1e-13
    print(f"\nstatic-input model against the full ROM with rates: max relative error {worst:.2e}")
    assert worst < 1e-10
    # the p-transform B_hat follows the change of variables: T_hat B_hat = B
    n0 = st.T_hat.shape[0]  # the aeroelastic states; the static-correction filters follow
    err = np.abs(st.T_hat @ st.B_hat - st.B[:n0]).max() / np.abs(st.B).max()
    assert err < 1e-10
    # the outputs do need the input derivatives: station accelerations take the surfaces'
    # inertia (D_accel: a tenth of D at 10 Hz), so a plain export refuses to drop them
    acc = [i for i, n in enumerate(st.output_names) if "_acc_" in n]
    assert np.abs((2 * np.pi * 10.0) ** 2 * st.D_accel[acc]).max() > 1e-2 * np.abs(st.D[acc]).max()
    with pytest.raises(ValueError, match="take the inputs' derivatives"):
        st.to_scipy()


def test_lsim_of_static_input_model_from_surface_positions(flex_rom):
    """Time domain: scipy.signal.lsim of the static-input model, driven by the elevator
    position alone (plus D_rate u_dot + D_accel u_ddot, known analytically), converges to
    lsim of the full ROM driven by position, rate and acceleration at lsim's second order in
    dt (its linear interpolation of the inputs differs); lsim of the full A, B with the
    positions alone and the rates left at zero is far off."""
    st = flex_rom.to_static_inputs()
    j = st.input_names.index("elevator")
    cols = _columns(flex_rom, "elevator")
    errs = []
    for dt in (1e-3, 5e-4):
        t = np.arange(0.0, 1.5, dt)
        t0, sig, amp = 0.2, 0.02, 0.01
        x = (t - t0) / sig
        u = amp * np.exp(-(x**2))
        ud = u * (-2 * x / sig)
        udd = u * (4 * x**2 - 2) / sig**2
        U = np.zeros((t.size, flex_rom.n_inputs))
        U[:, cols[0]], U[:, cols[1]], U[:, cols[2]] = u, ud, udd
        _, y_full, _ = scipy.signal.lsim(flex_rom.to_scipy(), U, t)
        Us = np.zeros((t.size, st.n_inputs))
        Us[:, j] = u
        _, y_st, _ = scipy.signal.lsim(st.to_scipy(drop_derivative_feedthrough=True), Us, t)
        y_st = y_st + np.outer(ud, st.D_rate[:, j]) + np.outer(udd, st.D_accel[:, j])
        errs.append(_rel(y_st, y_full))
    U_naive = np.zeros_like(U)
    U_naive[:, cols[0]] = u
    _, y_naive, _ = scipy.signal.lsim(flex_rom.to_scipy(), U_naive, t)
    naive = _rel(y_naive, y_full)
    print(
        f"\nlsim static-input model: {errs[0]:.2e} (dt 1 ms), {errs[1]:.2e} (0.5 ms); "
        f"positions only into the full model: {naive:.2e}"
    )
    assert errs[1] < 3e-4 and 3.5 < errs[0] / errs[1] < 4.5
    assert naive > 1e-2


# ------------------------------------------------------------------------ files, exports
def _assert_same(a: ReducedOrderModel, b: ReducedOrderModel):
    for f in dataclasses.fields(ReducedOrderModel):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if x is None or y is None:
            assert x is None and y is None, f.name
        elif isinstance(x, np.ndarray):
            assert x.dtype.kind == np.asarray(y).dtype.kind and np.array_equal(x, y), f.name
        else:
            assert x == y and type(x) is type(y), f.name


@pytest.mark.parametrize("suffix", [".npz", ".mat"])
def test_save_load_round_trips_every_field(flex_rom, tmp_path, suffix):
    """Full ROM, static-input model, a blended one (p-transform fields None) and one without
    inputs: every field back bit for bit, dtype kind kept; the reloaded full ROM feeds
    dynamic_increments as the original does."""
    st = flex_rom.to_static_inputs()
    other = build_rom(typical_section(flap=True), 1.225, 30.0)
    blend = interpolate(other, other, 0.5)
    no_inputs = build_rom(typical_section(gust=False), 1.225, 30.0)
    for k, rom in enumerate((flex_rom, st, other, blend, no_inputs)):
        path = rom.save(tmp_path / f"rom{k}{suffix}")
        _assert_same(rom, load_rom(path))
        assert not list(tmp_path.glob("*.partial"))
    back = load_rom(tmp_path / f"rom0{suffix}")
    a, b = dynamic_increments(flex_rom), dynamic_increments(back)
    assert np.array_equal(a.dGA, b.dGA) and np.array_equal(a.dGB, b.dGB)


def test_mat_file_reads_in_plain_scipy(flex_rom, tmp_path):
    path = flex_rom.save(tmp_path / "rom.mat")
    m = scipy.io.loadmat(path)
    assert np.array_equal(m["A"], flex_rom.A) and np.array_equal(m["D"], flex_rom.D)
    assert [str(c[0]) for c in m["input_names"].ravel()] == list(flex_rom.input_names)
    assert [str(c[0]) for c in m["state_names"].ravel()] == list(flex_rom.state_names)
    assert m["input_base"].ravel().tolist() == flex_rom.input_base.tolist()


def test_bad_rom_files_name_the_file_and_the_array(flex_rom, tmp_path):
    with pytest.raises(RomFileError, match="nope.npz does not exist"):
        load_rom(tmp_path / "nope.npz")
    junk = tmp_path / "junk.mat"
    junk.write_text("not a mat file")
    with pytest.raises(RomFileError, match="junk.mat: not a readable .mat ROM file"):
        load_rom(junk)
    path = flex_rom.save(tmp_path / "good.npz")
    with np.load(path) as z:
        data = {k: z[k] for k in z.files}
    np.savez(tmp_path / "noB.npz", **{k: v for k, v in data.items() if k != "B"})
    with pytest.raises(RomFileError, match="noB.npz: no array 'B'"):
        load_rom(tmp_path / "noB.npz")
    np.savez(tmp_path / "badC.npz", **{**data, "C": data["C"][:, :3]})
    with pytest.raises(RomFileError, match=r"badC.npz: C has shape \(41, 3\)"):
        load_rom(tmp_path / "badC.npz")
    with pytest.raises(ValueError, match="ends in .npz or .mat"):
        flex_rom.save(tmp_path / "rom.txt")
    # a file of the former format (matrices, names, p-transform; no groups, no state split)
    keep = (
        "A",
        "B",
        "C",
        "D",
        "state_names",
        "input_names",
        "output_names",
        "axes",
        "density",
        "velocity",
        "mach",
        "units",
        "roots",
        "block_sizes",
        "T_hat",
        "A_hat",
        "B_hat",
    )
    np.savez(tmp_path / "old.npz", **{k: data[k] for k in keep})
    with pytest.raises(RomFileError, match="old.npz: no array 'input_order'.*older version"):
        load_rom(tmp_path / "old.npz")
    # a file from before the static correction (no filter_states) is refused too, not patched
    np.savez(tmp_path / "pre.npz", **{k: v for k, v in data.items() if k != "filter_states"})
    with pytest.raises(RomFileError, match="pre.npz: no array 'filter_states'.*older version"):
        load_rom(tmp_path / "pre.npz")


def test_scipy_export_matches_the_response(flex_rom):
    """The exported scipy system gives the full ROM's response (aileron with its rate and
    acceleration columns) to 1e-10; so does python-control's, which keeps the names."""
    w = np.array([0.5, 5.0, 60.0])
    ref = _full_response(flex_rom, "aileron", w)
    cols = [j for j in _columns(flex_rom, "aileron") if j is not None]
    sys = flex_rom.to_scipy()
    assert isinstance(sys, scipy.signal.StateSpace)
    h = [
        (sys.C @ np.linalg.solve(1j * wi * np.eye(sys.A.shape[0]) - sys.A, sys.B) + sys.D)[:, cols]
        @ (1j * wi) ** np.arange(3)
        for wi in w
    ]
    assert _rel(np.array(h), ref) < 1e-10


def test_control_export_keeps_names_and_response(flex_rom):
    control = pytest.importorskip("control", reason="python-control (extra 'control') is not installed")
    w = np.array([0.5, 5.0, 60.0])
    ref = _full_response(flex_rom, "aileron", w)
    cols = [j for j in _columns(flex_rom, "aileron") if j is not None]
    cs = flex_rom.to_control()
    assert isinstance(cs, control.StateSpace)
    assert list(cs.state_labels) == list(flex_rom.state_names)
    assert list(cs.input_labels) == list(flex_rom.input_names)
    assert list(cs.output_labels) == list(flex_rom.output_names)
    h = [np.asarray(cs(1j * wi))[:, cols] @ (1j * wi) ** np.arange(3) for wi in w]
    assert _rel(np.array(h), ref) < 1e-10


# ------------------------------------------------------------------------------ CLI
def test_cli_rom_mat_eigenvalues_equal_json_roots(tmp_path, monkeypatch, capsys):
    """The issue's command, run where ``aircraft/flex737`` resolves: loadmat reads A, B, C,
    D and the names; eig(A) equals the roots of ``rom --json`` to 1e-10 relative."""
    (tmp_path / "aircraft").symlink_to(REPO / "aircraft")
    monkeypatch.chdir(tmp_path)
    cmd = "rom aircraft/flex737/flex737_M060.npz --density 0.0012673 --velocity 622 --axes body"
    assert main([*cmd.split(), "-o", "rom.mat"]) == 0
    capsys.readouterr()
    assert main([*cmd.split(), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    m = scipy.io.loadmat("rom.mat")
    for name in ("A", "B", "C", "D"):
        assert name in m
    names = {k: [str(c[0]) for c in m[k].ravel()] for k in ("state_names", "input_names", "output_names")}
    assert names["state_names"] == out["states"] and names["input_names"] == out["inputs"]
    assert names["output_names"] == out["outputs"]
    assert m["B"].shape == (len(out["states"]), len(out["inputs"]))
    roots = np.array([complex(*r["eigenvalue"]) for r in out["roots"]])
    filters = [out["states"].index(s) for s in out["filter_states"]]  # the static correction's
    poles = np.diag(m["A"])[filters]  # filter poles -w_f, not roots (docs/method.md §10)
    roots = np.concatenate([roots, roots[roots.imag > 0].conj(), poles])
    eig = np.linalg.eigvals(m["A"])
    assert eig.size == roots.size == len(out["states"])
    scale = np.abs(eig).max()
    err_e = max(np.min(np.abs(roots - e)) / max(abs(e), 1e-6 * scale) for e in eig)
    err_r = max(np.min(np.abs(eig - r)) / max(abs(r), 1e-6 * scale) for r in roots)
    print(f"\neig(A) of rom.mat against rom --json roots: {max(err_e, err_r):.2e} relative")
    assert max(err_e, err_r) < 1e-10


def test_cli_rom_output_extension(tmp_path, capsys):
    model = str(FLEX / "flex737_M060.npz")
    args = ["rom", model, "--density", "0.0012673", "--velocity", "622", "--axes", "body"]
    assert main([*args, "-o", str(tmp_path / "rom.txt")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "rom.txt" in err and ".npz or .mat" in err
    assert not (tmp_path / "rom.txt").exists()
    assert main([*args, "-o", str(tmp_path / "rom.npz")]) == 0
    rom = load_rom(tmp_path / "rom.npz")
    # 48 aeroelastic states and the static correction's 5 filter states
    assert rom.axes == "body" and rom.rigid_states.size == 8 and dynamic_increments(rom).dGA.shape == (53, 53)


# ----------------------------------------------------------------- Mach interpolation
def test_mach_interpolated_rom_is_consistent():
    """rom_at at Mach 0.65 (flex737, 20000 ft): every matrix the blend carries agrees with
    its A to 1e-12 (roots = eig(A); station-acceleration rows C = Phi (S A + K), D = Phi S B
    with the structure's S, K; displacement rows select states); the p-transform fields it
    cannot have are None. The former construction (replace(r0, A=...)) kept r0's T_hat,
    A_hat: ||T A_hat T^-1 - A|| / ||A|| was 3.5e-3."""
    from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir, rom_at

    mach, velocity = 0.65, 0.65 * A_20KFT
    rom, _, note = rom_at(load_aircraft_dir(FLEX), mach, RHO_20KFT, velocity)
    assert "interpolated" in note
    assert abs(rom.mach - mach) < 1e-12
    for name in ("T_hat", "A_hat", "B_hat", "fit_omegas", "block_sizes", "offdiagonal_coupling"):
        assert getattr(rom, name) is None, name
    eig = np.linalg.eigvals(rom.A)
    full = np.concatenate([rom.roots, rom.roots[rom.roots.imag > 0].conj()])
    assert full.size == rom.n_states and np.all(rom.roots.imag >= 0)
    root_err = max(np.min(np.abs(full - e)) for e in eig) / np.abs(eig).max()
    # output rows from A, B by the structure's acceleration map (same in both Mach models)
    m6, m7 = load_model(FLEX / "flex737_M060.npz"), load_model(FLEX / "flex737_M070.npz")
    assert np.array_equal(m6.station_modes, m7.station_modes)
    S, K = BodyAxisSystem(m6, Aerodynamics(m6), RHO_20KFT, velocity).acceleration_map()
    phi = m6.station_modes.reshape(-1, m6.n_modes)
    acc = [i for i, n in enumerate(rom.output_names) if "_acc_" in n]
    disp = [i for i, n in enumerate(rom.output_names) if "_acc_" not in n]
    n0 = rom.n_states - rom.filter_states.size  # the static correction's filters are the last states
    assert not rom.C[acc][:, n0:].any() and not rom.A[:n0, n0:].any()
    c_err = np.abs(rom.C[acc][:, :n0] - phi @ (S @ rom.A[:n0, :n0] + K)).max() / np.abs(rom.C[acc]).max()
    d_err = np.abs(rom.D[acc] - phi @ S @ rom.B[:n0]).max() / np.abs(rom.D[acc]).max()
    sel = [rom.state_names.index(rom.output_names[i]) for i in disp]
    assert np.array_equal(rom.C[disp][:, :n0], np.eye(rom.n_states)[sel][:, :n0]) and not rom.D[disp].any()
    print(f"\nMach 0.65 blend: roots {root_err:.1e}, C rows {c_err:.1e}, D rows {d_err:.1e}")
    assert max(root_err, c_err, d_err) < 1e-12
    # the old construction, for contrast
    r0 = build_rom(m6, RHO_20KFT, velocity, axes="body")
    old = dataclasses.replace(r0, A=rom.A, B=rom.B, C=rom.C, D=rom.D)
    a0 = old.A[:n0, :n0]  # T_hat, A_hat cover the aeroelastic states, not the static-correction filters
    stale = np.linalg.norm(old.T_hat @ old.A_hat @ np.linalg.inv(old.T_hat) - a0) / np.linalg.norm(a0)
    print(f"old construction: ||T A_hat T^-1 - A|| / ||A|| = {stale:.2e}")
    assert stale > 1e-4
    # the blend's end points are the models themselves
    r1 = build_rom(m7, RHO_20KFT, velocity, axes="body")
    assert np.array_equal(interpolate(r0, r1, 0.0).A, r0.A)
    assert np.array_equal(interpolate(r0, r1, 1.0).B, r1.B)
    with pytest.raises(ValueError, match="different velocity"):
        interpolate(r0, build_rom(m7, RHO_20KFT, velocity + 10.0, axes="body"), 0.5)


def test_input_derivatives_of_many_interleaved_inputs():
    """The groups of a force-path ROM (3 controls with rates and accelerations, then 26 force
    inputs with rates) by their definition: per static input j, the columns whose base is j,
    keyed by derivative order; and each rate/acceleration column carries its input's name."""
    from pathlib import Path

    from aeroelastic_jsbsim.gusts.response import force_input_model
    from aeroelastic_jsbsim.model.modal import load_model

    path = Path(__file__).resolve().parent.parent / "aircraft" / "flex737" / "flex737_M060.npz"
    model = force_input_model(load_model(path))
    rom = build_rom(model, 1.267e-3, 622.0, axes="body", static_correction=False)
    want = []
    for j in np.flatnonzero(rom.input_order == 0):
        cols = {int(o): k for k, o in enumerate(rom.input_order) if rom.input_base[k] == j}
        want.append((rom.input_names[j], rom.input_kinds[j], int(j), cols.get(1), cols.get(2)))
    groups = rom.input_derivatives()
    assert [(g.name, g.kind, g.col, g.col_rate, g.col_accel) for g in groups] == want
    assert len(groups) == 3 + model.n_modes
    for g in groups:
        assert g.col_rate is not None and rom.input_names[g.col_rate] == g.name + "_rate"
        if g.col_accel is not None:
            assert rom.input_names[g.col_accel] == g.name + "_accel"
