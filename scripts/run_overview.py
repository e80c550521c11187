#!/usr/bin/python3
"""One run at a glance: the time series a tribologist looks at first and a snapshot of the cell.

    scripts/run_overview.py RUN_DIR [--out overview.png] [--snapshot K]

RUN_DIR is a tribosim output directory (series.csv, snap_NNNNNN.h5). The figure has mu, global beta,
H_3c/h and dT_max against time (the columns a deck without bonds or heat lacks are left out) and the
snapshot K (default: the last) twice, its disks coloured by beta_i (eq. 18) and by temperature. The
functions are also the building blocks of scripts/paper_study.py.
"""
import argparse
import csv
import glob
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402


def load_series(run_dir):
    """series.csv as a dict of numpy arrays keyed by column name without its unit ("mu", "beta", ...)."""
    with open(os.path.join(run_dir, "series.csv")) as f:
        rows = csv.reader(f)
        header = next(rows)
        data = [[float(v) for v in row] for row in rows if row]
    data = np.array(data) if data else np.zeros((0, len(header)))
    return {name.split("[")[0]: data[:, k] for k, name in enumerate(header)}


def snapshot_files(run_dir):
    return sorted(glob.glob(os.path.join(run_dir, "snap_[0-9][0-9][0-9][0-9][0-9][0-9].h5")))


def load_snapshot(path):
    """One snapshot file as a dict of arrays (x, y, r, kind, beta_i, T when present) plus t."""
    with h5py.File(path, "r") as f:
        name = os.path.splitext(os.path.basename(path))[0]
        g = f[name]
        out = {k: g[k][:] for k in g.keys() if isinstance(g[k], h5py.Dataset)}
        out["t"] = float(g.attrs["t"])
    return out


def draw_disks(ax, snap, values, cmap, vmin=None, vmax=None, walls_grey=True):
    """Disks of a snapshot coloured by `values` (wall disks grey); returns the collection for a colour bar."""
    x, y, r, kind = snap["x"], snap["y"], snap["r"], snap["kind"]
    sample = kind != 2
    xy = np.column_stack([x, y]) * 1e3
    col = EllipseCollection(2e3 * r[sample], 2e3 * r[sample], np.zeros(sample.sum()), units="xy",
                            offsets=xy[sample], offset_transform=ax.transData, cmap=cmap, linewidths=0)
    col.set_array(values[sample])
    col.set_clim(vmin, vmax)
    ax.add_collection(col)
    if walls_grey:
        w = ~sample
        ax.add_collection(EllipseCollection(2e3 * r[w], 2e3 * r[w], np.zeros(w.sum()), units="xy", offsets=xy[w],
                                            offset_transform=ax.transData, facecolors="0.55", linewidths=0))
    ax.set_xlim(xy[:, 0].min() - 0.03, xy[:, 0].max() + 0.03)
    ax.set_ylim(xy[:, 1].min() - 0.03, xy[:, 1].max() + 0.03)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    return col


def snapshot_panels(axes, snap, T0=300.0):
    """Two panels: beta_i (eq. 18) and the temperature rise T - T0 (paper Fig. 6a, 6b)."""
    ax_b, ax_t = axes
    if "beta_i" in snap:
        # a first-body particle with beta_i = 0 was never bonded (a rattler): grey, not "broken"
        beta = np.where((snap["kind"] == 0) & (snap["beta_i"] == 0.0), np.nan, snap["beta_i"])
        cmap = matplotlib.colormaps["viridis"].copy()
        cmap.set_bad("0.8")
        c = draw_disks(ax_b, snap, beta, cmap, 0.0, 1.0)
        plt.colorbar(c, ax=ax_b, fraction=0.046, pad=0.02, label="beta_i [-]")
    ax_b.set_title("damage beta_i at t = %.3g ms" % (snap["t"] * 1e3))
    if "T" in snap:
        dT = np.full(snap["x"].shape, np.nan)
        dT[: snap["T"].size] = snap["T"] - T0
        sample = snap["kind"] != 2
        hi = max(np.nanmax(dT[sample]), 1e-9)
        c = draw_disks(ax_t, snap, dT, "inferno", 0.0, hi)
        plt.colorbar(c, ax=ax_t, fraction=0.046, pad=0.02, label="T - T0 [K]")
        ax_t.set_title("temperature at t = %.3g ms" % (snap["t"] * 1e3))
    else:
        ax_t.set_axis_off()
        ax_t.text(0.5, 0.5, "no heat in this run (no thermal section)", ha="center", va="center",
                  transform=ax_t.transAxes)


SERIES_PANELS = [("mu", "mu [-]"), ("beta", "global beta [-]"), ("H_3c_over_h", "H_3c / h [-]"),
                 ("dT_max", "dT_max [K]")]


def running_mean(t, v, window):
    """The mean of v over the last `window` (in t's unit) at each t (over what there is before t[0] + window)."""
    dt = np.median(np.diff(t)) if len(t) > 1 else 1.0
    k = max(1, int(round(window / dt)))
    c = np.cumsum(np.insert(v, 0, 0.0))
    i = np.arange(1, len(v) + 1)
    lo = np.maximum(0, i - k)
    return t, (c[i] - c[lo]) / (i - lo)


def series_panels(axes, runs, every=1, mu_window=0.01):
    """mu (its running mean over mu_window ms: the wall-disk period makes it jagged), beta, H_3c/h and
    dT_max against time for each (label, series) of `runs` on four axes."""
    for ax, (key, label) in zip(axes, SERIES_PANELS):
        if not any(key in s for _, s in runs):
            ax.set_axis_off()
            ax.text(0.5, 0.5, "no %s column in this run" % key, ha="center", va="center", transform=ax.transAxes)
            continue
        for name, s in runs:
            if key not in s:
                continue
            t, v = s["t"] * 1e3, s[key]
            if key == "mu":
                t, v = running_mean(t, v, mu_window)
            ax.plot(t[::every], v[::every], label=name, lw=1.0)
        ax.set_xlabel("t [ms]")
        ax.set_ylabel(label if key != "mu" else "%s, mean over %g ms" % (label, mu_window))
        ax.grid(alpha=0.3)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out", help="PNG to write (default RUN_DIR/overview.png)")
    ap.add_argument("--snapshot", type=int, default=-1, help="snapshot index (default: the last)")
    ap.add_argument("--T0", type=float, default=300.0, help="reference temperature, K")
    a = ap.parse_args()
    s = load_series(a.run_dir)
    snaps = snapshot_files(a.run_dir)
    fig = plt.figure(figsize=(13, 8))
    gs = fig.add_gridspec(2, 4)
    series_panels([fig.add_subplot(gs[0, k]) for k in range(4)], [(os.path.basename(a.run_dir.rstrip("/")), s)])
    if snaps:
        snap = load_snapshot(snaps[a.snapshot])
        snapshot_panels([fig.add_subplot(gs[1, 0:2]), fig.add_subplot(gs[1, 2:4])], snap, a.T0)
    fig.tight_layout()
    out = a.out or os.path.join(a.run_dir, "overview.png")
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
