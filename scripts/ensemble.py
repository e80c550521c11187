#!/usr/bin/python3
"""Does a setting change what the paper plots, beyond the chaos of a sheared sample? An ensemble comparison.

    scripts/ensemble.py run    --deck D --out DIR --name NAME [--set K=V ...] [--members 3] [--tol-step 1e-6] [--jobs 2]
                               [--threads 1] [--duration "1 ms"] [--bin build/native/tribosim]
    scripts/ensemble.py report --out DIR [--window 0.4e-3] [--md FILE]

A sheared granular sample is chaotic: two runs that differ in the last bit part after a while, so one run
against one run says nothing. `run` prepares the deck's sample once (DIR/prep/prepared.h5, `tribosim
prepare`), then runs --members shears of it with the setting NAME (the --set overrides) into DIR/NAME/mK/,
member k with the solver tolerance moved by k * --tol-step (default 1e-6 of it: a perturbation far below any
accuracy question, which only moves the step at which some check stops; it can be too small to move
anything: on cell-medium to 1 ms two of three members came out identical, so the spread it gives is a lower
bound of the chaos floor), --jobs at a time; finished members
(run.json "completed") are skipped, so an interrupted ensemble resumes. `report` reads every setting of
DIR and prints, for each quantity the paper plots, the members' mean and their spread (min..max):
mean mu over [window, end], beta, H_3c/h and dT_max at the end, with sweeps per step and ms per step from
run.json. A setting whose means lie inside the reference ensemble's spread is not distinguishable from it.
"""
import argparse
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402


def member_cmd(a, k, prep):
    tol = 1.666e-4 * (1.0 + a.tol_step * k)
    for s in a.set:
        if s.startswith("solver.tol="):
            tol = float(s.split("=", 1)[1]) * (1.0 + a.tol_step * k)
    out = os.path.join(a.out, a.name, f"m{k}")
    cmd = [a.bin, "run", a.deck, "-o", out, "-q", "--overwrite", "--threads", str(a.threads),
           "--set", "packing.kind=file", "--set", f"packing.file={os.path.abspath(prep)}",
           "--set", f"time.duration={a.duration}"]
    for s in a.set:
        if not s.startswith("solver.tol="):
            cmd += ["--set", s]
    cmd += ["--set", f"solver.tol={tol:.10g}"]
    return out, cmd


def done(out):
    try:
        return tribosim.load(out).status == "completed"
    except (FileNotFoundError, ValueError):
        return False


def run(a):
    prep_dir = os.path.join(a.out, "prep")
    prep = os.path.join(prep_dir, "prepared.h5")
    if not os.path.exists(prep):
        subprocess.run([a.bin, "prepare", a.deck, "-o", prep_dir, "-q", "--overwrite", "--threads", str(a.threads)], check=True,
                       stdout=subprocess.DEVNULL)
    jobs = []
    for k in range(a.members):
        out, cmd = member_cmd(a, k, prep)
        if done(out):
            continue
        subprocess.run(["rm", "-rf", out], check=True)
        jobs.append(cmd)

    def one(cmd):
        print("+", " ".join(cmd), file=sys.stderr, flush=True)
        return subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode

    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        codes = list(pool.map(one, jobs))
    if any(c != 0 for c in codes):
        sys.exit(f"ensemble: {sum(c != 0 for c in codes)} member(s) failed")


def measures(member, window):
    run = tribosim.load(member)
    s = run.series
    mu = s.mu[s.t >= window]
    p = run.info["performance"]
    return {"t_end": float(s.t[-1]), "mu": float(mu.sum()) / max(1, len(mu)), "beta": float(s.beta[-1]),
            "H3c_h": float(s.H_3c_over_h[-1]), "dT_max": float(s.dT_max[-1]) if "dT_max" in s else float("nan"),
            "sweeps": p["sweeps_per_step"], "ms": p["ms_per_step"]}


def report(a):
    names = sorted(d for d in os.listdir(a.out) if d != "prep" and os.path.isdir(os.path.join(a.out, d)))
    keys = [("mu", "mean mu", "%.3f"), ("beta", "beta", "%.4f"), ("H3c_h", "H_3c/h", "%.4f"),
            ("dT_max", "dT_max [K]", "%.1f"), ("sweeps", "sweeps/step", "%.1f"), ("ms", "ms/step", "%.1f")]
    lines = ["| setting | members | t_end [ms] | " + " | ".join(k[1] for k in keys) + " |",
             "|---|---|---|" + "---|" * len(keys)]
    for n in names:
        ms = [measures(os.path.join(a.out, n, m), a.window) for m in sorted(os.listdir(os.path.join(a.out, n)))
              if done(os.path.join(a.out, n, m))]
        if not ms:
            continue
        cells = []
        for k, _, fmt in keys:
            v = [m[k] for m in ms]
            cells.append((fmt % (sum(v) / len(v))) + " (" + (fmt % min(v)) + ".." + (fmt % max(v)) + ")")
        lines.append(f"| {n} | {len(ms)} | {1e3 * ms[0]['t_end']:.2f} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + f"\n\nmean (min..max) over the members; mean mu over [{a.window:g} s, end].\n"
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--deck", required=True)
    r.add_argument("--out", required=True)
    r.add_argument("--name", required=True)
    r.add_argument("--set", action="append", default=[])
    r.add_argument("--members", type=int, default=3)
    r.add_argument("--tol-step", type=float, default=1e-6)
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--threads", type=int, default=1)
    r.add_argument("--duration", default="1 ms")
    r.add_argument("--bin", default="build/native/tribosim")
    p = sub.add_parser("report")
    p.add_argument("--out", required=True)
    p.add_argument("--window", type=float, default=0.4e-3)
    p.add_argument("--md")
    a = ap.parse_args()
    run(a) if a.cmd == "run" else report(a)


if __name__ == "__main__":
    main()
