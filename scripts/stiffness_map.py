#!/usr/bin/python3
"""The stiffness-step map (docs/accuracy.md): which bond stiffness and time step hold, and at what energy error.

    tribosim sweep decks/sweeps/stiffness.yaml -o DIR
    scripts/campaign run DIR
    scripts/stiffness_map.py DIR [--png FILE] [--md FILE]

For every point of the sweep (C_n = C_t of the bonds against time.h): whether the run held (run.json
"completed", or how it stopped), its worst energy_error (the numerical share of the energy balance,
docs/model.md §8) and energy_residual (what no term accounts for), NLGS sweeps per step and capped steps,
and the bonds' omega h = h sqrt(C_n S / m) for the mean disk. The PNG is the map of the worst energy_error
(log colour), each cell annotated; a cell whose run did not hold is hatched and says why.
"""
import argparse
import csv
import math
import os
import re

from tribosim import manage as campaign  # the campaign tools: run.json and series readers


def number(text):
    return float(re.match(r"\s*([-+0-9.eE]+)", text).group(1))


def worst(series, column):
    vals = [abs(v) for v in (series or {}).get(column, []) if not math.isnan(v)]
    return max(vals) if vals else math.nan


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir")
    p.add_argument("--png")
    p.add_argument("--md")
    a = p.parse_args()
    with open(os.path.join(a.dir, "points.csv")) as f:
        pts = list(csv.DictReader(f))
    # The paper's cell-small: r_mean 0.019 mm, rho 1750 kg/m^3, depth 1 mm; S = L_z r / 2, m = rho pi r^2 L_z.
    r, rho, Lz = 0.019e-3, 1750.0, 1e-3
    S, m = Lz * r / 2, rho * math.pi * r * r * Lz
    cells = {}
    for pt in pts:
        C = number(pt["C"]) * 1e9  # MPa/mm -> Pa/m
        h = number(pt["h"])
        folder = os.path.join(a.dir, pt["point"])
        cell = {"C": C, "h": h, "omega_h": h * math.sqrt(C * S / m)}
        run = campaign.summary(folder)
        if run is None:
            cell["status"] = "not run"
        else:
            cell["status"] = run["status"]
            cell["message"] = run.get("message", "")
            cell["sweeps"] = run.get("performance", {}).get("sweeps_per_step", math.nan)
            cell["capped"] = run.get("nlgs", {}).get("capped_steps", 0)
            cell["wall"] = run.get("wall_time_s", math.nan)
            series = campaign.read_series(folder)
            cell["error"] = worst(series, "energy_error")
            cell["residual"] = worst(series, "energy_residual")
        cells[(C, h)] = cell
    Cs = sorted({k[0] for k in cells})
    hs = sorted({k[1] for k in cells})
    lines = ["| C_n = C_t [Pa/m] | h [s] | omega h | holds | worst energy_error | worst energy_residual | "
             "sweeps/step | capped steps | wall s |", "|---|---|---|---|---|---|---|---|---|"]
    for C in Cs:
        for h in hs:
            c = cells.get((C, h))
            if c is None:
                continue
            holds = "yes" if c["status"] == "completed" else c["status"]
            lines.append(f"| {C:.0e} | {h:.0e} | {c['omega_h']:.2g} | {holds} | {c.get('error', math.nan):.3g} | "
                         f"{c.get('residual', math.nan):.2g} | {c.get('sweeps', math.nan):.3g} | "
                         f"{c.get('capped', '-')} | {c.get('wall', math.nan):.3g} |")
    md = a.md or os.path.join(a.dir, "stiffness_map.md")
    with open(md, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    for c in cells.values():
        if c.get("message"):
            print(f"C {c['C']:.0e} h {c['h']:.0e}: {c['message']}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    import numpy as np
    grid = np.full((len(Cs), len(hs)), np.nan)
    for i, C in enumerate(Cs):
        for j, h in enumerate(hs):
            c = cells.get((C, h), {})
            if c.get("status") == "completed":
                grid[i, j] = max(c.get("error", np.nan), 1e-6)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    im = ax.imshow(grid, origin="lower", cmap="viridis", norm=LogNorm(vmin=1e-4, vmax=1.0), aspect="auto")
    for i, C in enumerate(Cs):
        for j, h in enumerate(hs):
            c = cells.get((C, h), {})
            if c.get("status") == "completed":
                txt = f"{100 * c['error']:.2g} %\n{c['sweeps']:.0f} sw/step" + (f"\n{c['capped']} capped" if c["capped"] else "")
                ax.text(j, i, txt, ha="center", va="center", fontsize=7,
                        color="w" if c["error"] < 0.03 else "k")
            else:
                ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="xx", color="r"))
                ax.text(j, i, c.get("status", "?").replace("_", "\n"), ha="center", va="center", fontsize=7, color="r")
            ax.text(j + 0.45, i - 0.42, f"wh {c.get('omega_h', 0):.2g}", ha="right", va="bottom", fontsize=6,
                    color="0.3")
    ax.set_xticks(range(len(hs)), [f"{h:.0e} s (x{h / hs[len(hs) // 2]:g})" for h in hs])
    ax.set_yticks(range(len(Cs)), [f"{C:.0e} Pa/m (x{C / Cs[0]:.0f})" for C in Cs])
    ax.set_xlabel("time step h")
    ax.set_ylabel("bond stiffness C_n = C_t")
    ax.set_title("cell-small, 20 us: worst energy_error (numerical share of the balance)", fontsize=9)
    fig.colorbar(im, ax=ax, label="energy_error")
    fig.tight_layout()
    png = a.png or os.path.join(a.dir, "stiffness_map.png")
    fig.savefig(png, dpi=130)
    print(f"stiffness_map: {md}, {png}")


if __name__ == "__main__":
    main()
