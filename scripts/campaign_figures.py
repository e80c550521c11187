#!/usr/bin/python3
"""The figures of the paper's §5 from a campaign (a folder of `tribosim sweep` with its campaign.csv).

    scripts/campaign_figures.py DIR [--out FIGDIR] [--point NAME] [--members DIR2 ...] [--table FILE.md] [--finished]

Reads DIR/campaign.csv (scripts/campaign collect DIR) and each point's series.csv; writes into FIGDIR
(default DIR/figures) one PNG a figure, with the paper's axes:
  fig06_snapshot.png   a late snapshot coloured by beta_i and by T (the point --point, default: the most
                       damaged point at the highest P)
  fig07_mu.png, fig08_beta.png, fig09_dT_walls.png
                       mu (running mean over 0.01 ms, or a 40th of the longest run), global beta and T_uw - T_lw against time, a curve per
                       eta, a panel per (P, V)
  fig10_dTmax_damage.png  final dT_max against 1 - beta      fig11_dTmax_mu.png  final dT_max against mean mu
  fig12_mu_eta.png, fig14_H3c_eta.png, fig15_damage_eta.png, fig16_dTmax_eta.png
                       mean mu, final H_3c/h, final 1 - beta, final dT_max against eta, a curve per (P, V)
  fig13_H3c_time.png   H_3c/h against time (each run's running mean, as mu's): the mean over the eta of each
                       (P, V), with its standard deviation
eta = 0 is drawn at the left end of the log axis (marked "0").

Ensembles (--members DIR2 ...: other campaign folders, each collected, e.g. decks/sweeps/paper-ensemble.yaml's):
a point of DIR and the points of the member folders with the same P, V and gamma (any packing seed) are the
members of one ensemble; its statistics are over its finished members (status "finished" in campaign.csv),
DIR's point among them. Where an ensemble has two finished members or more, Figs. 10, 11, 12, 14, 15 and 16
draw the members' mean with a bar from their minimum to their maximum, and Figs. 7, 8, 9 and 13 DIR's run
with a band from the members' minimum to their maximum (each member interpolated on that run's times where
every member has rows; mu's running mean first); the legends say so. Other points are drawn as without
--members. --table FILE.md writes a markdown table an ensemble: each member's mean mu and I over t >= 2 ms,
beta and H_3c/h at 2 ms and at the end, dT_max and T_uw - T_lw at the end and wall time, then the finished
members' mean and min - max.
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

import run_overview as ro  # noqa: E402
import tribosim  # noqa: E402


# The ensemble table's columns: campaign.csv's column, its heading, its format.
TABLE = [("mu_mean_2ms", "mu mean, t >= 2 ms", "%.4g"), ("I_mean_2ms", "I mean, t >= 2 ms", "%.4g"),
         ("beta_2ms", "beta at 2 ms", "%.4g"), ("beta_final", "beta at end", "%.4g"),
         ("H3c_h_2ms", "H_3c/h at 2 ms", "%.4g"), ("H3c_h_end", "H_3c/h at end", "%.4g"),
         ("dT_max_final_K", "dT_max at end [K]", "%.4g"), ("T_uw_minus_T_lw_final_K", "T_uw - T_lw at end [K]", "%.4g"),
         ("wall_time_s", "wall time [s]", "%.0f")]
# A member of a point: the same P, V and gamma (campaign.csv's resolved values, to a relative 1e-9; any seed).
SAME = ("P_MPa", "V_m_s", "gamma_N")


def load(folder):
    """campaign.csv's rows as dicts (numbers as floats, NaN where empty), each with its point's "run"
    (a tribosim.Run, None while not run) and "series" (None without a series.csv), "campaign" (the folder)
    and "columns" (campaign.csv's columns: an older one lacks some)."""
    camp = tribosim.load_campaign(folder)
    table = camp.results
    rows = []
    for rec in table:
        r = {k: (str(v) if isinstance(v, str) else float(v)) for k, v in zip(table.dtype.names, rec)}
        for k in ("P_MPa", "V_m_s", "eta", "beta_final", "mu_mean", "dT_max_final_K", "H3c_h_end"):
            r.setdefault(k, math.nan)
        for k, _, _ in TABLE:
            r.setdefault(k, math.nan)
        for k in ("gamma_N", "packing_seed", "t_end_ms"):
            r.setdefault(k, math.nan)
        r.setdefault("status", "")
        r["campaign"], r["columns"], r["ensemble"] = folder, table.dtype.names, None
        try:
            r["run"] = camp.run(r["point"])
            r["series"] = r["run"].series
        except (FileNotFoundError, KeyError):
            r["run"], r["series"] = None, None
        rows.append(r)
    return rows


def drawable(every):
    """The rows that can be drawn: a series and a run.json (a point that has not started has no resolved P)."""
    return [r for r in every if r["series"] is not None and not math.isnan(r["P_MPa"])]


def same_point(a, b):
    return all(math.isclose(a[k], b[k], rel_tol=1e-9, abs_tol=0.0) for k in SAME)


def seed(r):
    """The member's packing seed: campaign.csv's packing_seed, else its run's resolved packing.seed."""
    if not math.isnan(r["packing_seed"]) or r["run"] is None:
        return r["packing_seed"]
    try:
        return float(r["run"].value("packing.seed"))
    except (KeyError, TypeError, ValueError):
        return math.nan


def attach_members(rows, member_rows):
    """Each row of `rows` (DIR's) whose P, V and gamma a row of `member_rows` (the member folders') has gets
    r["ensemble"]: itself then those rows, and r["counted"]: the finished ones among them. Returns the member
    rows that match no row of DIR."""
    lone = []
    for m in member_rows:
        mains = [r for r in rows if same_point(r, m)]
        if not mains:
            lone.append(m)
            continue
        for r in mains:
            if r["ensemble"] is None:
                r["ensemble"] = [r]
            r["ensemble"].append(m)
    for r in rows:
        if r["ensemble"] is not None:
            r["counted"] = [m for m in r["ensemble"] if m["status"] == "finished"]
    return lone


def spread(r):
    """The finished members of r's ensemble when there are two or more (drawn with a bar or a band), else None."""
    counted = r.get("counted") if r.get("ensemble") else None
    return counted if counted and len(counted) >= 2 else None


def ensemble_stats(values):
    """(mean, min, max, n) of the values that are not NaN; NaNs and n = 0 when none is."""
    v = np.array([x for x in values if not math.isnan(x)], dtype=float)
    if not len(v):
        return math.nan, math.nan, math.nan, 0
    return float(v.mean()), float(v.min()), float(v.max()), len(v)


def point_value(r, key, transform=lambda v: v):
    """What a point is drawn at: (value, min, max, n), the mean and min-max of transform(member[key]) over its
    finished members where it has two or more, else (transform(r[key]), nan, nan, 1)."""
    counted = spread(r)
    if counted is None:
        return transform(r[key]), math.nan, math.nan, 1
    return ensemble_stats([transform(m[key]) for m in counted])


def band_on_grid(t, curves):
    """The min and max over `curves` ((t_i, v_i) each, t_i increasing) interpolated linearly on the times of
    `t` that every curve covers: (t there, min, max). NaN values of a curve are left out of the min and max
    there (NaN where every curve is NaN)."""
    t = np.asarray(t, dtype=float)
    lo_t = max(float(ti[0]) for ti, _ in curves)
    hi_t = min(float(ti[-1]) for ti, _ in curves)
    tol = 1e-9 * max(abs(lo_t), abs(hi_t), 1e-300)
    grid = t[(t >= lo_t - tol) & (t <= hi_t + tol)]
    values = np.array([np.interp(grid, np.asarray(ti, dtype=float), np.asarray(vi, dtype=float))
                       for ti, vi in curves])
    return grid, np.fmin.reduce(values, axis=0), np.fmax.reduce(values, axis=0)


def member_curve(r, key, running=None):
    """(t in ms, values) of a member's column, as drawn: mu's running mean over `running` ms first."""
    s = r["series"]
    t, v = s["t"] * 1e3, s[key]
    if running:
        t, v = ro.running_mean(t, v, running)
    return np.asarray(t), np.asarray(v)


def ensemble_band(r, key, running=None):
    """(t, min, max) over r's finished members on r's own times (band_on_grid), None when r has no spread or a
    member lacks the column."""
    counted = spread(r)
    if counted is None or r["series"] is None or key not in r["series"]:
        return None
    if any(m["series"] is None or key not in m["series"] or len(m["series"]) < 2 for m in counted):
        return None
    t, _ = member_curve(r, key, running)
    return band_on_grid(t, [member_curve(m, key, running) for m in counted])


def mu_window(rows):
    """Fig. 7's running mean (ms): run_overview.running_window of the longest run (0.25 ms at 10 ms)."""
    ends = [float(r["series"]["t"][-1]) * 1e3 for r in rows if r["series"] is not None and len(r["series"]["t"])]
    return ro.running_window(max(ends, default=0.0))


def couples(rows):
    """The (P, V) couples, highest P first (as the paper lists them: 10/1 ... 1/10)."""
    return sorted({(r["P_MPa"], r["V_m_s"]) for r in rows}, key=lambda c: -c[0])


def couple_label(c):
    return "P = %g MPa, V = %g m/s" % c


def eta_axis(ax, rows):
    """A log eta axis; eta = 0 sits a decade below the smallest non-zero eta."""
    nz = [r["eta"] for r in rows if r["eta"] > 0]
    zero = (min(nz) / 10.0) if nz else 1e-3
    ax.set_xscale("log")
    ax.set_xlabel("eta [-]  (leftmost: eta = 0)")
    ax.axvline(zero * 3.16, color="0.8", lw=0.8, ls=":")
    return zero


def by_couple(rows):
    for c in couples(rows):
        pts = sorted([r for r in rows if (r["P_MPa"], r["V_m_s"]) == c], key=lambda r: r["eta"])
        yield c, pts


def ensemble_legend(ax, rows):
    """A legend entry for the bars, when a point has some: what they are."""
    ns = sorted({len(spread(r)) for r in rows if spread(r)})
    if ns:
        ax.errorbar([], [], yerr=[], fmt="s", color="0.3", mfc="none", capsize=3,
                    label="mean of %s seeds (finished), bar: min - max" % "/".join(map(str, ns)))


def error_bars(values):
    """The bars' lengths below and above their values, from point_value's (value, min, max, n)."""
    return np.nan_to_num([[v - lo for v, lo, _, _ in values], [hi - v for v, _, hi, _ in values]])


def against_eta(rows, key, ylabel, title, out, transform=lambda v: v):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    zero = eta_axis(ax, rows)
    for c, pts in by_couple(rows):
        x = [r["eta"] if r["eta"] > 0 else zero for r in pts]
        values = [point_value(r, key, transform) for r in pts]
        (line,) = ax.plot(x, [v[0] for v in values], "o-", label=couple_label(c))
        ens = [k for k, r in enumerate(pts) if spread(r)]
        if ens:
            ax.errorbar([x[k] for k in ens], [values[k][0] for k in ens], yerr=error_bars([values[k] for k in ens]),
                        fmt="s", color=line.get_color(), mfc="none", capsize=3)
    ensemble_legend(ax, rows)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def against_time(rows, key, ylabel, title, out, running=None):
    cs = list(by_couple(rows))
    fig, axes = plt.subplots(1, len(cs), figsize=(4.2 * len(cs), 3.8), sharey=True, squeeze=False)
    cmap = matplotlib.colormaps["viridis"]
    banded = set()
    late = []  # the values drawn after the running-in (the y range when a running mean is drawn)
    for ax, (c, pts) in zip(axes[0], cs):
        for k, r in enumerate(pts):
            s = r["series"]
            if s is None or key not in s:
                continue
            t, v = s["t"] * 1e3, s[key]
            if running:
                t, v = ro.running_mean(t, v, running)
                late.append(ro.after_running_in(t, v, running))
            color = cmap(k / max(1, len(pts) - 1))
            ax.plot(t, v, lw=0.9, color=color, label="eta = %.3g" % r["eta"])
            b = ensemble_band(r, key, running)
            if b is not None:
                ax.fill_between(b[0], b[1], b[2], color=color, alpha=0.3, lw=0,
                                label="eta = %.3g: min - max of %d seeds" % (r["eta"], len(spread(r))))
                banded.add(id(ax))
        ax.set_title(couple_label(c), fontsize=9)
        ax.set_xlabel("t [ms]")
        ax.grid(alpha=0.3)
    late = np.concatenate(late) if late else np.array([])
    if late.size:  # the running-in's spike is left above the frame
        ro.frame_to(axes[0][0], late)
        ylabel += " (first %.3g ms clipped)" % ro.running_in(running)
    axes[0][0].set_ylabel(ylabel)
    axes[0][-1].legend(fontsize=7)
    for ax in axes[0][:-1]:
        if id(ax) in banded:  # (a panel with a band says what it is)
            ax.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def scatter(rows, xkey, ykey, xlabel, ylabel, title, out, xform=lambda v: v):
    fig, ax = plt.subplots(figsize=(6.0, 4.4))
    for c, pts in by_couple(rows):
        xs = [point_value(r, xkey, xform) for r in pts]
        ys = [point_value(r, ykey) for r in pts]
        (line,) = ax.plot([v[0] for v in xs], [v[0] for v in ys], "o", label=couple_label(c))
        ens = [k for k, r in enumerate(pts) if spread(r)]
        if ens:
            bx, by = [xs[k] for k in ens], [ys[k] for k in ens]
            ax.errorbar([v[0] for v in bx], [v[0] for v in by], xerr=error_bars(bx), yerr=error_bars(by), fmt="s",
                        color=line.get_color(), mfc="none", capsize=3)
    ensemble_legend(ax, rows)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def h3c_band(rows, out, window):
    """Fig. 13. H_3c is measured in bins of one d, so it flickers between two bins: each run's running mean
    over `window` ms (mu_window, as Fig. 7's: 0.25 ms at 10 ms) is drawn."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for c, pts in by_couple(rows):
        series = [r["series"] for r in pts if r["series"] is not None and "H_3c_over_h" in r["series"]]
        if not series:
            continue
        n = min(len(s["t"]) for s in series)
        t = series[0]["t"][:n] * 1e3
        h = np.array([ro.running_mean(s["t"][:n] * 1e3, s["H_3c_over_h"][:n], window)[1] for s in series])
        m, sd = h.mean(axis=0), h.std(axis=0)
        (line,) = ax.plot(t, m, label=couple_label(c) + " (%d eta)" % len(series))
        ax.fill_between(t, m - sd, m + sd, color=line.get_color(), alpha=0.2, lw=0)
        for r in pts:  # an ensemble's point: its run, and the min - max of its members (hatched)
            b = ensemble_band(r, "H_3c_over_h", window)
            if b is None:
                continue
            ax.plot(*member_curve(r, "H_3c_over_h", window), lw=0.8, ls="--", color=line.get_color(),
                    label="eta = %.3g: %s, hatched: min - max of %d seeds" % (r["eta"], r["point"], len(spread(r))))
            ax.fill_between(b[0], b[1], b[2], facecolor="none", edgecolor=line.get_color(), hatch="///", lw=0,
                            alpha=0.6)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("H_3c / h [-] (mean over %.3g ms), mean over eta +- std" % window)
    ax.set_title("Fig. 13: third-body thickness against time")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def snapshot(rows, name, out):
    if name:
        pick = [r for r in rows if r["point"] == name]
        if not pick:
            sys.exit("campaign_figures: no point %s in the campaign" % name)
        r = pick[0]
    else:
        top = max(r["P_MPa"] for r in rows)
        r = min([r for r in rows if r["P_MPa"] == top], key=lambda r: r["beta_final"])
    if not r["run"].snapshot_files:
        print("campaign_figures: %s has no snapshot; no Fig. 6" % r["point"])
        return
    snap = r["run"].snapshot(-1)
    panels = ro.snapshot_panel_names(snap, ("damage", "temperature")) or ["speed"]  # (a campaign without bonds)
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 5.2), squeeze=False)
    ro.snapshot_panels(axes[0], snap, r["run"].value("thermal.T0", 300.0), panels)
    fig.suptitle("Fig. 6: %s (eta = %.3g)" % (r["point"], r["eta"]))
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def member_name(r):
    return "%s/%s" % (os.path.basename(os.path.normpath(r["campaign"])), r["point"])


def ensemble_table(r):
    """The markdown table of r's ensemble (r["ensemble"]: r then its members): a line a member, then the mean and
    the min - max of each column over the finished members."""
    cells = lambda v, fmt: "" if math.isnan(v) else fmt % v  # noqa: E731
    head = ["member", "seed", "status", "t_end [ms]"] + [h for _, h, _ in TABLE]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for m in r["ensemble"]:
        first = [member_name(m), cells(seed(m), "%.0f"), m["status"], cells(m["t_end_ms"], "%.4g")]
        lines.append("| " + " | ".join(first + [cells(m[k], fmt) for k, _, fmt in TABLE]) + " |")
    counted = r["counted"]
    stats = [ensemble_stats([m[k] for m in counted]) for k, _, _ in TABLE]
    t_end = ensemble_stats([m["t_end_ms"] for m in counted])
    lines.append("| " + " | ".join(["**mean** (%d finished)" % len(counted), "", "", cells(t_end[0], "%.4g")] +
                                   [cells(st[0], fmt) for st, (_, _, fmt) in zip(stats, TABLE)]) + " |")
    span = lambda st, fmt: "" if st[3] == 0 else "%s to %s" % (fmt % st[1], fmt % st[2])  # noqa: E731
    lines.append("| " + " | ".join(["**min to max**", "", "", span(t_end, "%.4g")] +
                                   [span(st, fmt) for st, (_, _, fmt) in zip(stats, TABLE)]) + " |")
    return "\n".join(lines) + "\n"


def write_table(rows, path):
    """FILE.md: a section a point of DIR with members, its table (ensemble_table)."""
    ens = [r for r in rows if r["ensemble"] is not None]
    text = ["# Ensembles of %s\n" % rows[0]["campaign"] if rows else "# Ensembles\n",
            "Members: the points with the same P, V and gamma as a point of the campaign (any packing seed); the mean "
            "and min - max are over the finished members. mu and I: the mean of the series' rows with t >= 2 ms "
            "(campaign.csv's mu_mean_2ms, I_mean_2ms; I's NaN rows, before any third body, left out); beta and "
            "H_3c/h at 2 ms: the last row with t <= 2 ms; at end: the last row; wall time: the preparation and the "
            "shear.\n"]
    if not ens:
        text.append("No point of the campaign has a member.\n")
    for r in ens:
        text.append("## P = %g MPa, V = %g m/s, gamma = %g N (eta = %.3g)\n" % (r["P_MPa"], r["V_m_s"], r["gamma_N"],
                                                                            r["eta"]))
        text.append(ensemble_table(r))
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write("\n".join(text))


def members_of(folders, rows):
    """The member folders' drawable rows, attached to DIR's rows (attach_members); what is left out is said."""
    member_rows = []
    for folder in folders:
        if not os.path.isdir(folder):
            sys.exit("campaign_figures: --members %s: no such folder" % folder)
        if rows and os.path.samefile(folder, rows[0]["campaign"]):
            sys.exit("campaign_figures: --members %s is the campaign itself" % folder)
        try:
            every = load(folder)
        except (FileNotFoundError, ValueError) as e:
            sys.exit("campaign_figures: --members: %s" % e)
        usable = drawable(every)
        if len(usable) < len(every):
            print("campaign_figures: %s: %d of %d points left out (not run, or no run.json yet)"
                  % (folder, len(every) - len(usable), len(every)))
        member_rows += usable
    for m in attach_members(rows, member_rows):
        print("campaign_figures: %s: no point of the campaign with its P, V and gamma; left out" % member_name(m))
    for r in rows:
        if r["ensemble"] is None:
            continue
        left = [m for m in r["ensemble"] if not any(m is c for c in r["counted"])]
        if left:
            print("campaign_figures: %s: %s not finished, out of its ensemble's statistics"
                  % (r["point"], ", ".join("%s (%s)" % (member_name(m), m["status"]) for m in left)))
        seeds = [seed(m) for m in r["counted"] if not math.isnan(seed(m))]
        if len(set(seeds)) < len(seeds):
            print("campaign_figures: %s: finished members with the same packing seed (%s): the same sample twice?"
                  % (r["point"], ", ".join("%g" % x for x in seeds)))
        ends = [m["t_end_ms"] for m in r["counted"]]
        if ends and max(ends) > 1.01 * min(ends):
            print("campaign_figures: %s: its members end at different times (%s ms): their values at the end differ "
                  "by that too" % (r["point"], ", ".join("%g" % x for x in ends)))
        lacking = sorted({k for m in r["ensemble"] for k, _, _ in TABLE if k not in m["columns"]})
        if lacking:
            print("campaign_figures: %s: campaign.csv of a member has no %s (collect it again)"
                  % (r["point"], ", ".join(lacking)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--out", help="folder of the PNGs (default DIR/figures)")
    ap.add_argument("--point", help="the point of Fig. 6 (default: the most damaged at the highest P)")
    ap.add_argument("--members", nargs="+", default=[], metavar="DIR2",
                    help="campaign folders (collected) whose points are members of DIR's point of their P, V, gamma")
    ap.add_argument("--table", metavar="FILE.md", help="write the ensembles' table (needs --members)")
    ap.add_argument("--finished", action="store_true",
                    help="draw DIR's finished points only (a campaign in progress: no partial run in the figures)")
    a = ap.parse_args()
    if a.table and not a.members:
        ap.error("--table is the table of the ensembles: it needs --members")
    every = load(a.dir)
    # a point that has not finished has no run.json yet, so no resolved P and V: left out, and said
    rows = drawable(every)
    if a.finished:
        rows = [r for r in rows if r["status"] == "finished"]
    if len(rows) < len(every):
        print("campaign_figures: %d of %d points left out (%s)" % (
            len(every) - len(rows), len(every), "not finished" if a.finished else "not run, or no run.json yet"))
    if not rows:
        sys.exit("campaign_figures: no point of %s has a series yet" % a.dir)
    if a.members:
        members_of(a.members, rows)
    if a.table:
        write_table(rows, a.table)
        print("campaign_figures: the ensembles' table -> %s" % a.table)
    out = a.out or os.path.join(a.dir, "figures")
    os.makedirs(out, exist_ok=True)
    p = lambda n: os.path.join(out, n)  # noqa: E731
    snapshot(rows, a.point, p("fig06_snapshot.png"))
    window = mu_window(rows)
    against_time(rows, "mu", "mu [-], mean over %.3g ms" % window, "Fig. 7: friction against time", p("fig07_mu.png"),
                 window)
    against_time(rows, "beta", "global beta [-]", "Fig. 8: damage against time", p("fig08_beta.png"))
    against_time(rows, "T_uw_minus_T_lw", "T_uw - T_lw [K]", "Fig. 9: wall temperature difference",
                 p("fig09_dT_walls.png"))
    scatter(rows, "beta_final", "dT_max_final_K", "1 - beta [-]", "dT_max [K]", "Fig. 10: dT_max against damage",
            p("fig10_dTmax_damage.png"), lambda v: 1.0 - v)
    scatter(rows, "mu_mean", "dT_max_final_K", "mean mu [-]", "dT_max [K]", "Fig. 11: dT_max against friction",
            p("fig11_dTmax_mu.png"))
    against_eta(rows, "mu_mean", "mean mu [-] (campaign.csv window)", "Fig. 12: friction against eta",
                p("fig12_mu_eta.png"))
    h3c_band(rows, p("fig13_H3c_time.png"), window)
    against_eta(rows, "H3c_h_end", "H_3c / h at the end [-]", "Fig. 14: third-body thickness against eta",
                p("fig14_H3c_eta.png"))
    against_eta(rows, "beta_final", "1 - beta at the end [-]", "Fig. 15: damage against eta",
                p("fig15_damage_eta.png"), lambda v: 1.0 - v)
    against_eta(rows, "dT_max_final_K", "dT_max at the end [K]", "Fig. 16: temperature rise against eta",
                p("fig16_dTmax_eta.png"))
    print("campaign_figures: %d points -> %s" % (len(rows), out))


if __name__ == "__main__":
    main()
