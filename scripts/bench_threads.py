#!/usr/bin/python3
"""What do two threads buy mid-run? (docs/development.md, "Speed and threads: measurements")

    scripts/bench_threads.py RUN [RUN ...] [--window "0.02 ms"] [--threads 1,2] [--repeat 2] [--bin build/native/tribosim]
                             [--md FILE]

Each RUN is a run folder with a checkpoint (a run's end, or a stopped run's): the run is continued from it over
--window of simulated time (`tribosim run DECK --restart COPY --set time.duration=...`, the deck and the --set
values read back from the run's run.json, into a copy of the folder, so that the run itself is left alone), once
per thread count, the counts alternated and the whole repeated --repeat times: on a machine whose speed drifts
(a VM's neighbours), a ratio is only worth what a pair made one after the other is. The table gives, per run and
thread count, the best and worst ms per step, sweeps per step (the same for every count: the results do not
depend on it) and ns per contact-sweep, and the speed-up of the best pair. Run it on an otherwise idle machine.
"""
import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402


def seconds(text):
    """'0.02 ms' -> 2e-05 (s, ms, us)."""
    m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(s|ms|us)?\s*", text)
    if not m:
        sys.exit(f"bench_threads: cannot read the time {text!r} (e.g. '0.02 ms')")
    return float(m.group(1)) * {"s": 1.0, "ms": 1e-3, "us": 1e-6, None: 1.0}[m.group(2)]


def original(run):
    """The deck and the --set values of the command that made RUN (run.json's command_line), time.duration left out."""
    words = shlex.split(run.info["command_line"])
    deck, sets = None, []
    k = 0
    while k < len(words):
        w = words[k]
        if w == "--set":
            if not words[k + 1].startswith("time.duration="):
                sets.append(words[k + 1])
            k += 2
            continue
        if w in ("-o", "--threads", "--restart", "--progress-interval"):
            k += 2
            continue
        if deck is None and w.endswith((".yaml", ".yml")):
            deck = w
        k += 1
    if deck is None:
        sys.exit(f"bench_threads: {run.path}: no deck in run.json's command line")
    return deck, sets


def continue_run(binary, folder, deck, sets, t_end, threads):
    """run.json's performance of folder's run continued to t_end on `threads` threads, in a copy."""
    with tempfile.TemporaryDirectory() as tmp:
        copy = os.path.join(tmp, "run")
        shutil.copytree(folder, copy)
        cmd = [binary, "run", deck, "--restart", copy, "-q", "--threads", str(threads)]
        for s in sets + [f"time.duration={t_end:.9g} s"]:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(os.path.join(copy, "run.json")) as f:
            return json.load(f)["performance"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--window", default="0.02 ms")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--bin", default="build/native/tribosim")
    ap.add_argument("--md")
    a = ap.parse_args()
    counts = [int(n) for n in a.threads.split(",")]
    window = seconds(a.window)
    lines = ["| run | threads | ms/step (best, worst) | sweeps/step | ns/contact-sweep (best) | speed-up |",
             "|---|---|---|---|---|---|"]
    for folder in a.runs:
        run = tribosim.load(folder)
        deck, sets = original(run)
        t_end = float(run.info["simulated_time_s"]) + window
        perf = {n: [] for n in counts}
        for _ in range(a.repeat):
            for n in counts:
                perf[n].append(continue_run(a.bin, folder, deck, sets, t_end, n))
        best = {n: min(p["ms_per_step"] for p in perf[n]) for n in counts}
        for n in counts:
            ms = [p["ms_per_step"] for p in perf[n]]
            ns = min(p["ns_per_contact_sweep"] for p in perf[n])
            speed = best[counts[0]] / best[n]
            lines.append(f"| run {os.path.basename(os.path.normpath(folder))} | {n} | {min(ms):.2f}, {max(ms):.2f} | "
                         f"{perf[n][0]['sweeps_per_step']:.1f} | {ns:.2f} | {speed:.2f} |")
    text = "\n".join(lines) + (f"\n\n(each run continued over {a.window} from its checkpoint, thread counts "
                               f"{a.threads} alternated, {a.repeat} times; `scripts/bench_threads.py`)\n")
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
