#!/usr/bin/python3
"""Two runs of one deck that differ only in their heat (docs/accuracy.md, "The heat source, before and after"):
the temperatures side by side at chosen times, and a check that their mechanics are the same.

    scripts/heat_compare.py BEFORE AFTER [--times 0.01,0.05,0.1,0.5,1,2,3] [--label NAME] [--md FILE] [--png FILE]

BEFORE and AFTER are run folders (two builds, or two settings, of one deck and sample). Heat does not act back on
the mechanics, so their `mu` and `beta` columns must be equal where both have a row (the script says where they
first differ, if they do). At each time (ms; the row at or just before it) it gives dT_max and T_uw - T_lw of each
run and their difference, and Q_gen of each. --md appends the table to FILE (a heading with --label); --png draws
dT_max and T_uw - T_lw against time, both runs (matplotlib).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402


def at(t, column, time):
    """The value of `column` at the last row with t <= time (NaN before the first)."""
    k = -1
    for i, ti in enumerate(t):
        if ti <= time * (1 + 1e-12):
            k = i
        else:
            break
    return column[k] if k >= 0 else math.nan


def first_difference(a, b, names):
    """The first time at which a column of `names` differs between the two series (None: never)."""
    n = min(len(a["t"]), len(b["t"]))
    for i in range(n):
        for name in names:
            x, y = a[name][i], b[name][i]
            if not (x == y or (math.isnan(x) and math.isnan(y))):
                return a["t"][i], name
    return None


def columns(run):
    s = run.series
    return {name: list(s[name]) for name in s.columns}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--times", default="0.01,0.05,0.1,0.5,1,2,3")
    ap.add_argument("--label", default="")
    ap.add_argument("--md")
    ap.add_argument("--png")
    args = ap.parse_args()
    a, b = columns(tribosim.Run(args.before)), columns(tribosim.Run(args.after))
    for name in ("t", "dT_max", "T_uw_minus_T_lw", "Q_gen"):
        for run, cols in ((args.before, a), (args.after, b)):
            if name not in cols:
                sys.exit(f"heat_compare: {run}: no column {name} (a run with heat?)")
    mechanics = [n for n in ("mu", "beta", "broken_bonds") if n in a and n in b]
    diff = first_difference(a, b, mechanics)
    lines = []
    if args.label:
        lines += [f"**{args.label}**", ""]
    lines += ["| t [ms] | dT_max before [K] | after [K] | after - before [mK] | T_uw - T_lw before [K] | after [K] | "
              "after - before [mK] | Q_gen before [J] | after [J] |",
              "|---|---|---|---|---|---|---|---|---|"]
    for ms in (float(x) for x in args.times.split(",")):
        time = ms * 1e-3
        if time > min(a["t"][-1], b["t"][-1]) * (1 + 1e-12):
            continue
        d0, d1 = at(a["t"], a["dT_max"], time), at(b["t"], b["dT_max"], time)
        u0, u1 = at(a["t"], a["T_uw_minus_T_lw"], time), at(b["t"], b["T_uw_minus_T_lw"], time)
        q0, q1 = at(a["t"], a["Q_gen"], time), at(b["t"], b["Q_gen"], time)
        lines.append(f"| {ms:g} | {d0:.4g} | {d1:.4g} | {1e3 * (d1 - d0):.3g} | {u0:.4g} | {u1:.4g} | "
                     f"{1e3 * (u1 - u0):.3g} | {q0:.4g} | {q1:.4g} |")
    lines.append("")
    lines.append("Mechanics (" + ", ".join(mechanics) + "): " +
                 ("the same at every row" if diff is None else f"first differ at t = {diff[0]:g} s ({diff[1]})") +
                 ".")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.md:
        with open(args.md, "a") as f:
            f.write(text + "\n")
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
        for ax, name, title in ((axes[0], "dT_max", "dT_max [K]"), (axes[1], "T_uw_minus_T_lw", "T_uw - T_lw [K]")):
            for cols, label, style in ((a, "before", "-"), (b, "after", "--")):
                ax.plot([1e3 * t for t in cols["t"]], cols[name], style, label=label)
            ax.set_xlabel("t [ms]")
            ax.set_ylabel(title)
            ax.legend()
        if args.label:
            fig.suptitle(args.label)
        fig.tight_layout()
        fig.savefig(args.png, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
