#!/usr/bin/python3
"""Does a solver setting change the physics beyond the chaos of the shear? (docs/accuracy.md)

    scripts/solver_ensemble.py CAMPAIGN [--axis solver [--axis ...]] [--md FILE] [--png FILE]

CAMPAIGN is an expanded sweep whose first axis is the solver setting (decks/sweeps/accel-ensemble.yaml: each
setting run as an ensemble of members that differ by a perturbation of the sliding velocity far below any
physical question). For every group (one value of --axis, or of several: their values joined, as the point's
points.csv row gives them) and quantity (convergence.py's: windowed mean mu,
beta at the end, windowed H_3c/h, dT_max and T_uw - T_lw) it gives the members' mean and spread (max - min);
the difference of two groups' means is within the chaos when it is below the larger spread. Also each group's
cost (run.json's performance block: sweeps and ms per step, capped steps, steps at the refresh limit) and the
worst energy error. --png draws each member's mu, beta, H_3c/h and dT_max against time, one colour a group
(matplotlib). Besides convergence.py's quantities: the broken bonds at the end, and the steps that ended on a state
failing Quad on its final operators (run.json's quad_unmet_steps).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402
import convergence  # noqa: E402  (the study's readers)
from tribosim import manage as campaign  # noqa: E402


def fmt(x, digits=4):
    return convergence.fmt(x, digits)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("campaign")
    p.add_argument("--axis", action="append", help="the sweep's parameter that names a group (default solver; "
                   "repeat it for a group named by several)")
    p.add_argument("--md", help="write the table to this file too")
    p.add_argument("--png", help="draw the members' histories to this file")
    a = p.parse_args()
    axes = a.axis or ["solver"]
    table = campaign.parameters(a.campaign)
    groups = {}
    histories = {}
    unfinished = []
    for point in campaign.points(a.campaign):
        params = table.get(os.path.basename(point), {})
        group = " ".join(f"{x}={params.get(x, '?')}" for x in axes)
        m = convergence.measure(point)
        if m is None:
            unfinished.append(os.path.basename(point))
            continue
        run = tribosim.load(point)  # (measure() read it: a completed run)
        perf = run.info.get("performance", {})
        m["ms_per_step"] = perf.get("ms_per_step", math.nan)
        m["capped"] = run.info.get("nlgs", {}).get("capped_steps", math.nan)
        m["refresh_limited"] = perf.get("refresh_limited_steps", math.nan)
        m["quad_unmet"] = perf.get("quad_unmet_steps", math.nan)
        if "broken_bonds" in run.series:
            m["broken bonds"] = float(run.series.broken_bonds[-1])
        groups.setdefault(group, []).append(m)
        histories.setdefault(group, []).append(run.series)
    names = [q[0] for q in convergence.QUANTITIES] + ["broken bonds"]
    lines = [f"| {' '.join(axes)} | members | " + " | ".join(f"{n}: mean (spread)" for n in names) +
             " | sweeps/step | ms/step | capped | at refresh limit | failing Quad at the end | max energy error |",
             "|" + "---|" * (len(names) + 8)]
    summary = {}
    for g, ms in groups.items():
        cells = []
        for n in names:
            xs = [m[n] for m in ms if n in m and not math.isnan(m[n])]
            mean = sum(xs) / len(xs) if xs else math.nan
            spread = max(xs) - min(xs) if xs else math.nan
            summary.setdefault(n, {})[g] = (mean, spread)
            cells.append(f"{fmt(mean)} ({fmt(spread, 2)})")

        def avg(key):
            xs = [m[key] for m in ms if not math.isnan(m.get(key, math.nan))]
            return sum(xs) / len(xs) if xs else math.nan

        def total(key):
            return sum(m[key] for m in ms if not math.isnan(m.get(key, math.nan)))

        lines.append(f"| {g} | {len(ms)} | " + " | ".join(cells) +
                     f" | {fmt(avg('sweeps'), 3)} | {fmt(avg('ms_per_step'), 3)} | {total('capped'):.0f} |"
                     f" {total('refresh_limited'):.0f} | {total('quad_unmet'):.0f} |"
                     f" {fmt(max(m['energy_error'] for m in ms), 2)} |")
    # Each pair of groups: the difference of means against the larger spread.
    gs = list(groups)
    verdicts = []
    for i in range(len(gs)):
        for j in range(i + 1, len(gs)):
            for n in names:
                (ma, sa), (mb, sb) = summary[n][gs[i]], summary[n][gs[j]]
                d = ma - mb
                floor = max(sa, sb)
                word = "within the spread" if abs(d) <= floor else "OUTSIDE the spread"
                verdicts.append(f"- {n}: {gs[i]} - {gs[j]} = {fmt(d, 3)}, spread {fmt(floor, 3)}: {word}")
    text = "\n".join(lines + [""] + verdicts)
    if unfinished:
        text += "\n\nnot finished: " + ", ".join(unfinished)
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text + "\n")
    if a.png:
        plot(histories, a.png)


def plot(histories, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [("mu", "mu"), ("beta", "beta"), ("H_3c_over_h", "H_3c / h"), ("dT_max", "dT_max [K]")]
    fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 3.2))
    colours = ["tab:red", "tab:blue", "tab:green", "tab:orange"]
    for (group, series), colour in zip(histories.items(), colours):
        for k, s in enumerate(series):
            t = s["t"] * 1e3
            for ax, (col, title) in zip(axes, panels):
                if col in s:
                    ax.plot(t, s[col], color=colour, lw=0.6, alpha=0.8, label=group if k == 0 else None)
    for ax, (col, title) in zip(axes, panels):
        ax.set_title(title)
        ax.set_xlabel("t [ms]")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
