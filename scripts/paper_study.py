#!/usr/bin/python3
"""The study of the paper's experiment (docs/paper-reproduction.md): which model choices reproduce what
Riviere, Renouf and Berthier report in §5.3-5.4, run on the mid-size cell.

    scripts/paper_study.py run    [--out DIR] [--jobs 2] [--only NAME ...] [--deck DECK] [--set K=V ...]
    scripts/paper_study.py report [--out DIR] [--docs docs] [--runs DIR ...]

`run` runs every variant below (or those named by --only, in that order) with build/native/tribosim into
DIR/<name>/, two at a time by default, skipping variants whose run.json says "completed" (so an interrupted
study is resumed by running it again). `report` reads the outputs and writes, for every variant, the
measures (a)-(g) of the paper's statements into DIR/study.csv and as tables into docs/paper-reproduction.md
(between its table markers), and the figures into docs/figures/ (mu, beta, H_3c/h and dT_max against time
per group of variants). --runs adds run folders made elsewhere (the full-size cell) to the table, named by
their folder. `snapshot --run-dir D --png P` draws a run's last snapshot coloured by beta_i and by T.

The measures, with the paper's statement each one tests:
  (a) damage slows down: d(1 - beta)/dt over the last quarter of the run / over [0.1 ms, 0.5 ms] (< 1: slows)
  (b) the third body sits at the moving (lower) wall: the fraction of damaged particles (beta_i < 0.5) in the
      lowest quarter of the cell, last snapshot; H_3c > 0
  (c) H_3c / h at the end (paper: about 4 % at 2 ms, 6 % at 10 ms of its 3 mm cell, i.e. 3.2 and 4.7 mean
      diameters); mean over the last 0.1 ms, and H_3c in mean diameters
  (d) mu falls strongly at first, then rises slowly: mean mu over [0, 0.1] ms, [0.4, 0.8] ms, last quarter
  (e) the inertial number I after 2 ms (paper: 0.001 to 0.1 over the (P, V) couples); mean over the last 0.1 ms
  (f) T_uw - T_lw grows with time (its value at the end, and its slope over the second half); dT_max grows
      with 1 - beta (Spearman rank correlation over the rows)
  (g) heat localizes in the third body: mean T - T0 of third-body particles / of first-body particles
and the state at the paper's times 2, 5 and 10 ms (1 - beta, H_3c in mean diameters over the 0.1 ms before,
dT_max, T_uw - T_lw; none past a run's end), mu over 1-3 ms and the last 2 ms, I after 2 ms, and the upper
wall's largest rise (the interlock's break) and its place at the end.
"""
import argparse
import csv
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_overview as ro  # noqa: E402
import tribosim  # noqa: E402
from tribosim import manage  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXE = os.path.join(ROOT, "build", "native", "tribosim")
DECK = os.path.join(ROOT, "decks", "paper", "cell-medium.yaml")
R_MEAN = 19e-6  # m, the cells' mean particle radius (the bins of H_3c are one mean diameter)


def mu_sets(mu_lower, mu_bonds):
    """Friction of the sample-lower wall law and of the czm laws (damaged bonds mu (1 - beta), broken pairs)."""
    return ["walls.lower.law.mu=%g" % mu_lower, "laws.sample.mu=%g" % mu_bonds, "walls.upper.law.mu=%g" % mu_bonds]


# The variants: name, group, what it tests, --set overrides.
NO_PREP = ["preparation.enabled=false"]
REF = (0.5, 0.0)  # the reference friction couple (mu_lower_wall, mu_bonds) of the single-change variants
REF_NAME = "B_lw0.5_b0"
REF_TEXT = "lower wall mu = 0.5, bonds and third body frictionless"
VARIANTS = []
for mu in (0.0, 0.1, 0.3, 0.4, 0.5, 0.8):
    VARIANTS.append(dict(name="A_mu%g" % mu, group="A", what="prepared; mu = %g on all three laws" % mu,
                         sets=mu_sets(mu, mu)))
for mu in (0.1, 0.3, 0.4, 0.5, 0.8):
    VARIANTS.append(dict(name="B_lw%g_b0" % mu, group="B",
                         what="prepared; sample-lower wall mu = %g, bonds and third body frictionless" % mu,
                         sets=mu_sets(mu, 0.0)))
for mu in (0.1, 0.3, 0.8):
    VARIANTS.append(dict(name="C_lw0.5_b%g" % mu, group="C",
                         what="prepared; sample-lower wall mu = 0.5, bonds and third body mu = %g" % mu,
                         sets=mu_sets(0.5, mu)))
VARIANTS += [
    dict(name="C_lw0_b0.5", group="C", what="prepared; frictionless lower wall, bonds and third body mu = 0.5",
         sets=mu_sets(0.0, 0.5)),
    dict(name="D_noprep_mu0", group="D",
         what="not prepared (the landed deck: random packing bonded where it touches, bond_distance 0.01 r); mu = 0",
         sets=mu_sets(0.0, 0.0) + ["walls.upper.law.bond_distance=0.19 um"] + NO_PREP),
    dict(name="D_noprep_ref", group="D", what="not prepared (as D_noprep_mu0); the reference friction (%s)" % REF_TEXT,
         sets=mu_sets(*REF) + ["walls.upper.law.bond_distance=0.19 um"] + NO_PREP),
    dict(name="E_noprep_ramp", group="E",
         what="not prepared, upper wall bond_distance 0.5 r, pressure ramped over 0.1 ms; the reference friction",
         sets=mu_sets(*REF) + ["walls.upper.y.ramp=0.1 ms"] + NO_PREP),
    dict(name="F_dw10", group="F", what="as %s with d_w x 10 (0.05 r_mean)" % REF_NAME,
         sets=mu_sets(*REF) + ["laws.sample.d_w=0.95 um", "walls.upper.law.d_w=0.95 um",
                               "walls.lower.law.d_w=0.95 um"]),
    dict(name="G_w1000", group="G", what="as %s with w read as 0.1 J/mm^2 (1000 x: sigma_c x 31.6)" % REF_NAME,
         sets=mu_sets(*REF) + ["laws.sample.w=0.1 J/mm^2", "walls.upper.law.w=0.1 J/mm^2"]),
    dict(name="H_lmgc_loss", group="H",
         what="as %s, bonds lost when their gap exceeds the alert distance (0.05 r_mean), as in LMGC90" % REF_NAME,
         sets=mu_sets(*REF) + ["laws.sample.loss_gap=0.95 um", "walls.upper.law.loss_gap=0.95 um"]),
]
for ref_name, ref in ((REF_NAME, REF), ("A_mu0.5", (0.5, 0.5))):
    for seed in (2, 4):  # (seed 3 makes a packing of 998 disks too dense to generate: 0.833)
        VARIANTS.append(dict(name="S_%s_seed%d" % (ref_name, seed), group="S",
                             what="as %s with packing seed %d (another sample)" % (ref_name, seed),
                             sets=mu_sets(*ref) + ["packing.seed=%d" % seed]))
GROUPS = {
    "A": "friction on all three laws (prepared sample)",
    "B": "friction of the sample-lower wall law only",
    "C": "friction of the bonds and third body (lower wall mu = 0.5)",
    "D": "without the preparation stage",
    "E": "without preparation, pressure ramp",
    "F": "attraction distance d_w",
    "G": "reading of w",
    "H": "LMGC90's loss of a bond leaving the alert distance",
    "S": "other samples (packing seeds) of the reference and of A_mu0.5",
    "full": "the full-size cell (decks/paper/cell.yaml) against the mid-size one",
}


def status_of(run_dir):
    try:
        return tribosim.load(run_dir).status or ""
    except (FileNotFoundError, ValueError):
        return ""


def run_variant(v, out, deck, extra_sets, exe=EXE):
    run_dir = os.path.join(out, v["name"])
    if status_of(run_dir) == "completed":
        return v["name"], "kept"
    cmd = [exe, "run", deck, "-o", run_dir, "-q", "--overwrite"]  # (an unfinished earlier attempt is replaced)
    for s in v["sets"] + extra_sets:
        cmd += ["--set", s]
    os.makedirs(run_dir, exist_ok=True)
    with open(os.path.join(run_dir, "command.txt"), "w") as f:
        f.write(" ".join("'%s'" % c if " " in c else c for c in cmd) + "\n")
    with open(os.path.join(run_dir, "log.txt"), "w") as log:
        code = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    return v["name"], "exit %d" % code


# ---------------------------------------------------------------------------------------------------------
# measures


def window_mean(t, v, a, b):
    m = (t >= a) & (t <= b) & np.isfinite(v)
    return float(np.mean(v[m])) if m.any() else float("nan")


def slope(t, v, a, b):
    m = (t >= a) & (t <= b) & np.isfinite(v)
    if m.sum() < 3:
        return float("nan")
    return float(np.polyfit(t[m], v[m], 1)[0])


def covers(t, b):
    """Whether the run's rows t (ms) reach b (a relative 1e-3 short counts)."""
    return len(t) > 0 and t[-1] >= b * (1 - 1e-3)


def window_rate(t, v, a, b):
    """v's slope over the window [a, b] of t, NaN when the run ends before b (a window it does not cover)."""
    return slope(t, v, a, b) if covers(t, b) else float("nan")


def spearman(a, b):
    m = np.isfinite(a) & np.isfinite(b)
    if m.sum() < 3:
        return float("nan")
    ra = np.argsort(np.argsort(a[m])).astype(float)
    rb = np.argsort(np.argsort(b[m])).astype(float)
    if ra.std() == 0 or rb.std() == 0:
        return float("nan")
    return float(np.corrcoef(ra, rb)[0, 1])


def measures(run_dir, T0=None):
    """The measures (a)-(g) of one run folder; T0 (K) defaults to the deck's thermal.T0, else 300 K."""
    run = tribosim.load(run_dir)
    if T0 is None:
        T0 = run.value("thermal.T0", 300.0)
    s = run.series
    t = s["t"] * 1e3  # ms
    T = float(t[-1])
    q = 0.75 * T
    m = {"t_end_ms": T}
    info = run.info
    m["status"] = info.get("status", "")
    m["wall_h"] = info.get("wall_time_s", float("nan")) / 3600.0
    m["sweeps"] = info.get("nlgs", {}).get("mean_sweeps", float("nan"))
    m["capped"] = info.get("nlgs", {}).get("capped_steps", 0)
    D = 1.0 - s["beta"]
    m["beta_end"] = float(s["beta"][-1])
    early = slope(t, D, 0.1, 0.5)
    late = slope(t, D, q, T)
    m["a_rate_early_per_ms"] = early
    m["a_rate_late_per_ms"] = late
    m["a_late_over_early"] = late / early if early > 0 else float("nan")
    # The damage rate in windows either side of 2 ms, where the paper sees its slope change (a run shorter
    # than a window's end has none).
    for a_, b_ in RATE_WINDOWS:
        m[f"a_rate_{a_:g}_{b_:g}"] = window_rate(t, D, a_, b_)
    m["broken"] = float(s["broken_bonds"][-1])
    m["third_body"] = float(s["third_body_particles"][-1])
    m["c_H_over_h_end"] = window_mean(t, s["H_3c_over_h"], T - 0.1, T)
    m["c_H_diameters_end"] = window_mean(t, s["H_3c"], T - 0.1, T) / (2.0 * R_MEAN)
    m["c_H_over_h_1ms"] = window_mean(t, s["H_3c_over_h"], 0.95, 1.05)
    m["d_mu_0_0.1"] = window_mean(t, s["mu"], 0.0, 0.1)
    m["d_mu_0.4_0.8"] = window_mean(t, s["mu"], 0.4, 0.8)
    m["d_mu_last_quarter"] = window_mean(t, s["mu"], q, T)
    m["e_I_end"] = window_mean(t, s["I"], T - 0.1, T)
    # The state at the paper's times (a run that ends before one has none there) and the windows after the
    # running-in of docs/campaign (mu over 1-3 ms and the last 2 ms, I after 2 ms).
    for T_ in STATE_TIMES:
        m[f"a_damage_{T_:g}ms"] = 1.0 - manage.value_at(s, "beta", T_ * 1e-3)
        m[f"c_H_diameters_{T_:g}ms"] = (window_mean(t, s["H_3c"], T_ - 0.1, T_) / (2.0 * R_MEAN)
                                        if covers(t, T_) else float("nan"))
    m["d_mu_1_3"] = window_mean(t, s["mu"], 1.0, 3.0) if covers(t, 3.0) else float("nan")
    m["d_mu_last_2ms"] = window_mean(t, s["mu"], T - 2.0, T) if covers(t, 4.0) else float("nan")
    m["e_I_after_2ms"] = window_mean(t, s["I"], 2.0, T) if covers(t, 2.0) else float("nan")
    if "upper_wall_y" in s:  # the upper wall's largest rise above its start (the interlock's break), and when
        y = s["upper_wall_y"]
        top = int(np.nanargmax(y))
        m["upper_wall_rise_um"] = float(y[top] - y[0]) * 1e6
        m["upper_wall_rise_at_ms"] = float(t[top])
        m["upper_wall_end_um"] = float(y[-1] - y[0]) * 1e6
    if "T_uw_minus_T_lw" in s:
        m["f_Tuw_Tlw_end_K"] = float(s["T_uw_minus_T_lw"][-1])
        m["f_Tuw_Tlw_slope_K_per_ms"] = slope(t, s["T_uw_minus_T_lw"], T / 2, T)
        m["f_dTmax_end_K"] = float(s["dT_max"][-1])
        # (meaningless while nothing is damaged)
        m["f_corr_dTmax_damage"] = spearman(D, s["dT_max"]) if D[-1] > 1e-3 else float("nan")
        for T_ in STATE_TIMES:
            m[f"f_dTmax_{T_:g}ms"] = manage.value_at(s, "dT_max", T_ * 1e-3)
            m[f"f_Tuw_Tlw_{T_:g}ms"] = manage.value_at(s, "T_uw_minus_T_lw", T_ * 1e-3)
    m["energy_residual_max"] = float(np.nanmax(np.abs(s["energy_residual"])))
    if run.snapshot_files:
        snap = run.snapshot(-1)
        kind, y, beta_i = snap["kind"], snap["y"], snap["beta_i"]
        walls = kind == 2
        y_lo = y[walls].min()
        y_hi = y[walls].max()
        bonded = (kind == 1) | ((kind == 0) & (beta_i > 0))  # kind 0 with beta_i = 0 was never bonded
        damaged = bonded & (beta_i < 0.5)
        m["damaged_particles"] = int(damaged.sum())
        low = y < y_lo + 0.25 * (y_hi - y_lo)
        m["b_damaged_in_lowest_quarter"] = float((damaged & low).sum() / damaged.sum()) if damaged.any() else float("nan")
        if "T" in snap:
            dT = snap["T"][: kind.size] - T0
            third, first = kind == 1, kind == 0
            m["g_dT_third_over_first"] = (float(dT[third].mean() / dT[first].mean())
                                          if third.any() and dT[first].mean() > 0 else float("nan"))
            hottest = np.argmax(np.where(walls, -np.inf, dT))
            m["g_hottest_height_over_h"] = float((y[hottest] - y_lo) / (y_hi - y_lo))
    return m


# The times (ms) the state is reported at: the paper's 2 and 10 ms (H_3c in (c)) and 5 ms between them.
STATE_TIMES = (2.0, 5.0, 10.0)

# The windows (ms) of the damage rate d(1 - beta)/dt: the running-in, up to 2 ms, after it.
RATE_WINDOWS = ((0.1, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 5.0), (5.0, 10.0))

TABLES = {  # column, header, format
    "mechanics": [
        ("t_end_ms", "t [ms]", "%.2f"), ("beta_end", "beta", "%.4f"), ("third_body", "third-body particles", "%.0f"),
        ("a_late_over_early", "(a) late / early damage rate", "%.2f"),
        ("b_damaged_in_lowest_quarter", "(b) damaged in lowest 1/4", "%.2f"),
        ("c_H_over_h_1ms", "(c) H_3c/h 1 ms", "%.3f"), ("c_H_over_h_end", "(c) H_3c/h end", "%.3f"),
        ("c_H_diameters_end", "(c) H_3c end [d]", "%.1f"),
        ("d_mu_0_0.1", "(d) mu 0-0.1 ms", "%.3f"), ("d_mu_0.4_0.8", "(d) mu 0.4-0.8 ms", "%.3f"),
        ("d_mu_last_quarter", "(d) mu last 1/4", "%.3f"), ("e_I_end", "(e) I end", "%.3g"),
    ],
    "damage rate d(1 - beta)/dt [1/ms]": [
        (f"a_rate_{a_:g}_{b_:g}", f"(a) {a_:g}-{b_:g} ms", "%.2g") for a_, b_ in RATE_WINDOWS
    ],
    "state at 2, 5, 10 ms": [
        (f"a_damage_{T_:g}ms", f"(a) 1-beta {T_:g} ms", "%.3f") for T_ in STATE_TIMES
    ] + [(f"c_H_diameters_{T_:g}ms", f"(c) H_3c {T_:g} ms [d]", "%.1f") for T_ in STATE_TIMES
         ] + [(f"f_dTmax_{T_:g}ms", f"(f) dT_max {T_:g} ms [K]", "%.1f") for T_ in STATE_TIMES
              ] + [(f"f_Tuw_Tlw_{T_:g}ms", f"(f) T_uw-T_lw {T_:g} ms [K]", "%.2f") for T_ in STATE_TIMES],
    "after the running-in": [
        ("d_mu_1_3", "(d) mu 1-3 ms", "%.3f"), ("d_mu_last_2ms", "(d) mu last 2 ms", "%.3f"),
        ("e_I_after_2ms", "(e) I, t >= 2 ms", "%.2g"), ("upper_wall_rise_um", "upper wall's top rise [um]", "%.0f"),
        ("upper_wall_rise_at_ms", "at [ms]", "%.2f"), ("upper_wall_end_um", "upper wall at the end [um]", "%.0f"),
    ],
    "heat and numerics": [
        ("f_Tuw_Tlw_end_K", "(f) T_uw-T_lw end [K]", "%.2f"), ("f_Tuw_Tlw_slope_K_per_ms", "(f) its slope [K/ms]", "%.2f"),
        ("f_dTmax_end_K", "(f) dT_max end [K]", "%.1f"), ("f_corr_dTmax_damage", "(f) rank corr. dT_max, 1-beta", "%.2f"),
        ("g_dT_third_over_first", "(g) dT third / first body", "%.1f"),
        ("energy_residual_max", "energy residual max", "%.4f"), ("sweeps", "sweeps/step", "%.0f"),
        ("capped", "capped steps", "%d"), ("wall_h", "wall [h]", "%.2f"), ("status", "status", "%s"),
    ],
}
TABLE = [c for cols in TABLES.values() for c in cols]


def fmt(fmt_, v):
    if isinstance(v, float) and not np.isfinite(v):
        return "-"
    try:
        return fmt_ % v
    except TypeError:
        return str(v)


def report(out, docs, extra_runs):
    rows = []
    for v in VARIANTS:
        d = os.path.join(out, v["name"])
        if not os.path.exists(os.path.join(d, "run.json")):  # not run, or still running
            continue
        rows.append((v["name"], v["group"], v["what"], d))
    for d in extra_runs:
        rows.append((os.path.basename(d.rstrip("/")), "full", "full-size cell (decks/paper/cell.yaml)", d))
    results = []
    for name, group, what, d in rows:
        m = measures(d)
        m.update(name=name, group=group, what=what)
        results.append(m)
    keys = ["name", "group", "what"] + [k for k, _, _ in TABLE]
    with open(os.path.join(out, "study.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for m in results:
            w.writerow([m.get(k, "") for k in keys])
    os.makedirs(os.path.join(docs, "figures"), exist_ok=True)
    import io
    with io.StringIO() as f:
        f.write("<!-- table: generated by scripts/paper_study.py report from %s; do not edit -->\n\n"
                % os.path.relpath(out, ROOT) if out.startswith(ROOT) else "<!-- table: generated by scripts/paper_study.py report; do not edit -->\n\n")
        for title, cols in TABLES.items():
            f.write("**%s**\n\n" % title.capitalize())
            f.write("| variant | " + " | ".join(h for _, h, _ in cols) + " |\n")
            f.write("|---|" + "---|" * len(cols) + "\n")
            for m in results:
                f.write("| `%s` | " % m["name"] + " | ".join(fmt(fm, m.get(k, float("nan"))) for k, _, fm in cols) + " |\n")
            f.write("\n")
        for m in results:
            f.write("- `%s`: %s\n" % (m["name"], m["what"]))
        f.write("\n<!-- table end -->")
        table = f.getvalue()
    # Spliced into docs/paper-reproduction.md between its table markers (written whole when it has none).
    doc = os.path.join(docs, "paper-reproduction.md")
    text = open(doc).read() if os.path.exists(doc) else ""
    m = re.search(r"<!-- table:.*?<!-- table end -->", text, flags=re.S)
    text = text[: m.start()] + table + text[m.end():] if m else text + "\n" + table + "\n"
    with open(doc, "w") as f:
        f.write(text)
    # Figures: one per group (plus group A with every single-change variant against the reference).
    import matplotlib.pyplot as plt
    by_group = {}
    for name, group, what, d in rows:
        by_group.setdefault(group, []).append((name, d))
    for group, members in by_group.items():
        if group in ("D", "E", "F", "G", "H", "S", "full"):
            members = [(n, d) for g in "AB" for n, d in by_group.get(g, []) if n in (REF_NAME, "A_mu0.5")] + members
        runs = [(n, tribosim.load(d).series) for n, d in members]
        keys = ro.series_keys(runs, ("mu", "beta", "H_3c_over_h", "dT_max"))
        fig, axes = plt.subplots(1, len(keys), figsize=(4.25 * len(keys), 3.8), squeeze=False)
        ro.series_panels(axes[0], runs, mu_window=0.15, keys=keys)
        axes[0][0].legend(fontsize=7)
        fig.suptitle(GROUPS.get(group, group))
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "figures", "study_%s.png" % group), dpi=100)
        plt.close(fig)
    print("wrote %s, the tables of %s and %s/figures/study_*.png" % (os.path.join(out, "study.csv"), doc, docs))
    return results


def snapshot_figure(run_dir, png, T0=None):
    """The last snapshot of a run coloured by beta_i and, with heat, by T - T0 (T0: the deck's thermal.T0)."""
    import matplotlib.pyplot as plt
    run = tribosim.load(run_dir)
    if T0 is None:
        T0 = run.value("thermal.T0", 300.0)
    snap = run.snapshot(-1)
    panels = ro.snapshot_panel_names(snap, ("damage", "temperature")) or ["speed"]  # (a run without bonds)
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 6), squeeze=False)
    ro.snapshot_panels(axes[0], snap, T0, panels)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["run", "report", "list", "snapshot"])
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "paper-study"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--exe", default=EXE, help="the tribosim to run (default build/native/tribosim)")
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--deck", default=DECK)
    ap.add_argument("--set", dest="sets", action="append", default=[], help="added to every variant")
    ap.add_argument("--docs", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--runs", nargs="*", default=[], help="more run folders for the report (the full cell)")
    ap.add_argument("--run-dir", help="snapshot: the run whose last snapshot to draw")
    ap.add_argument("--png", help="snapshot: the PNG to write")
    a = ap.parse_args()
    if a.command == "list":
        for v in VARIANTS:
            print("%-16s %s" % (v["name"], v["what"]))
        return
    if a.command == "run":
        by_name = {v["name"]: v for v in VARIANTS}
        unknown = [n for n in (a.only or []) if n not in by_name]
        if unknown:
            sys.exit("unknown variants: " + " ".join(unknown))
        todo = VARIANTS if a.only is None else [by_name[n] for n in a.only]  # in the order given
        os.makedirs(a.out, exist_ok=True)
        with ThreadPoolExecutor(max_workers=a.jobs) as pool:
            for name, what in pool.map(lambda v: run_variant(v, a.out, a.deck, a.sets, a.exe), todo):
                print("%-16s %s" % (name, what), flush=True)
        return
    if a.command == "snapshot":
        snapshot_figure(a.run_dir, a.png)
        print(a.png)
        return
    report(a.out, a.docs, a.runs)


if __name__ == "__main__":
    main()
