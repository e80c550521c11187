#!/usr/bin/python3
"""The figures of the paper's §5 from a campaign (a folder of `tribosim sweep` with its campaign.csv).

    scripts/campaign_figures.py DIR [--out FIGDIR] [--point NAME]

Reads DIR/campaign.csv (scripts/campaign collect DIR) and each point's series.csv; writes into FIGDIR
(default DIR/figures) one PNG a figure, with the paper's axes:
  fig06_snapshot.png   a late snapshot coloured by beta_i and by T (the point --point, default: the most
                       damaged point at the highest P)
  fig07_mu.png, fig08_beta.png, fig09_dT_walls.png
                       mu (running mean over 0.01 ms), global beta and T_uw - T_lw against time, a curve per
                       eta, a panel per (P, V)
  fig10_dTmax_damage.png  final dT_max against 1 - beta      fig11_dTmax_mu.png  final dT_max against mean mu
  fig12_mu_eta.png, fig14_H3c_eta.png, fig15_damage_eta.png, fig16_dTmax_eta.png
                       mean mu, final H_3c/h, final 1 - beta, final dT_max against eta, a curve per (P, V)
  fig13_H3c_time.png   H_3c/h against time: the mean over the eta of each (P, V), with its standard deviation
eta = 0 is drawn at the left end of the log axis (marked "0").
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


def load(folder):
    """campaign.csv's rows as dicts (numbers as floats, NaN where empty), each with its point's "run"
    (a tribosim.Run, None while not run) and "series" (None without a series.csv)."""
    camp = tribosim.load_campaign(folder)
    table = camp.results
    rows = []
    for rec in table:
        r = {k: (str(v) if isinstance(v, str) else float(v)) for k, v in zip(table.dtype.names, rec)}
        for k in ("P_MPa", "V_m_s", "eta", "beta_final", "mu_mean", "dT_max_final_K", "H3c_h_end"):
            r.setdefault(k, math.nan)
        try:
            r["run"] = camp.run(r["point"])
            r["series"] = r["run"].series
        except (FileNotFoundError, KeyError):
            r["run"], r["series"] = None, None
        rows.append(r)
    return rows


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


def against_eta(rows, key, ylabel, title, out, transform=lambda v: v):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    zero = eta_axis(ax, rows)
    for c, pts in by_couple(rows):
        x = [r["eta"] if r["eta"] > 0 else zero for r in pts]
        y = [transform(r[key]) for r in pts]
        ax.plot(x, y, "o-", label=couple_label(c))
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
    for ax, (c, pts) in zip(axes[0], cs):
        for k, r in enumerate(pts):
            s = r["series"]
            if s is None or key not in s:
                continue
            t, v = s["t"] * 1e3, s[key]
            if running:
                t, v = ro.running_mean(t, v, running)
            ax.plot(t, v, lw=0.9, color=cmap(k / max(1, len(pts) - 1)), label="eta = %.3g" % r["eta"])
        ax.set_title(couple_label(c), fontsize=9)
        ax.set_xlabel("t [ms]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    axes[0][-1].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def scatter(rows, xkey, ykey, xlabel, ylabel, title, out, xform=lambda v: v):
    fig, ax = plt.subplots(figsize=(6.0, 4.4))
    for c, pts in by_couple(rows):
        ax.plot([xform(r[xkey]) for r in pts], [r[ykey] for r in pts], "o", label=couple_label(c))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def h3c_band(rows, out):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for c, pts in by_couple(rows):
        series = [r["series"] for r in pts if r["series"] is not None and "H_3c_over_h" in r["series"]]
        if not series:
            continue
        n = min(len(s["t"]) for s in series)
        t = series[0]["t"][:n] * 1e3
        h = np.array([s["H_3c_over_h"][:n] for s in series])
        m, sd = h.mean(axis=0), h.std(axis=0)
        (line,) = ax.plot(t, m, label=couple_label(c) + " (%d eta)" % len(series))
        ax.fill_between(t, m - sd, m + sd, color=line.get_color(), alpha=0.2, lw=0)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("H_3c / h [-], mean over eta +- std")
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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--out", help="folder of the PNGs (default DIR/figures)")
    ap.add_argument("--point", help="the point of Fig. 6 (default: the most damaged at the highest P)")
    a = ap.parse_args()
    every = load(a.dir)
    # a point that has not finished has no run.json yet, so no resolved P and V: left out, and said
    rows = [r for r in every if r["series"] is not None and not math.isnan(r["P_MPa"])]
    if len(rows) < len(every):
        print("campaign_figures: %d of %d points left out (not run, or no run.json yet)" % (len(every) - len(rows), len(every)))
    if not rows:
        sys.exit("campaign_figures: no point of %s has a series yet" % a.dir)
    out = a.out or os.path.join(a.dir, "figures")
    os.makedirs(out, exist_ok=True)
    p = lambda n: os.path.join(out, n)  # noqa: E731
    snapshot(rows, a.point, p("fig06_snapshot.png"))
    against_time(rows, "mu", "mu [-], mean over 0.01 ms", "Fig. 7: friction against time", p("fig07_mu.png"), 0.01)
    against_time(rows, "beta", "global beta [-]", "Fig. 8: damage against time", p("fig08_beta.png"))
    against_time(rows, "T_uw_minus_T_lw", "T_uw - T_lw [K]", "Fig. 9: wall temperature difference",
                 p("fig09_dT_walls.png"))
    scatter(rows, "beta_final", "dT_max_final_K", "1 - beta [-]", "dT_max [K]", "Fig. 10: dT_max against damage",
            p("fig10_dTmax_damage.png"), lambda v: 1.0 - v)
    scatter(rows, "mu_mean", "dT_max_final_K", "mean mu [-]", "dT_max [K]", "Fig. 11: dT_max against friction",
            p("fig11_dTmax_mu.png"))
    against_eta(rows, "mu_mean", "mean mu [-] (campaign.csv window)", "Fig. 12: friction against eta",
                p("fig12_mu_eta.png"))
    h3c_band(rows, p("fig13_H3c_time.png"))
    against_eta(rows, "H3c_h_end", "H_3c / h at the end [-]", "Fig. 14: third-body thickness against eta",
                p("fig14_H3c_eta.png"))
    against_eta(rows, "beta_final", "1 - beta at the end [-]", "Fig. 15: damage against eta",
                p("fig15_damage_eta.png"), lambda v: 1.0 - v)
    against_eta(rows, "dT_max_final_K", "dT_max at the end [K]", "Fig. 16: temperature rise against eta",
                p("fig16_dTmax_eta.png"))
    print("campaign_figures: %d points -> %s" % (len(rows), out))


if __name__ == "__main__":
    main()
