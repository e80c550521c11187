#!/usr/bin/python3
"""Does every member of an ensemble wear? The riding-or-wearing report of a set of runs of the paper's cell.

    scripts/rough_walls.py report DIR [DIR ...] [--window 0.25] [--md FILE] [--png FILE]
    scripts/rough_walls.py paper  DIR [DIR ...] [--md FILE]

Each DIR is a campaign folder (`tribosim sweep`, e.g. decks/sweeps/rough-ensemble.yaml: every subfolder
with a series.csv is a member) or one run folder. For each member, at the end of its run: beta, the
third-body particles, H_3c in mean diameters; over the last --window share of the run: mean mu, mean
slip_lw (the riding indicator: about 1 when the sample rides the lower wall, low when a third body is
dragged along), and the riding signature of mu, its autocorrelation one bump period later (lag d / V, d
the mean particle diameter: the period of the wall's bumps for a touching row, where a riding sample's mu
swings); from the last snapshot, the third body's cover of the sliding wall: the share of the wall's
length (bins of one d) with a third-body particle within 3 d of the wall's surface. A member wears when
beta < 0.95, the cover is at least 0.9 and mean slip_lw is below 0.5. Then the spread (mean, min..max,
standard deviation) of beta, H_3c and mu across the members. --md writes the table as markdown, --png the
members' histories (mu, beta, H_3c / d, slip_lw) and the last snapshot of the first member.

`paper` measures each run against the paper's statements (a)-(g) of docs/paper-reproduction.md, with the
measures of scripts/paper_study.py (the damage rate late over early, where the damage is, H_3c / h and in
diameters, mu early, mid and late, I, T_uw - T_lw, dT_max against the damage, the third body's heat).
"""
import argparse
import glob
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402


def members(dirs):
    out = []
    for d in dirs:
        if os.path.exists(os.path.join(d, "series.csv")):
            out.append(d)
        else:
            out += sorted(os.path.dirname(p) for p in glob.glob(os.path.join(d, "*", "series.csv")))
    return out


def deck_velocity(run):
    """The walls' sliding speed: from the run's resolved deck when there, else 1 m/s."""
    v = run.value("walls.lower.x.velocity", 1.0)
    return abs(v) if isinstance(v, float) else 1.0


def autocorrelation(x, lag):
    """Normalised autocorrelation of x at an integer lag (NaN when too short)."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if lag < 1 or len(x) <= lag + 2:
        return float("nan")
    x = x - x.mean()
    den = float(np.dot(x, x))
    return float(np.dot(x[:-lag], x[lag:]) / den) if den > 0 else float("nan")


def band_cover(snap):
    """Share of the lower wall's length (bins of one mean diameter) with a third-body particle within 3 d of
    its surface, and the mean diameter."""
    x, y, r, kind = snap["x"], snap["y"], snap["r"], snap["kind"]
    sample = kind != 2
    d = 2.0 * float(np.mean(r[sample]))
    mid = 0.5 * (y[kind == 2].min() + y[kind == 2].max())
    lw = (kind == 2) & (y < mid)
    L = float(np.max(x[sample]) - np.min(x[sample]) + d)  # the period, to a diameter
    xs = np.linspace(0.0, L, int(np.ceil(L / (d / 8))), endpoint=False)
    surface = np.full(xs.shape, -np.inf)
    for xc, yc, rc in zip(x[lw], y[lw], r[lw]):
        for shift in (-L, 0.0, L):
            dx = xs - (xc + shift)
            inside = np.abs(dx) < rc
            surface[inside] = np.maximum(surface[inside], yc + np.sqrt(rc * rc - dx[inside] ** 2))
    surface[~np.isfinite(surface)] = np.min(surface[np.isfinite(surface)])
    n_bins = max(1, int(round(L / d)))
    covered = np.zeros(n_bins, bool)
    for xi, yi in zip(x[kind == 1], y[kind == 1]):
        s = surface[int(np.clip((xi % L) / L * len(xs), 0, len(xs) - 1))]
        if yi - s < 3.0 * d:
            covered[int((xi % L) / L * n_bins) % n_bins] = True
    return float(covered.mean()), d


def label(run_dir):
    """A run's name: its folder's, or for a long sweep-point name its first axis (`variant=cut-2d`)."""
    name = os.path.basename(run_dir.rstrip("/"))
    return name if len(name) <= 32 else name.split("_")[0]


def member_row(run_dir, window):
    run = tribosim.load(run_dir)
    s = run.series
    t = s["t"]
    keep = t >= t[-1] * (1.0 - window)
    V = deck_velocity(run)
    cover, d = band_cover(run.snapshot(-1)) if run.snapshot_files else (float("nan"), float("nan"))
    dt = float(np.median(np.diff(t))) if len(t) > 1 else float("nan")
    lag = int(round(d / V / dt)) if np.isfinite(d) and dt > 0 else 0
    row = {
        "member": label(run_dir),
        "t_end_ms": float(t[-1]) * 1e3,
        "beta": float(s["beta"][-1]),
        "third_body": int(s["third_body_particles"][-1]),
        "H_3c_d": float(s["H_3c_d"][-1]) if "H_3c_d" in s else float(s["H_3c"][-1]) / d,
        "mu": float(np.nanmean(s["mu"][keep])),
        "slip_lw": float(np.nanmean(s["slip_lw"][keep])) if "slip_lw" in s else float("nan"),
        "mu_autocorr": autocorrelation(s["mu"][keep], lag),
        "cover": cover,
    }
    row["wears"] = bool(row["beta"] < 0.95 and cover >= 0.9 and row["slip_lw"] < 0.5)
    return row, s


def spread(values):
    v = np.asarray(values, float)
    return f"{v.mean():.4g} ({v.min():.4g}..{v.max():.4g}, sd {v.std(ddof=1) if len(v) > 1 else 0.0:.2g})"


def report(a):
    runs = members(a.dirs)
    if not runs:
        sys.exit("rough_walls: no run folder with a series.csv in " + " ".join(a.dirs))
    rows, series = [], []
    for r in runs:
        row, s = member_row(r, a.window)
        rows.append(row)
        series.append((row["member"], s))
    cols = ["member", "t_end_ms", "beta", "third_body", "H_3c_d", "mu", "slip_lw", "mu_autocorr", "cover", "wears"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in rows:
        lines.append("| " + " | ".join(f"{row[c]:.4g}" if isinstance(row[c], float) else str(row[c]) for c in cols) + " |")
    lines.append("")
    lines.append(f"{sum(r['wears'] for r in rows)} of {len(rows)} members wear (beta < 0.95, cover >= 0.9, "
                 f"slip_lw < 0.5); means over the last {a.window:g} of each run.")
    lines.append("")
    for key in ("beta", "H_3c_d", "mu", "slip_lw"):
        lines.append(f"- {key}: {spread([r[key] for r in rows])}")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)
    if a.png:
        figure(a.png, series, runs[0])


def figure(path, series, first):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import run_overview as ro
    fig = plt.figure(figsize=(15, 7))
    grid = fig.add_gridspec(2, 3, width_ratios=[1.0, 1.0, 1.1])
    panels = [("mu", "mu"), ("beta", "beta"), ("H_3c_d", "H_3c / d"), ("slip_lw", "slip_lw (riding indicator)")]
    axes = [fig.add_subplot(grid[k // 2, k % 2]) for k in range(4)]
    for (key, ylabel), ax in zip(panels, axes):
        for name, s in series:
            if key not in s:
                continue
            v = s[key]
            if key in ("mu", "slip_lw"):  # running mean over 20 rows: the trend under the fluctuations
                v = np.convolve(np.nan_to_num(v), np.ones(20) / 20, mode="same")
            ax.plot(s["t"] * 1e3, v, lw=0.8, label=name)
        ax.set_xlabel("t [ms]")
        ax.set_ylabel(ylabel)
    axes[0].legend(fontsize=7)
    run = tribosim.load(first)
    if run.snapshot_files:
        ax = fig.add_subplot(grid[:, 2])
        snap = run.snapshot(-1)
        ro.snapshot_panels([ax], snap, panels=ro.snapshot_panel_names(snap, ("damage",)) or ["speed"])
        ax.set_title(f"{label(first)}: {ax.get_title()}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"rough_walls: {path}")


def paper(a):
    import paper_study as ps
    runs = members(a.dirs)
    if not runs:
        sys.exit("rough_walls: no run folder with a series.csv in " + " ".join(a.dirs))
    results = []
    for r in runs:
        m = ps.measures(r)
        m["name"] = label(r)
        results.append(m)
    lines = []
    for title, cols in ps.TABLES.items():
        lines.append(f"**{title.capitalize()}**")
        lines.append("")
        lines.append("| run | " + " | ".join(h for _, h, _ in cols) + " |")
        lines.append("|---|" + "---|" * len(cols))
        for m in results:
            lines.append(f"| `{m['name']}` | " + " | ".join(ps.fmt(f, m.get(k, float("nan"))) for k, _, f in cols) + " |")
        lines.append("")
    text = "\n".join(lines)
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("report")
    r.add_argument("dirs", nargs="+")
    r.add_argument("--window", type=float, default=0.25, help="share of each run the means are taken over")
    r.add_argument("--md")
    r.add_argument("--png")
    q = sub.add_parser("paper")
    q.add_argument("dirs", nargs="+")
    q.add_argument("--md")
    a = p.parse_args()
    (report if a.cmd == "report" else paper)(a)


if __name__ == "__main__":
    main()
