#!/usr/bin/python3
"""One run at a glance: the time series a tribologist looks at first and a snapshot of the cell.

    scripts/run_overview.py RUN_DIR [--out overview.png] [--snapshot K] [--T0 K] [--title TEXT]

RUN_DIR is a tribosim output directory. The top row has, of mu (its running mean over a 40th of the run,
at least 0.01 ms, on the raw rows, which are clipped to the mean's range), global beta, H_3c/h, the upper
wall's height change and dT_max, the columns the run has; the bottom row the snapshot K (default: the
last) with its disks coloured by damage beta_i (eq. 18; with bonds), by speed |v| and by the temperature
rise T - T0 (with heat; T0 from the deck unless --T0). Third-body particles (kind 1: every bond broken)
are orange in the damage panel and outlined in cyan in the others; wall disks are grey. The functions are
also the building blocks of scripts/paper_study.py, campaign_figures.py and rough_walls.py. Needs numpy,
h5py and matplotlib (and the tribosim package next to this script).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import tribosim  # noqa: E402

WALL_GREY = "0.55"
NEVER_BONDED_GREY = "0.85"
THIRD_BODY_FILL = "orangered"
THIRD_BODY_EDGE = "cyan"

# The series panels, in their order: column and axis label (series_panels draws mu as its running mean,
# upper_wall_y as its change from t = 0).
SERIES_PANELS = [("mu", "mu [-]"), ("beta", "global beta [-]"), ("H_3c_over_h", "H_3c / h [-]"),
                 ("upper_wall_y", "upper wall rise [µm]"), ("dT_max", "dT_max [K]")]


def running_mean(t, v, window):
    """The mean of v's finite values over the last `window` (in t's unit) at each t (over what there is
    before t[0] + window)."""
    v = np.asarray(v, dtype=float)
    dt = np.median(np.diff(t)) if len(t) > 1 else 1.0
    k = max(1, int(round(window / dt)))
    ok = np.isfinite(v)
    c = np.cumsum(np.insert(np.where(ok, v, 0.0), 0, 0.0))
    n = np.cumsum(np.insert(ok.astype(float), 0, 0.0))
    i = np.arange(1, len(v) + 1)
    lo = np.maximum(0, i - k)
    with np.errstate(invalid="ignore", divide="ignore"):
        return t, (c[i] - c[lo]) / (n[i] - n[lo])


def running_window(t_end_ms):
    """The running mean's window (ms) for mu over a run of t_end_ms: 0.01 ms, or a 40th of the run when that
    is longer (0.25 ms at 10 ms: mu's slow fall or rise over milliseconds shows through its row-to-row
    noise)."""
    return max(0.01, t_end_ms / 40.0)


def running_in(window):
    """How long (ms) a running mean over `window` carries the running-in: two windows, by when a spike in
    the first window (the interlock breaking) has left the mean."""
    return 2 * window


def after_running_in(t, v, window):
    """The finite values of a running mean (t, v) over `window` after running_in(window)."""
    t, v = np.asarray(t, dtype=float), np.asarray(v, dtype=float)
    return v[(t > t[0] + running_in(window)) & np.isfinite(v)] if len(t) else v


def frame_to(ax, values):
    """ax's y range to `values`' (with 10 % to spare, and 0 in it); nothing when there are none."""
    if len(values):
        lo, hi = float(np.min(values)), float(np.max(values))
        pad = 0.1 * (hi - lo) if hi > lo else 0.1 * max(abs(hi), 1e-12)
        ax.set_ylim(min(0.0, lo - pad), hi + pad)


def series_keys(runs, keys=None):
    """The panel columns (SERIES_PANELS', or `keys`) that at least one series of (label, series) has."""
    keys = [k for k, _ in SERIES_PANELS] if keys is None else list(keys)
    return [k for k in keys if any(k in s for _, s in runs)]


def series_panels(axes, runs, every=1, mu_window=0.01, keys=None, raw=False):
    """Draw each (label, series) of `runs` against time (ms) on one axis a column of `keys` (default:
    series_keys(runs)): mu as its running mean over mu_window ms (the wall-disk period makes it jagged;
    with `raw`, for one run, the rows faintly behind it, clipped to the range of the mean after the
    running-in (after_running_in), and a legend), upper_wall_y as its change from t = 0.
    Returns the keys drawn."""
    keys = series_keys(runs) if keys is None else keys
    labels = dict(SERIES_PANELS)
    for ax, key in zip(axes, keys):
        for name, s in runs:
            if key not in s:
                continue
            t, v = s["t"] * 1e3, np.asarray(s[key], dtype=float)
            if key == "upper_wall_y":
                v = (v - v[0]) * 1e6 if len(v) else v
            curve = name
            if key == "mu":
                if raw:
                    ax.plot(t[::every], v[::every], lw=0.4, color="0.82", label="each row (clipped)")
                    curve = "mean over %g ms" % mu_window
                t, v = running_mean(t, v, mu_window)
                if raw:
                    frame_to(ax, after_running_in(t, v, mu_window))
            ax.plot(t[::every], v[::every], label=curve, lw=1.0)
        if key == "mu" and raw:
            ax.legend(fontsize=7, loc="upper right")
        label = labels.get(key, key)
        ax.set_xlabel("t [ms]")
        ax.set_ylabel(label if key != "mu" or raw else "%s (%g ms mean)" % (label, mu_window))
        ax.grid(alpha=0.3)
    return keys


def _disks(ax, x, y, r, **kw):
    """An EllipseCollection of disks (mm) on ax."""
    xy = np.column_stack([x, y]) * 1e3
    col = EllipseCollection(2e3 * r, 2e3 * r, np.zeros(len(r)), units="xy", offsets=xy,
                            offset_transform=ax.transData, **kw)
    ax.add_collection(col)
    return col


def draw_disks(ax, snap, values, cmap, vmin=None, vmax=None, walls_grey=True):
    """The sample's disks of a snapshot coloured by `values` (per disk; NaN drawn in the colour map's
    "bad" colour), the wall disks grey; returns the sample's collection for a colour bar."""
    x, y, r, kind = snap["x"], snap["y"], snap["r"], snap["kind"]
    sample = kind != 2
    col = _disks(ax, x[sample], y[sample], r[sample], cmap=cmap, linewidths=0)
    col.set_array(np.asarray(values, dtype=float)[sample])
    col.set_clim(vmin, vmax)
    if walls_grey:
        w = ~sample
        _disks(ax, x[w], y[w], r[w], facecolors=WALL_GREY, linewidths=0)
    pad = 0.03 * max(np.ptp(x), np.ptp(y)) * 1e3
    ax.set_xlim(1e3 * np.min(x - r) - pad, 1e3 * np.max(x + r) + pad)
    ax.set_ylim(1e3 * np.min(y - r) - pad, 1e3 * np.max(y + r) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    return col


def mark_third_body(ax, snap, fill=False):
    """Outline the third-body particles (kind 1) in cyan, filled orange with `fill`; their count."""
    tb = snap["kind"] == 1
    if tb.any():
        _disks(ax, snap["x"][tb], snap["y"][tb], snap["r"][tb], facecolors=THIRD_BODY_FILL if fill else "none",
               edgecolors=THIRD_BODY_EDGE, linewidths=0.9)
    return int(tb.sum())


def _legend(ax, handles):
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=len(handles), fontsize=8,
              frameon=False, handlelength=1.2, columnspacing=1.0)


def _outlined(n_tb):
    """The legend entry of the outlined third body (none when there is none)."""
    return [Patch(facecolor="white", edgecolor=THIRD_BODY_EDGE, label="third body (%d)" % n_tb)] if n_tb else []


def snapshot_panel_names(snap, wanted=("damage", "speed", "temperature")):
    """The panels of `wanted` a snapshot can fill: damage with beta_i, speed with vx and vy, temperature
    with T."""
    need = {"damage": ("beta_i",), "speed": ("vx", "vy"), "temperature": ("T",)}
    return [p for p in wanted if all(k in snap for k in need[p])]


def snapshot_panels(axes, snap, T0=300.0, panels=None, V=None):
    """Draw the snapshot panels (default: snapshot_panel_names(snap)) on `axes`, one each: damage beta_i
    (eq. 18; paper Fig. 6a), speed |v| (on 0..V, default the fastest wall disk) and the temperature rise
    T - T0 (paper Fig. 6b). Returns the panels drawn."""
    panels = snapshot_panel_names(snap) if panels is None else panels
    kind = snap["kind"]
    sample = kind != 2
    when = "t = %.4g ms" % (snap.t * 1e3)
    walls = Patch(facecolor=WALL_GREY, label="wall disks")
    for ax, panel in zip(axes, panels):
        if panel == "damage":
            # a first-body particle with beta_i = 0 was never bonded (a rattler): grey, not "broken";
            # a third-body particle (every bond broken) is a layer of its own
            beta = np.where((kind == 0) & (snap["beta_i"] == 0.0), np.nan, snap["beta_i"]).astype(float)
            beta[kind == 1] = np.nan
            cmap = matplotlib.colormaps["viridis"].copy()
            cmap.set_bad(NEVER_BONDED_GREY)
            c = draw_disks(ax, snap, beta, cmap, 0.0, 1.0)
            n_tb = mark_third_body(ax, snap, fill=True)
            ax.figure.colorbar(c, ax=ax, fraction=0.046, pad=0.02, label="beta_i [-] (1 intact, 0 broken)")
            ax.set_title("damage beta_i, %s" % when)
            n_never = int(((kind == 0) & (snap["beta_i"] == 0.0)).sum())
            _legend(ax, [walls] + ([Patch(facecolor=THIRD_BODY_FILL, edgecolor=THIRD_BODY_EDGE,
                                          label="third body (%d)" % n_tb)] if n_tb else []) +
                    ([Patch(facecolor=NEVER_BONDED_GREY, label="never bonded (%d)" % n_never)] if n_never else []))
        elif panel == "speed":
            speed = np.hypot(snap["vx"], snap["vy"])
            top = V if V else (np.max(speed[~sample]) if (~sample).any() else 0.0)
            top = top if top > 0 else max(np.max(speed[sample]) if sample.any() else 0.0, 1e-30)
            c = draw_disks(ax, snap, speed, "plasma", 0.0, top)
            n_tb = mark_third_body(ax, snap)
            ax.figure.colorbar(c, ax=ax, fraction=0.046, pad=0.02, label="|v| [m/s]",
                               extend="max" if speed[sample].max(initial=0.0) > top else "neither")
            ax.set_title("speed |v|, %s" % when)
            _legend(ax, [walls] + _outlined(n_tb))
        elif panel == "temperature":
            dT = np.asarray(snap["T"], dtype=float) - T0
            hi = max(np.nanmax(dT[sample]) if sample.any() else 0.0, 1e-9)
            lo = min(np.nanmin(dT[sample]) if sample.any() else 0.0, 0.0)
            c = draw_disks(ax, snap, dT, "inferno", lo, hi)
            n_tb = mark_third_body(ax, snap)
            ax.figure.colorbar(c, ax=ax, fraction=0.046, pad=0.02, label="T - T0 [K] (T0 = %g K)" % T0)
            ax.set_title("temperature rise, %s" % when)
            _legend(ax, [walls] + _outlined(n_tb))
        else:
            raise ValueError("snapshot panel %r: not one of damage, speed, temperature" % panel)
    return panels


def wall_speed(run):
    """The lower wall's speed, m/s, the top of the |v| scale: V when it slides, the peak 2 pi A f when it
    oscillates (walls.lower.x.amplitude), None when it does neither."""
    V = run.value("walls.lower.x.velocity", None)
    A, f = run.value("walls.lower.x.amplitude", None), run.value("walls.lower.x.frequency", None)
    if isinstance(A, float) and isinstance(f, float) and A != 0:
        return 2 * math.pi * abs(A) * f
    return abs(V) if isinstance(V, float) and V != 0 else None


def title_lines(run, s, title=None):
    """The figure's title: the run and how far it got (run.json's time, or the series' last row while it runs
    or after it was killed), the deck's title (or `title` instead; "" drops it), and the contact's load and
    the lower wall's motion."""
    t_end = run.info.get("simulated_time_s")
    if s is not None and len(s.t) and not (isinstance(t_end, (int, float)) and t_end >= s.t[-1]):
        t_end = float(s.t[-1])
    head = "%s: %s" % (run.name, run.status) + (", %.4g ms simulated" % (t_end * 1e3) if isinstance(t_end, (int, float)) else "")
    P, V = run.value("walls.upper.y.pressure", None), run.value("walls.lower.x.velocity", None)
    A, f = run.value("walls.lower.x.amplitude", None), run.value("walls.lower.x.frequency", None)
    if isinstance(A, float) and isinstance(f, float):
        motion = "lower wall oscillating +-%g um at %g Hz" % (A * 1e6, f)
    else:
        motion = "lower wall sliding at V = %g m/s" % V if isinstance(V, float) else ""
    load = ", ".join(x for x in ("upper wall pressed at P = %g MPa" % (P / 1e6) if isinstance(P, float) else "",
                                 motion) if x)
    return [x for x in (head, run.value("title", "") if title is None else title, load) if x]


def overview(run, out, snapshot=-1, T0=None, title=None):
    """The overview figure of a tribosim.Run into the PNG `out`: the series panels it has on top, the
    snapshot `snapshot`'s panels below (none when the run wrote no snapshot); `title` as in title_lines."""
    if T0 is None:
        T0 = run.value("thermal.T0", 300.0)
    try:
        s = run.series
    except FileNotFoundError:  # a deck without output.series
        s = None
    keys = series_keys([(run.name, s)]) if s is not None else []
    snap = run.snapshot(snapshot) if run.snapshot_files else None
    panels = snapshot_panel_names(snap) if snap is not None else []
    if not keys and not panels:
        raise SystemExit("run_overview: %s has neither a series nor a snapshot to draw" % run.path)
    # One row of series panels (3 in high), one of snapshot panels (5.4 in), each as wide as it needs.
    rows = [(names, h) for names, h in ((keys, 3.0), (panels, 5.4)) if names]
    width = max(3.3 * len(keys), 5.2 * len(panels), 9.0)
    fig = plt.figure(figsize=(width, sum(h for _, h in rows) + 0.4), layout="constrained")
    subfigs = fig.subfigures(len(rows), 1, height_ratios=[h for _, h in rows], squeeze=False)[:, 0]
    for sub, (names, _) in zip(subfigs, rows):
        axes = sub.subplots(1, len(names), squeeze=False)[0]
        if names is keys:
            window = running_window(1e3 * float(s.t[-1]) if len(s.t) else 0.0)
            series_panels(axes, [(run.name, s)], mu_window=window, keys=keys, raw=True)
        else:
            snapshot_panels(axes, snap, T0, panels, V=wall_speed(run))
    fig.suptitle("\n".join(title_lines(run, s, title)))
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out", help="PNG to write (default RUN_DIR/overview.png)")
    ap.add_argument("--snapshot", type=int, default=-1, help="snapshot index (default: the last)")
    ap.add_argument("--T0", type=float, default=None, help="reference temperature, K (default: the deck's thermal.T0)")
    ap.add_argument("--title", default=None,
                    help="the title's second line instead of the deck's title (which a run's --set overrides do "
                         "not update); \"\" drops it")
    a = ap.parse_args()
    try:
        run = tribosim.load(a.run_dir)
    except (FileNotFoundError, ValueError) as e:
        sys.exit("run_overview: %s" % e)
    print(overview(run, a.out or os.path.join(a.run_dir, "overview.png"), a.snapshot, a.T0, a.title))


if __name__ == "__main__":
    main()
