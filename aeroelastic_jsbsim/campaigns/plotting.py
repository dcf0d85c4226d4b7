"""Plots (matplotlib, the optional extra 'plot'): nothing else in the package imports matplotlib."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from aeroelastic_jsbsim.campaigns.maneuvers import ManeuverResult


def plot_comparison(flex: ManeuverResult, rigid: ManeuverResult, path: str | os.PathLike) -> Path:
    """PNG of a rigid against a flexible manoeuvre.

    Panels: pitch rate, the load factor of each ``[outputs] load_factor_stations`` station,
    the vertical acceleration of each ``acceleration_stations`` station (JSBSim body z down),
    and the leading elastic coordinates of the flexible run (at most four).

    Parameters
    ----------
    flex, rigid : ManeuverResult
        The two runs of the same case (same columns).
    path : path
        The PNG to write.

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = flex.columns
    hf, hr = flex.history, rigid.history
    t = cols.index("time_s")
    panels = [("q_deg_s", "pitch rate (deg/s)")]
    panels += [(c, f"n_z {c[3:-2]} (g)") for c in flex.load_factor_columns]
    panels += [(c, f"{c[3:-6]} a_z (ft/s^2, body z down)") for c in flex.acceleration_columns]
    panels = [p for p in panels if p[0] in cols]
    modes = flex.elastic_columns[:4]
    fig, axs = plt.subplots(len(panels) + 1, 1, figsize=(8, 2.2 * (len(panels) + 1)), sharex=True)
    for ax, (c, lab) in zip(axs, panels, strict=False):
        j = cols.index(c)
        ax.plot(hr[:, t], hr[:, j], "k--", lw=1, label="rigid")
        ax.plot(hf[:, t], hf[:, j], "b-", lw=1, label="flexible")
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(True, alpha=0.3)
    axs[0].legend(fontsize=8)
    for c in modes:
        axs[-1].plot(hf[:, t], hf[:, cols.index(c)], lw=1, label=c[:-3])
    axs[-1].set_ylabel("elastic coords (ft)", fontsize=8)
    axs[-1].legend(fontsize=6)
    axs[-1].set_xlabel("time (s)")
    fig.tight_layout()
    _write_png(fig, path, dpi=110)
    return Path(path)


def plot_gust_peaks(table, path: str | os.PathLike) -> Path:
    """PNG of the peak |increment| of each output against the gust gradient H.

    Parameters
    ----------
    table : gust_loads.PeakTable
        The sweep's peaks (one panel per output; the critical H marked).
    path : path
        The PNG to write.

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(table.outputs)
    ncol = 2
    nrow = (n + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(10, 2.6 * nrow), squeeze=False)
    crit = table.critical()
    for j, c in enumerate(table.outputs):
        ax = axes[j // ncol][j % ncol]
        ax.plot(table.gradients_ft, table.peaks[:, j], "o-")
        h, v, _ = crit[c]
        ax.plot([h], [v], "r*", ms=12, label=f"critical H = {h:g} ft")
        ax.set_title(f"peak |delta {c}|", fontsize=9)
        ax.set_xlabel("gust gradient H (ft)")
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
    for j in range(n, nrow * ncol):
        axes[j // ncol][j % ncol].set_visible(False)
    fig.tight_layout()
    _write_png(fig, path, dpi=90)
    return Path(path)


def plot_gust_histories(histories: dict, path: str | os.PathLike) -> Path:
    """PNG of the critical cases' time histories, one panel per output.

    Parameters
    ----------
    histories : dict
        Output column -> (case name, time (s) array, increment array from the 1 g trim).
    path : path
        The PNG to write.

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(histories)
    ncol = 2
    nrow = (n + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(10, 2.6 * nrow), squeeze=False)
    for j, (c, (case, t, d)) in enumerate(histories.items()):
        ax = axes[j // ncol][j % ncol]
        ax.plot(t, d)
        ax.set_title(f"delta {c}: critical case {case}", fontsize=9)
        ax.set_xlabel("time (s)")
        ax.grid(True, alpha=0.3)
    for j in range(n, nrow * ncol):
        axes[j // ncol][j % ncol].set_visible(False)
    fig.tight_layout()
    _write_png(fig, path, dpi=90)
    return Path(path)


def plot_psds(curves: dict, path: str | os.PathLike, marks_hz: tuple[float, ...] = ()) -> Path:
    """PNG of power spectral densities on log axes.

    Parameters
    ----------
    curves : dict
        Panel title -> {label: (f_hz, psd)}.
    path : path
        The PNG to write.
    marks_hz : tuple of float
        Frequencies drawn as vertical lines (e.g. 1.5 x the highest mode).

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(curves), 1, figsize=(8, 3.0 * len(curves)), squeeze=False)
    for ax, (title, lines) in zip(axes[:, 0], curves.items(), strict=True):
        for label, (f, g) in lines.items():
            ax.loglog(f[1:], g[1:], label=label)
        for m in marks_hz:
            ax.axvline(m, color="k", ls=":", lw=1)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("frequency (Hz)")
        ax.legend(fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    _write_png(fig, path, dpi=90)
    return Path(path)


# ----------------------------------------------------------------------------- the report
_STYLE = {
    "direct": dict(color="k", lw=1.6, ls="-", label="direct (full Q(k))"),
    "exact": dict(color="k", lw=1.6, ls="-", label="exact (IFFT)"),
    "rigid": dict(color="0.55", lw=1.2, ls=":", label="rigid"),
    "ptransform": dict(color="tab:blue", lw=1.1, ls="-", label="p-transform"),
    "roger": dict(color="tab:red", lw=1.1, ls="--", label="Roger"),
    "minimum-state": dict(color="tab:green", lw=1.1, ls="-.", label="minimum-state"),
}


def _save(fig, out: Path, name: str) -> Path:
    """Write the PNG to a partial file and rename it when complete (outputs.py)."""
    return _write_png(fig, out / name, dpi=100, option="-o/--output")


def _write_png(fig, path, dpi: int, option: str = "--plot", fast: bool = False) -> Path:
    """Save and close a figure through :func:`outputs.written` (whole, or no file).

    ``fast``: the PNG's quickest zlib level (a larger file, a fraction of the time).
    """
    import matplotlib.pyplot as plt

    from aeroelastic_jsbsim.outputs import written

    try:
        with written(path, option) as tmp:
            fig.savefig(tmp, dpi=dpi, format="png", pil_kwargs={"compress_level": 1} if fast else None)
    finally:
        plt.close(fig)
    return Path(path)


def draw_in_processes(jobs: list, processes: int = 1) -> list:
    """Call each job (a function of no arguments that draws one figure) in forked processes.

    Where the platform forks, ``processes`` processes forked from this one take the jobs in
    order (the data they draw are shared with this process, not copied); else, or with one
    process, they run here one after the other. A campaign's PNGs are drawn so after its
    last case, in parallel (docs/campaigns.md).

    Parameters
    ----------
    jobs : list of callable
        Each returns what it wrote (picklable: a path).
    processes : int
        At most this many processes at once.

    Returns
    -------
    list
        The jobs' results, in order.

    Examples
    --------
    >>> draw_in_processes([lambda: 1, lambda: 2], processes=2)
    [1, 2]
    """
    import multiprocessing

    if processes > 1 and len(jobs) > 1 and "fork" in multiprocessing.get_all_start_methods():
        from concurrent.futures import ProcessPoolExecutor

        _FORKED_JOBS[:] = jobs  # what the forked processes see
        try:
            ctx = multiprocessing.get_context("fork")
            with ProcessPoolExecutor(min(processes, len(jobs)), mp_context=ctx) as pool:
                return list(pool.map(_run_forked_job, range(len(jobs))))
        finally:
            _FORKED_JOBS.clear()
    return [job() for job in jobs]


_FORKED_JOBS: list = []


def _run_forked_job(i: int):
    return _FORKED_JOBS[i]()


def report_figures(rep, out: str | os.PathLike) -> tuple[dict, list[Path]]:
    """The report's PNGs (Figs. 1-5, :mod:`~.report`) in folder ``out``.

    Parameters
    ----------
    rep : report.Report
        The computed report (roots, frequency and time responses, JSBSim runs).
    out : path
        Folder for the PNGs (exists).

    Returns
    -------
    (figures, paths)
        ``figures``: 'fig1'.. -> file name (and 'fig4_lags_out', the RFA roots left of Fig. 4's
        window); ``paths`` the files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from aeroelastic_jsbsim.method.methods import AERO_METHODS as MODELS

    out = Path(out)
    figs: dict = {}
    paths: list[Path] = []
    fr = rep.freq
    f = fr["f_hz"]
    for k, s in enumerate(rep.stations):
        fig, ax = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
        for name in ("direct", *MODELS):
            h = fr[name][:, k]
            ax[0].loglog(f, np.abs(h), **_STYLE[name])
            ax[1].semilogx(f, np.degrees(np.angle(h)), **_STYLE[name])
        ax[0].set_ylabel(f"|n_z {s}| (g/deg)")
        ax[1].set_ylabel("phase (deg)")
        ax[1].set_xlabel("frequency (Hz)")
        ax[0].set_title(f"Fig. {k + 1}: {s} load factor per degree of {rep.control}")
        ax[0].legend(fontsize=8)
        for a in ax:
            a.grid(True, which="both", alpha=0.3)
        name = f"fig{k + 1}_{s}_nz_freqresp.png"
        paths.append(_save(fig, out, name))
        figs[f"fig{k + 1}"] = name
    # Fig. 3
    li, js = rep.linear, rep.jsbsim
    ns = len(rep.stations)
    rows = 2 if js is not None else 1
    fig, ax = plt.subplots(rows, ns, figsize=(5.5 * ns, 3.6 * rows), squeeze=False)
    if js is not None:
        cols = [f"nz_{s}_g" for s in rep.stations if f"nz_{s}_g" in js["columns"]] or js["columns"][:ns]
        for j, c in enumerate(cols):  # the stations of the bottom row, in the same order
            a = ax[0, j]
            for name in ("rigid", *MODELS):
                r = js["runs"][name]
                a.plot(r.column("time_s"), r.column(c), **_STYLE[name])
            a.set_title(f"JSBSim: {c}")
            a.set_ylabel("n_z (g)")
            a.legend(fontsize=7)
    for j, s in enumerate(rep.stations):
        a = ax[rows - 1, j]
        a.plot(li["t"], li["exact"][:, j], **_STYLE["exact"])
        for name in MODELS:
            a.plot(li["t"], li[name][:, j], **_STYLE[name])
        a.set_title(f"linear models: {s} n_z increment")
        a.set_ylabel("n_z increment (g)")
        a.legend(fontsize=7)
    for a in ax.ravel():
        a.set_xlabel("time (s)")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Fig. 3: {rep.control} doublet +-2 deg, 5 s period, from 2.5 s")
    fig.tight_layout()
    paths.append(_save(fig, out, "fig3_doublet.png"))
    figs["fig3"] = "fig3_doublet.png"
    # Fig. 4
    fig, a = plt.subplots(figsize=(8, 6))
    pk = np.array(rep.roots["pk"])
    lo = 1.6 * min(pk.real.min(), -1.0)
    hidden = 0
    marks = {"ptransform": "x", "roger": "+", "minimum-state": "1"}
    for name in MODELS:
        eig = np.linalg.eigvals(rep.lm.roms[name].A)
        eig = eig[eig.imag >= 0]
        if name != "ptransform":
            hidden += int(np.sum(eig.real < lo))
        eig = eig[eig.real >= lo]
        st = _STYLE[name]
        a.plot(eig.real, eig.imag / (2 * np.pi), marks[name], color=st["color"], ms=8, label=st["label"])
    a.plot(pk.real, pk.imag / (2 * np.pi), "o", mfc="none", color="k", ms=9, label="p-k (MFP)")
    a.set_xlim(lo, max(0.5, 0.05 * abs(lo)))
    a.set_xlabel("real part (1/s)")
    a.set_ylabel("frequency Im/2 pi (Hz)")
    a.set_title("Fig. 4: root locations, p-transform against the RFA models")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8)
    paths.append(_save(fig, out, "fig4_roots.png"))
    figs["fig4"] = "fig4_roots.png"
    figs["fig4_lags_out"] = hidden
    # Fig. 5
    if rep.lin is not None:
        fig, ax = plt.subplots(1, 2, figsize=(12, 5))
        for case, col, mk in (("level", "tab:blue", "x"), ("bank", "tab:red", "+")):
            c = rep.lin[case]
            rom, cpl = np.asarray(c["rom_longitudinal"]), np.asarray(c["coupled"])
            cpl = cpl[cpl.imag >= 0]
            matched = np.array([m.coupled for m in c["matches"]])
            for a, r, p in (
                (ax[0], rom[np.abs(rom) < 2 * np.pi * 0.8], cpl[np.abs(cpl) < 2 * np.pi * 0.8]),
                (ax[1], rom[rom.imag >= 2 * np.pi], matched),
            ):
                a.plot(r.real, r.imag / (2 * np.pi), mk, color=col, ms=9, label=f"ROM, {case}")
                a.plot(
                    p.real,
                    p.imag / (2 * np.pi),
                    "o",
                    mfc="none",
                    color=col,
                    ms=11,
                    label=f"coupled linearization, {case}",
                )
        ax[0].set_title("rigid-body region (|root| < 0.8 Hz; coupled: all its roots there)")
        ax[1].set_title("elastic longitudinal roots (coupled: the root nearest each)")
        for a in ax:
            a.set_xlabel("real part (1/s)")
            a.set_ylabel("frequency Im/2 pi (Hz)")
            a.grid(True, alpha=0.3)
            a.legend(fontsize=7)
        r_el = np.concatenate([np.asarray(rep.lin[k]["rom_longitudinal"]) for k in ("level", "bank")])
        r_el = r_el[r_el.imag >= 2 * np.pi]
        if r_el.size:
            ax[1].set_xlim(1.5 * min(r_el.real.min(), -0.5), 0.5)
            ax[1].set_ylim(0, 1.1 * r_el.imag.max() / (2 * np.pi))
        fig.suptitle("Fig. 5: longitudinal roots, ROM against the coupled linearization (level, 30 deg bank)")
        fig.tight_layout()
        paths.append(_save(fig, out, "fig5_linearization.png"))
        figs["fig5"] = "fig5_linearization.png"
    return figs, paths


_UNITS = {
    "shear_lbf": ("shear", "lbf"),
    "bending_lbft": ("bending", "lbf ft"),
    "torque_lbft": ("torque", "lbf ft"),
}


def plot_potato(pot, path: str | os.PathLike) -> Path:
    """PNG of a correlated-loads envelope (:class:`~.correlated.Potato`).

    Every frame's (x, y) of every case (grey pixels), the convex hull (dashed) with its
    vertices, and the critical points (maximum and minimum of x and of y) labelled with
    their case and time.

    Parameters
    ----------
    pot : correlated.Potato
        The points, hull and critical loads of one monitor and pair.
    path : path
        The PNG to write (written to a temporary name and renamed).

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = pot.points
    fig, ax = plt.subplots(figsize=(8, 6.5))
    # every frame as a pixel: the frames binned on a grid finer than the axes' pixels, the
    # occupied cells grey (the look of 1-pixel dots at the cost of one image, not 10^5 markers)
    lo, hi = p.min(axis=0), p.max(axis=0)
    pad = 0.04 * np.where(hi > lo, hi - lo, 1.0)
    ext = (lo[0] - pad[0], hi[0] + pad[0], lo[1] - pad[1], hi[1] + pad[1])
    occupied, _, _ = np.histogram2d(p[:, 0], p[:, 1], bins=(700, 560), range=(ext[:2], ext[2:]))
    grey = matplotlib.colors.ListedColormap(["0.65"])
    ax.imshow(
        np.ma.masked_equal(occupied.T, 0.0),
        extent=ext,
        origin="lower",
        aspect="auto",
        cmap=grey,
        interpolation="nearest",
    )
    ax.plot([], [], "s", ms=3, color="0.65", label=f"{len(pot.cases)} cases, every frame")
    h = np.append(pot.hull, pot.hull[0])
    ax.plot(p[h, 0], p[h, 1], "k--", lw=1, label=f"convex hull ({pot.hull.size} vertices)")
    ax.plot(p[pot.hull, 0], p[pot.hull, 1], "ko", ms=3)
    tags: dict[tuple[float, float], list[str]] = {}  # coincident critical points share a label
    for r in pot.critical:
        xy = (r.load(pot.x), r.load(pot.y))
        tags.setdefault(xy, [f"{r.case} t={r.time_s:.3f} s"]).insert(
            -1, f"{r.component.split('_')[0]} {r.extreme}"
        )
    cx = 0.5 * (p[:, 0].min() + p[:, 0].max())
    placed = {True: 0, False: 0}
    for xy, words in tags.items():
        ax.plot(*xy, "r*", ms=10)
        left = xy[0] > cx  # labels point inwards, one line each, stacked apart
        dy = 10 - 12 * placed[left]
        placed[left] += 1
        ax.annotate(
            ", ".join(words[:-1]) + ": " + words[-1],
            xy,
            xytext=(-10 if left else 10, dy),
            textcoords="offset points",
            fontsize=7,
            color="r",
            ha="right" if left else "left",
            arrowprops={"arrowstyle": "-", "color": "r", "lw": 0.5},
        )
    (nx, ux), (ny, uy) = _UNITS[pot.x], _UNITS[pot.y]
    ax.set_xlabel(f"{nx} ({ux})")
    ax.set_ylabel(f"{ny} ({uy})")
    ax.set_title(f"{pot.monitor}: {ny} against {nx}, time-correlated (1 g + increments)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.set_xlim(ext[:2])
    ax.set_ylim(ext[2:])
    # below the axes: 'best' would search the placement against every frame (seconds a plot)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, frameon=False)
    ax.ticklabel_format(style="sci", scilimits=(-3, 4))
    fig.subplots_adjust(left=0.1, right=0.97, top=0.94, bottom=0.17)  # fixed: no layout pass drawing it
    return _write_png(fig, path, dpi=100, option="-o/--output", fast=True)
