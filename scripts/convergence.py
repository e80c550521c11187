#!/usr/bin/python3
"""What does a cheaper setting cost in accuracy? A convergence study of a deck (docs/accuracy.md).

    scripts/convergence.py plan DECK -o DIR --ladder "KEY=V1,*V2,V3" [--ladder ...] [--duration "1 ms"]
                                [--members 3] [--perturb "walls.lower.x.velocity=1 m/s"] [--epsilon 1e-6]
                                [--set KEY=VALUE ...] [--no-prepare]
    scripts/campaign run DIR/runs [--jobs 2 --threads 1]      (GNU parallel; or scripts/campaign slurm)
    scripts/convergence.py report DIR [--md FILE] [--png FILE]

plan
    A ladder is one setting's values, the finest first, the deck's own value marked with `*`: time.h,
    solver.tol, solver.relaxation, time.bond_theta, thermal.every, or any other key. The study is the base
    setting (every key at its `*` value) and, for each ladder, the base with that one key moved to each of its
    other values. The base is run --members times, member k with --perturb's key moved by k x --epsilon of
    its value (default: the sliding wall's velocity, by 1e-6): tiny perturbations of one run, whose spread
    is the floor below which a difference between two settings means nothing, since a sheared granular
    sample is chaotic and two trajectories part however small the change. The deck's sample is prepared
    once (DIR/prep/prepared.h5, `tribosim prepare`) and every run starts from it (--no-prepare: the deck's
    own packing, for decks without a preparation). The runs are the points of a sweep (DIR/convergence.yaml,
    expanded by `tribosim sweep` into DIR/runs), so they run through scripts/campaign on GNU parallel or
    Slurm, restartable, like any campaign.

report
    For each run, from its series.csv and run.json: the paper's quantities (mu: mean over the window, the
    second half of the run; beta: at the end; H_3c/h, dT_max, T_uw - T_lw: means over the window), the
    largest energy_error, and the wall time. Each rung's error is its difference to the finest rung of its
    ladder (the deck's own rung is base member 0, the unperturbed run); the floor of a quantity is the
    spread (max - min) of the base members. A rung whose error is
    within the floor is as good as the finest, as far as this study can tell. The table goes to --md (default
    DIR/convergence.md), error against wall time to --png (default DIR/convergence.png), one panel a quantity.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402

# The paper's quantities: (label, series column, how: "window" mean over the window or "end" value).
QUANTITIES = [
    ("mu", "mu", "window"),
    ("beta", "beta", "end"),
    ("H_3c/h", "H_3c_over_h", "window"),
    ("dT_max [K]", "dT_max", "window"),
    ("T_uw-T_lw [K]", "T_uw_minus_T_lw", "window"),
]


# The campaign tools (the tribosim binary, the point list, run.json and series readers) are the package's.
from tribosim import manage as campaign  # noqa: E402


def parse_ladder(text):
    """'KEY=V1,*V2,V3' -> (key, [values], base index)."""
    if "=" not in text:
        sys.exit(f"convergence: --ladder {text!r}: expected KEY=V1,*V2,... (the finest first, the deck's value *)")
    key, vals = text.split("=", 1)
    values, base = [], None
    for k, v in enumerate(x.strip() for x in vals.split(",")):
        if v.startswith("*"):
            if base is not None:
                sys.exit(f"convergence: --ladder {text!r}: more than one value marked *")
            base, v = k, v[1:].strip()
        values.append(v)
    if base is None or len(values) < 2:
        sys.exit(f"convergence: --ladder {text!r}: mark the deck's own value with * and give at least one other")
    return key.strip(), values, base


def perturbed(value, k, eps):
    """'1 m/s' moved by k * eps of itself: '1.000002 m/s'."""
    m = re.match(r"\s*([-+0-9.eE]+)\s*(.*)$", value)
    if not m:
        sys.exit(f"convergence: --perturb value {value!r} is not a number with a unit")
    return f"{float(m.group(1)) * (1.0 + k * eps):.12g}" + (f" {m.group(2)}" if m.group(2) else "")


def label(key):
    return key.split(".")[-1]


def yaml_scalar(v):
    return json.dumps(v)  # a JSON string is a YAML string


def cmd_plan(a):
    ladders = [parse_ladder(t) for t in a.ladder]
    keys = [k for k, _, _ in ladders]
    if len(set(keys)) != len(keys):
        sys.exit("convergence: a key has two ladders")
    pkey, pbase = a.perturb.split("=", 1)
    pkey, pbase = pkey.strip(), pbase.strip()
    if pkey in keys:
        sys.exit(f"convergence: {pkey} is both the perturbed key and a ladder")
    base = {k: v[b] for k, v, b in ladders}
    # Points: (role, values of every ladder key and of the perturbed key).
    points = []
    for m in range(a.members):
        points.append(dict(base, **{pkey: perturbed(pbase, m, a.epsilon)}))
    for k, values, b in ladders:
        for i, v in enumerate(values):
            if i != b:
                points.append(dict(base, **{k: v, pkey: pbase}))
    os.makedirs(a.out, exist_ok=True)
    deck = os.path.abspath(a.deck)
    settings = {"time.duration": a.duration}
    if not a.no_prepare:
        prep_dir = os.path.join(a.out, "prep")
        prep = os.path.join(prep_dir, "prepared.h5")
        if not os.path.exists(prep):
            print(f"convergence: preparing the sample once: {prep}")
            subprocess.run([campaign.tribosim(), "prepare", deck, "-o", prep_dir, "-q", "--overwrite"], check=True)
        settings["packing.kind"] = "file"
        settings["packing.file"] = os.path.abspath(prep)
    for s in a.set or []:
        k, v = s.split("=", 1)
        settings[k.strip()] = v.strip()
    sweep = os.path.join(a.out, "convergence.yaml")
    with open(sweep, "w") as f:
        f.write("# The convergence study of " + a.deck + ", written by scripts/convergence.py plan.\n")
        f.write("# " + " ".join(sys.argv) + "\n")
        f.write(f"base: {yaml_scalar(deck)}\nset:\n")
        for k, v in settings.items():
            f.write(f"  {k}: {yaml_scalar(v)}\n")
        f.write("axes:\n")
        first = True
        for k in keys + [pkey]:
            vals = ", ".join(yaml_scalar(p[k]) for p in points)
            f.write(("  - " if first else "    ") + f"{label(k)}: {{key: {k}, values: [{vals}]}}\n")
            first = False
    with open(os.path.join(a.out, "study.json"), "w") as f:
        json.dump({"deck": a.deck, "duration": a.duration, "members": a.members, "epsilon": a.epsilon,
                   "perturb": [pkey, pbase], "ladders": [[k, v, b] for k, v, b in ladders]}, f, indent=1)
    subprocess.run([campaign.tribosim(), "sweep", sweep, "-o", os.path.join(a.out, "runs")], check=True)
    print(f"convergence: {len(points)} runs; run them with: scripts/campaign run {a.out}/runs --jobs 2 --threads 1")


def nan_mean(v):
    """The mean of v's finite values (NaN when there is none)."""
    v = v[np.isfinite(v)]
    return float(v.mean()) if len(v) else math.nan


def measure(point):
    """The run's quantities, energy error and cost; None when it has not finished."""
    try:
        run = tribosim.load(point)
    except (FileNotFoundError, ValueError):
        return None
    if run.status != "completed":
        return None
    s = run.series
    win = s.t >= 0.5 * s.t[-1]
    out = {}
    for name, col, how in QUANTITIES:
        if col not in s:
            continue
        out[name] = float(s[col][-1]) if how == "end" else nan_mean(s[col][win])
    err = s.energy_error[np.isfinite(s.energy_error)] if "energy_error" in s else []
    out["energy_error"] = float(err.max()) if len(err) else math.nan
    out["wall_s"] = run.info.get("wall_time_s", math.nan)
    out["sweeps"] = run.info.get("performance", {}).get("sweeps_per_step", math.nan)
    return out


def fmt(x, digits=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{digits}g}"


def cmd_report(a):
    with open(os.path.join(a.dir, "study.json")) as f:
        study = json.load(f)
    runs = os.path.join(a.dir, "runs")
    pts = list(campaign.parameters(runs).values())  # points.csv's rows
    pkey, pbase = study["perturb"]
    ladders = study["ladders"]
    keys = [k for k, _, _ in ladders]

    def find(values):
        for p in pts:
            if all(p.get(label(k)) == v for k, v in values.items()):
                return p["point"]
        return None

    base_values = {k: v[b] for k, v, b in ladders}
    members = []
    for m in range(study["members"]):
        name = find(dict(base_values, **{pkey: perturbed(pbase, m, study["epsilon"])}))
        res = measure(os.path.join(runs, name)) if name else None
        if res:
            members.append(res)
    names = [q[0] for q in QUANTITIES if members and q[0] in members[0]]
    floor = {q: (max(r[q] for r in members) - min(r[q] for r in members)) if len(members) > 1 else math.nan
             for q in names}
    lines = [f"# Convergence study of `{study['deck']}` to {study['duration']}", "",
             f"Base: {', '.join(f'`{k}` = {v}' for k, v in base_values.items())}.",
             f"Floor: the spread (max - min) of {len(members)} base runs, `{pkey}` moved by k x {study['epsilon']:g}"
             f" (k = 0..{study['members'] - 1}).", "",
             "| run | " + " | ".join(names) + " | max energy_error | sweeps/step | wall s |",
             "|---|" + "---|" * (len(names) + 3)]
    for k, r in enumerate(members):
        lines.append(f"| base member {k} | " + " | ".join(fmt(r[q]) for q in names) +
                     f" | {fmt(r['energy_error'], 3)} | {fmt(r['sweeps'], 3)} | {fmt(r['wall_s'], 3)} |")
    if members:
        lines.append("| **floor** (spread) | " + " | ".join(fmt(floor[q], 3) for q in names) + " | | | |")
    lines += ["", "Each rung against its ladder's finest (first) value: |difference|, and whether it is within the"
              " floor (ok) or not (**!**).", "",
              "| setting | " + " | ".join(names) + " | max energy_error | sweeps/step | wall s |",
              "|---|" + "---|" * (len(names) + 3)]
    plot = []  # (ladder key, value, wall, {q: error})
    for key, values, b in ladders:
        results = []
        for i, v in enumerate(values):
            if i == b:
                # member 0: the unperturbed run, from the same state as every rung (the ensemble's mean would
                # mix the perturbed trajectories in, and a setting that does not act on the trajectory, as the
                # thermal step on a one-way coupled deck, would then seem to change it)
                res = members[0] if members else None
            else:
                name = find(dict(base_values, **{key: v, pkey: pbase}))
                res = measure(os.path.join(runs, name)) if name else None
            results.append(res)
        finest = results[0]
        for i, (v, res) in enumerate(zip(values, results)):
            tag = f"`{key}` = {v}" + (" (deck)" if i == b else "") + (" (finest)" if i == 0 else "")
            if res is None:
                lines.append(f"| {tag} | " + " | ".join("not run" for _ in names) + " | | | |")
                continue
            cells, errs = [], {}
            for q in names:
                if finest is None or i == 0:
                    cells.append(fmt(res[q]))
                    continue
                e = abs(res[q] - finest[q])
                errs[q] = e
                ok = not math.isnan(floor[q]) and e <= floor[q]
                cells.append(f"{fmt(e, 2)} {'ok' if ok else '**!**'}")
            lines.append(f"| {tag} | " + " | ".join(cells) +
                         f" | {fmt(res['energy_error'], 3)} | {fmt(res['sweeps'], 3)} | {fmt(res['wall_s'], 3)} |")
            if i != 0:
                plot.append((key, v, res["wall_s"], errs))
    md = a.md or os.path.join(a.dir, "convergence.md")
    with open(md, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"convergence: {md}")
    png = a.png or os.path.join(a.dir, "convergence.png")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ncol = min(3, len(names))
    nrow = (len(names) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False)
    markers = "osD^v<>"
    for j, q in enumerate(names):
        ax = axes[j // ncol][j % ncol]
        fl = floor.get(q, math.nan)
        # An error of exactly 0 (a setting that does not act on the quantity) is drawn at the bottom,
        # three decades below the floor, hollow.
        bottom = fl * 1e-3 if fl > 0 else 1e-12
        for n, key in enumerate(keys):
            pts_k = [(w, e[q], v) for k, v, w, e in plot if k == key and q in e]
            if not pts_k:
                continue
            mk = markers[n % len(markers)]
            line = ax.plot([p[0] for p in pts_k], [max(p[1], bottom) for p in pts_k], mk, label=label(key))[0]
            for w, e, v in pts_k:
                if e < bottom:
                    ax.plot([w], [bottom], mk, mfc="none", color=line.get_color())
                ax.annotate(v, (w, max(e, bottom)), fontsize=6, xytext=(3, 3), textcoords="offset points")
        if fl > 0:
            ax.axhline(fl, color="k", ls="--", lw=0.8, label="floor (ensemble spread)")
            ax.set_ylim(bottom / 2, None)
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_title(f"error of {q} against the ladder's finest", fontsize=9)
        if j == 0:
            ax.legend(fontsize=6)
    for j in range(len(names), nrow * ncol):
        axes[j // ncol][j % ncol].axis("off")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"convergence: {png}")
    # The histories of the base members and of each ladder's finest: where the trajectories part.
    hist = png[:-4] + "_history.png" if png.endswith(".png") else png + "_history.png"
    curves = [(f"base m{m}", os.path.join(runs, find(dict(base_values, **{pkey: perturbed(pbase, m, study["epsilon"])}))))
              for m in range(study["members"])]
    for key, values, b in ladders:
        if b != 0:
            curves.append((f"{label(key)} = {values[0]}", os.path.join(runs, find(dict(base_values, **{key: values[0], pkey: pbase})))))
    shown = [(n, c) for n, c, _ in QUANTITIES if members and n in members[0]]
    fig, axes = plt.subplots(1, len(shown), figsize=(3.6 * len(shown), 3.2), squeeze=False)
    for name, folder in curves:
        if measure(folder) is None:
            continue
        s = tribosim.load(folder).series
        t = s.t * 1e3
        for j, (q, col) in enumerate(shown):
            v = s[col]
            if col == "mu":  # mean over 0.05 ms: a step's mu swings
                n = max(1, int(len(v) * 0.05 / max(t[-1], 1e-30)))
                v = np.array([v[max(0, i - n):i + 1].mean() for i in range(len(v))])
            axes[0][j].plot(t, v, lw=1.2 if name.startswith("base") else 0.8,
                            ls="-" if name.startswith("base") else "--", label=name)
    for j, (q, col) in enumerate(shown):
        axes[0][j].set_xlabel("t [ms]")
        axes[0][j].set_title(q + (" (0.05 ms mean)" if col == "mu" else ""), fontsize=9)
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(hist, dpi=110)
    print(f"convergence: {hist}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("plan")
    q.add_argument("deck")
    q.add_argument("-o", "--out", required=True)
    q.add_argument("--ladder", action="append", required=True)
    q.add_argument("--duration", default="1 ms")
    q.add_argument("--members", type=int, default=3)
    q.add_argument("--perturb", default="walls.lower.x.velocity=1 m/s")
    q.add_argument("--epsilon", type=float, default=1e-6)
    q.add_argument("--set", action="append")
    q.add_argument("--no-prepare", action="store_true")
    r = sub.add_parser("report")
    r.add_argument("dir")
    r.add_argument("--md")
    r.add_argument("--png")
    a = p.parse_args()
    if a.cmd == "plan":
        if a.members < 2:
            sys.exit("convergence: --members must be at least 2 (their spread is the floor)")
        cmd_plan(a)
    else:
        cmd_report(a)


if __name__ == "__main__":
    main()
