#!/usr/bin/python3
"""The parameter study's numbers against the paper's statements (§5.3-5.4), from a collected campaign.

    scripts/paper_statements.py DIR [--md FILE.md]

DIR is a campaign folder of decks/sweeps/paper.yaml (the four (P, V) couples crossed with gamma), collected
(scripts/campaign collect DIR). Only its finished points count. Prints markdown:

- per couple, the points with eta <= 0.1 as one group (min - max) and each point above 0.1 alone: mean mu
  and I over t >= 2 ms, beta and H_3c/h at 2 ms and at the end, dT_max and T_uw - T_lw at the end, wall time;
- the damage rate d(1 - beta)/dt in the windows of scripts/paper_study.py around 2 ms, each group's median;
- mu in the running-in (0-0.1 ms), over 1-3 ms (after its fall) and over the last 2 ms (falling, then
  rising?);
- the orderings the paper states across couples (Figs. 12, 15, 16), by the eta <= 0.1 group's mean, and
  rank correlations: mu against I over every point; dT_max against 1 - beta over the points, and within
  each run over time; dT_max against eta within each couple.
Numbers, not verdicts: docs/paper-reproduction.md says what they mean.
"""
import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_figures as cf  # noqa: E402
import paper_study as ps  # noqa: E402

LOW = 0.1  # the paper's threshold of eta
# campaign.csv's columns in the per-couple table: column, heading, format
COLUMNS = [("mu_mean_2ms", "mu, t >= 2 ms", "%.3f"), ("I_mean_2ms", "I, t >= 2 ms", "%.3g"),
           ("beta_2ms", "beta 2 ms", "%.3f"), ("beta_final", "beta end", "%.3f"),
           ("H3c_h_2ms", "H_3c/h 2 ms", "%.3f"), ("H3c_h_end", "H_3c/h end", "%.3f"),
           ("dT_max_final_K", "dT_max end [K]", "%.1f"), ("T_uw_minus_T_lw_final_K", "T_uw - T_lw end [K]", "%.2f"),
           ("wall_time_s", "wall [min]", "%.0f")]


def is_low(r):
    """eta at most the paper's threshold (to a relative 1e-6: gamma / (P d L_z) is not exactly 0.1)."""
    return r["eta"] <= LOW * (1 + 1e-6)


def groups(pts):
    """A couple's points as (label, points): eta <= 0.1 together, each larger eta alone."""
    low = [r for r in pts if is_low(r)]
    out = [("eta <= %g (%d)" % (LOW, len(low)), low)] if low else []
    return out + [("eta = %.2g" % r["eta"], [r]) for r in pts if not is_low(r)]


def span(values, fmt):
    v = [x for x in values if not math.isnan(x)]
    if not v:
        return "-"
    lo, hi = min(v), max(v)
    return fmt % lo if fmt % lo == fmt % hi else (fmt % lo) + " - " + (fmt % hi)


def mu_course(r):
    """(mu over 0-0.1 ms, over 1-3 ms, over the last 2 ms, the last over the 1-3 ms one) of r's run."""
    s = r["series"]
    t, mu = s["t"] * 1e3, s["mu"]
    end = float(t[-1])
    mid, late = ps.window_mean(t, mu, 1.0, 3.0), ps.window_mean(t, mu, end - 2.0, end)
    return ps.window_mean(t, mu, 0.0, 0.1), mid, late, late / mid


def rank_corr(a, b):
    return ps.spearman(np.asarray(a, dtype=float), np.asarray(b, dtype=float))


def report(rows):
    out = []
    cs = [(c, pts) for c, pts in cf.by_couple(rows)]
    out += ["**Per couple** (eta <= 0.1 as one group: min - max over its points; wall time of the shear and the "
            "preparation)", "",
            "| couple | eta | " + " | ".join(h for _, h, _ in COLUMNS) + " |", "|---|---|" + "---|" * len(COLUMNS)]
    for c, pts in cs:
        for label, g in groups(pts):
            cells = []
            for k, _, f in COLUMNS:
                vals = [r[k] / 60.0 if k == "wall_time_s" else r[k] for r in g]
                cells.append(span(vals, f))
            out.append(f"| {c[0]:g} MPa, {c[1]:g} m/s | {label} | " + " | ".join(cells) + " |")
    out += ["", "**The damage rate** d(1 - beta)/dt [1/ms], the median of each group", "",
            "| couple | eta | " + " | ".join("%g-%g ms" % w for w in ps.RATE_WINDOWS) + " |",
            "|---|---|" + "---|" * len(ps.RATE_WINDOWS)]
    for c, pts in cs:
        for label, g in groups(pts):
            rates = []
            for a, b in ps.RATE_WINDOWS:
                v = [ps.window_rate(r["series"]["t"] * 1e3, 1.0 - r["series"]["beta"], a, b) for r in g]
                v = [x for x in v if not math.isnan(x)]
                rates.append("%.2g" % float(np.median(v)) if v else "-")
            out.append(f"| {c[0]:g} MPa, {c[1]:g} m/s | {label} | " + " | ".join(rates) + " |")
    out += ["", "**mu's course**: its mean over 0-0.1 ms, over 1-3 ms and over the last 2 ms, and the last over "
            "the 1-3 ms one (min - max over the group)", "",
            "| couple | eta | 0-0.1 ms | 1-3 ms | last 2 ms | last / 1-3 ms |", "|---|---|---|---|---|---|"]
    for c, pts in cs:
        for label, g in groups(pts):
            courses = [mu_course(r) for r in g]
            out.append(f"| {c[0]:g} MPa, {c[1]:g} m/s | {label} | " +
                       " | ".join(span([x[k] for x in courses], "%.3f") for k in range(4)) + " |")

    out += ["", "**Across the couples** (the eta <= 0.1 group's mean, highest P first)", ""]
    lows = [(c, [r for r in pts if is_low(r)]) for c, pts in cs]
    for k, what in (("mu_mean_2ms", "mu, t >= 2 ms"), ("beta_final", "1 - beta at the end"),
                    ("dT_max_final_K", "dT_max at the end [K]"), ("H3c_h_end", "H_3c/h at the end"),
                    ("I_mean_2ms", "I, t >= 2 ms")):
        vals = []
        for c, g in lows:
            v = [1.0 - r[k] if k == "beta_final" else r[k] for r in g]
            v = [x for x in v if not math.isnan(x)]
            vals.append("(%g, %g): %.3g" % (c[0], c[1], float(np.mean(v))) if v else "(%g, %g): -" % c)
        out.append(f"- {what}: " + ", ".join(vals))
    every = [r for _, pts in cs for r in pts]
    out.append("- rank correlation over the %d points: mu with I %.2f; final dT_max with final 1 - beta %.2f; "
               "final dT_max with mean mu %.2f" % (
                   len(every), rank_corr([r["mu_mean_2ms"] for r in every], [r["I_mean_2ms"] for r in every]),
                   rank_corr([r["dT_max_final_K"] for r in every], [1.0 - r["beta_final"] for r in every]),
                   rank_corr([r["dT_max_final_K"] for r in every], [r["mu_mean_2ms"] for r in every])))
    within = [ps.spearman(1.0 - r["series"]["beta"], r["series"]["dT_max"]) for r in every
              if "dT_max" in r["series"]]
    if within:
        out.append("- rank correlation of dT_max with 1 - beta over time within each run: %.2f - %.2f"
                   % (min(within), max(within)))
    for c, pts in cs:
        out.append("- (%g, %g): rank correlation of final dT_max with eta %.2f, of mean mu with eta %.2f, "
                   "of final 1 - beta with eta %.2f" % (
                       c[0], c[1], rank_corr([r["eta"] for r in pts], [r["dT_max_final_K"] for r in pts]),
                       rank_corr([r["eta"] for r in pts], [r["mu_mean_2ms"] for r in pts]),
                       rank_corr([r["eta"] for r in pts], [1.0 - r["beta_final"] for r in pts])))
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--md", help="also write the markdown to this file")
    a = ap.parse_args()
    rows = [r for r in cf.drawable(cf.load(a.dir)) if r["status"] == "finished"]
    if not rows:
        sys.exit("paper_statements: no finished point in %s (scripts/campaign collect it first)" % a.dir)
    text = report(rows)
    sys.stdout.write(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
