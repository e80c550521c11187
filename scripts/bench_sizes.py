#!/usr/bin/python3
"""Cost against size (docs/development.md, "Speed and threads: measurements"): the paper's cell at several sizes, same physics and
aspect, timed by tribosim itself (run.json "performance").

    scripts/bench_sizes.py [--out DIR] [--sizes 1.2,3,6,12] [--steps 4000] [--threads 1,2] [--bin build/native/tribosim]

A size is the side in mm: decks/paper/cell.yaml with that width and height and as many disks as keep the
paper's density (6360 disks in the 3 mm x 2.962 mm band between the wall rows' centre lines and a radius
in from them): 1.2 mm is cell-medium's 998 disks, 3 mm the paper's 6360, 6 mm about 25,600, 12 mm about
102,700. Each size is prepared once (`tribosim prepare`, DIR/size-K/prepared.h5, kept
and reused), then its first --steps shear steps are run from that sample with each thread count
(DIR/size-K/run-tN/). The table (markdown, also DIR/sizes.md) gives disks, bonds, records (contacts + bonds
at the end), ms per step, sweeps per step, ns per contact-sweep and the rest of the step in sweeps.
Run it on an idle machine: it times.
"""
import argparse
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402

DECK = "decks/paper/cell.yaml"
R_MEAN_MM = 0.019
DENSITY = 6360 / (3.0 * (3.0 - 2 * R_MEAN_MM))  # disks per mm^2 of the band


def count(side):
    return round(DENSITY * side * (side - 2 * R_MEAN_MM))


def overrides(side):
    return ["--set", f"packing.count={count(side)}", "--set", f"packing.width={side:g} mm",
            "--set", f"packing.height={side:g} mm"]


def run(cmd):
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/bench-sizes")
    ap.add_argument("--sizes", default="1.2,3,6")
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--bin", default="build/native/tribosim")
    a = ap.parse_args()
    rows = []
    for ks in a.sizes.split(","):
        k = float(ks)
        d = os.path.join(a.out, f"side-{ks}mm")
        prep = os.path.join(d, "prep")
        if not os.path.exists(os.path.join(prep, "prepared.h5")):
            run([a.bin, "prepare", DECK, "-o", prep, "-q", "--overwrite"] + overrides(k))
        h = 1e-8  # the deck's shear step (time.h)
        for n in a.threads.split(","):
            out = os.path.join(d, f"run-t{n}")
            run([a.bin, "run", DECK, "-o", out, "-q", "--overwrite", "--threads", n] + overrides(k) +
                ["--set", "packing.kind=file", "--set", f"packing.file={os.path.abspath(os.path.join(prep, 'prepared.h5'))}",
                 "--set", f"time.duration={a.steps * h:.6g} s"])
            result = tribosim.load(out)
            j = result.info
            p = j["performance"]
            rows.append({"disks": count(k), "threads": int(n), "records": int(result.series.contacts[-1]),
                         "ms": p["ms_per_step"], "sweeps": p["sweeps_per_step"], "ns": p["ns_per_contact_sweep"],
                         "rest": p["rest_in_sweeps"], "capped": j["nlgs"]["capped_steps"]})
    lines = ["| disks | threads | records | ms/step | sweeps/step | ns/contact-sweep | rest (sweeps) | capped |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['disks']} | {r['threads']} | {r['records']} | {r['ms']:.2f} | {r['sweeps']:.1f} | "
                     f"{r['ns']:.1f} | {r['rest']:.1f} | {r['capped']} |")
    text = "\n".join(lines) + f"\n\n(first {a.steps} shear steps from each prepared sample; `scripts/bench_sizes.py --sizes {a.sizes} --steps {a.steps}`)\n"
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "sizes.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
