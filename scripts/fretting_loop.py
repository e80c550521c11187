#!/usr/bin/python3
"""The fretting loops of a run whose lower wall oscillates in x (walls.lower.x.amplitude, docs/model.md §2).

    /usr/bin/python3 scripts/fretting_loop.py RUN [--out fretting.png] [--table loops.md]

Draws F_t (the sample's tangential force on the upper wall) against the lower wall's displacement
lower_wall_x - x(0), one loop per cycle, with mu, beta and dT_max against time, and prints per cycle the
energy the loop encloses (the work the drive put in over the cycle, the closed integral of F_t dx: in quasi-
static balance the drive pushes the lower wall with the force the sample passes to the upper wall; the
friction's dissipation plus what the sample stored), its mean |mu| and its beta at the cycle's end.
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__))))
import tribosim  # noqa: E402


def cycles(run):
    """(amplitude m, frequency Hz, [(first, last) row of each whole cycle]) of the run's lower-wall drive."""
    A = run.value("walls.lower.x.amplitude", None)
    f = run.value("walls.lower.x.frequency", None)
    if A is None or f is None:
        raise SystemExit(f"{run.path}: the lower wall does not oscillate (walls.lower.x.amplitude)")
    t = run.series.t
    n = int(math.floor(t[-1] * f + 1e-9))
    out = []
    for k in range(n):
        first = int(abs(t - k / f).argmin())
        last = int(abs(t - (k + 1) / f).argmin())
        out.append((first, last))
    return A, f, out


def loop_energy(F_t, x):
    """The work the drive did on the sample over the rows: sum F_t dx (trapezoid), F_t the force on the upper wall."""
    return sum(0.5 * (F_t[i] + F_t[i + 1]) * (x[i + 1] - x[i]) for i in range(len(x) - 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--out", default=None, help="figure (PNG); default: RUN/fretting.png")
    ap.add_argument("--table", default=None, help="also write the per-cycle table as markdown")
    args = ap.parse_args()
    run = tribosim.load(args.run)
    s = run.series
    A, f, rows = cycles(run)
    x = s.lower_wall_x - s.lower_wall_x[0]
    lines = ["| cycle | energy in (J) | mean abs mu | beta at its end | dT_max at its end (K) |",
             "|---|---|---|---|---|"]
    for k, (a, b) in enumerate(rows):
        E = loop_energy(s.F_t[a:b + 1], x[a:b + 1])
        mu = sum(abs(m) for m in s.mu[a:b + 1]) / (b + 1 - a)
        beta = s.beta[b] if "beta" in s else float("nan")
        dT = s.dT_max[b] if "dT_max" in s else float("nan")
        lines.append(f"| {k + 1} | {E:.4g} | {mu:.3f} | {beta:.4f} | {dT:.3g} |")
    text = "\n".join(lines) + "\n"
    print(f"{run.path}: amplitude {A * 1e6:.4g} um, frequency {f:.4g} Hz, {len(rows)} whole cycle(s)")
    print(text, end="")
    if args.table:
        with open(args.table, "w") as out:
            out.write(text)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, (a, b) in enumerate(rows):
        ax[0].plot(x[a:b + 1] * 1e6, s.F_t[a:b + 1], lw=0.8, label=f"cycle {k + 1}")
    ax[0].set_xlabel("lower wall displacement [µm]")
    ax[0].set_ylabel("F_t on the upper wall [N]")
    ax[0].set_title(f"fretting loops: ±{A * 1e6:.3g} µm at {f:.4g} Hz")
    ax[0].legend(fontsize=8)
    t_ms = s.t * 1e3
    ax[1].plot(t_ms, s.mu, lw=0.6, label="mu")
    if "beta" in s:
        ax[1].plot(t_ms, s.beta, lw=1.2, label="beta")
    ax[1].set_xlabel("t [ms]")
    ax[1].legend(loc="upper left", fontsize=8)
    if "dT_max" in s:
        right = ax[1].twinx()
        right.plot(t_ms, s.dT_max, color="tab:red", lw=1.0)
        right.set_ylabel("dT_max [K]", color="tab:red")
    fig.tight_layout()
    out = args.out or os.path.join(args.run, "fretting.png")
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
