#!/usr/bin/env bash
# scripts/paraview_view.py on two tiny runs of this build's tribosim (TRIBOSIM_EXE), with ParaView's pvbatch:
#  - decks/paper/cell-small.yaml for 2 us (200 steps; snapshots at 0 and 2 us) with output.contacts: the PNG
#    has the requested size, is not blank (many colours, white background), has the damage colour map's
#    colours (viridis: the disks), the force chains' reds and the walls' grey; the disks are drawn at their
#    radius (the glyphs' extent is the snapshot's disks' min(y - r) to max(y + r), and x spans the period);
#    the state file loads back in pvpython and renders the same picture;
#  - decks/quickstart.yaml without bonds (cohesive laws) for 2 us with output.contacts: its first snapshot
#    has no contacts and its last has them (a plain grid, then a collection of disks and contacts in
#    snapshots.xdmf, an index that ParaView 5.11 does not read through; or the contacts in their own
#    contacts.xdmf, a grid of no cells at t = 0): the script still draws the last one, with its chains.
# Exits 77 (skipped) without pvbatch, without a display or xvfb-run, or without Debian's python3 + matplotlib.
set -euo pipefail

if ! command -v pvbatch >/dev/null 2>&1; then
  echo "pvbatch not found: skipped"
  exit 77
fi
: "${TRIBOSIM_EXE:?TRIBOSIM_EXE must name the tribosim binary}"
SRC="${TRIBO_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
SCRIPT="$SRC/scripts/paraview_view.py"
PY=/usr/bin/python3
if ! "$PY" -c "import matplotlib.image, numpy" >/dev/null 2>&1; then
  echo "$PY with matplotlib and numpy not found (scripts/setup installs python3-matplotlib): skipped"
  exit 77
fi
# Debian's ParaView renders through X only.
if [ -n "${DISPLAY:-}" ]; then
  X=()
elif command -v xvfb-run >/dev/null 2>&1; then
  X=(xvfb-run -a -s "-screen 0 1920x1200x24")
else
  echo "no X display and no xvfb-run: skipped"
  exit 77
fi

work="$(mktemp -d "${TMPDIR:-/tmp}/test_paraview.XXXXXX")"
trap 'rm -rf "$work"' EXIT

# A ParaView run (pvbatch or pvpython), again when the X server did not start (xvfb-run -a can race with
# another one picking the same display, and a loaded machine starts it slowly): three attempts, then the
# test is skipped (exit 77), the X server, not ParaView or tribosim, being what failed.
paraview() {
  local log="$work/paraview.log" rc=0
  for attempt in 1 2 3; do
    rc=0
    "${X[@]}" "$@" >"$log" 2>&1 || rc=$?
    if [ "$rc" -eq 0 ]; then
      cat "$log"
      return 0
    fi
    if grep -qiE "xvfb failed to start|bad X server connection|cannot open display" "$log"; then
      if [ "$attempt" -lt 3 ]; then
        echo "(the X server did not start: once more)"
        sleep $((attempt * 5))
        continue
      fi
      cat "$log"
      echo "the X server did not start in three attempts: skipped"
      exit 77
    fi
    break
  done
  cat "$log"
  echo "FAIL: $* exited with $rc"
  return 1
}

echo "== runs"
"$TRIBOSIM_EXE" run "$SRC/decks/paper/cell-small.yaml" -o "$work/cs" -q --set "time.duration=2 us" \
  --set "output.snapshots.interval=2 us" --set "output.series.interval=1 us" --set output.contacts=true
"$TRIBOSIM_EXE" run "$SRC/decks/quickstart.yaml" -o "$work/qs" -q --set "time.duration=2 us" \
  --set "output.snapshots.interval=2 us" --set "output.series.interval=1 us" --set output.contacts=true \
  --set laws.sample.kind=cohesive --set walls.upper.law.kind=cohesive 2>"$work/qs.err" ||
  { cat "$work/qs.err"; echo "FAIL: the quickstart run without bonds"; exit 1; }   # (its warnings: unused CZM keys)
if [ -f "$work/qs/contacts.xdmf" ]; then
  echo "qs: the disks in snapshots.xdmf, the contacts in contacts.xdmf"
elif grep -q 'snap_000000" GridType="Uniform"' "$work/qs/snapshots.xdmf" &&
     grep -q 'snap_000001" GridType="Collection"' "$work/qs/snapshots.xdmf"; then
  echo "qs: a plain grid, then a collection of disks and contacts"
else
  echo "qs: its snapshots are all of one kind"
fi

echo "== cell-small, with a state file"
paraview pvbatch "$SCRIPT" "$work/cs" --out "$work/cs.png" --size 1000x450 --state "$work/cs.pvsm"
echo "== quickstart without bonds (its first snapshot without contacts)"
paraview pvbatch "$SCRIPT" "$work/qs" --out "$work/qs.png" --size 700x500

echo "== the state file loads back"
cat >"$work/load_state.py" <<'EOF'
import json
import os
import sys

from paraview import servermanager
from paraview.simple import FindSource, GetLayouts, GetSources, LoadState, SaveScreenshot

state, png, run_dir = sys.argv[1:4]
LoadState(state)
assert len(GetSources()) > 10, "only %d sources" % len(GetSources())
layout = list(GetLayouts().values())[0]
SaveScreenshot(png, layout, ImageResolution=[1000, 450])

# The disks at their radius: the rims (full-radius glyphs) span min(y - r) .. max(y + r) of the snapshot
# (um), and 0 .. L in x (clipped to the period).
reader = [s for (name, _), s in GetSources().items() if name.endswith("snapshots.xdmf")][0]
rims = FindSource("rims in [0, L]")
t = reader.TimestepValues[-1]
with open(os.path.join(run_dir, "run.json")) as f:
    L = json.load(f)["resolved"]["packing.width"]["value"] * 1e6
reader.UpdatePipeline(t)
rims.UpdatePipeline(t)
data = servermanager.Fetch(reader)
if data.IsA("vtkMultiBlockDataSet"):      # a collection of disks and contacts per snapshot
    data = [data.GetBlock(i) for i in range(data.GetNumberOfBlocks())
            if data.GetMetaData(i).Get(data.NAME()).startswith("disks")][0]
disks = data
pts, r = disks.GetPoints(), disks.GetPointData().GetArray("r")
lo = min(pts.GetPoint(i)[1] - r.GetValue(i) for i in range(disks.GetNumberOfPoints())) * 1e6
hi = max(pts.GetPoint(i)[1] + r.GetValue(i) for i in range(disks.GetNumberOfPoints())) * 1e6
b = rims.GetDataInformation().GetBounds()
print("disks y %.3f .. %.3f um, glyphs y %.3f .. %.3f um, x %.3f .. %.3f um" % (lo, hi, b[2], b[3], b[0], b[1]))
assert abs(b[2] - lo) < 0.05 and abs(b[3] - hi) < 0.05, "the glyphs' extent is not the disks' (radius)"
assert abs(b[0]) < 0.05 and abs(b[1] - L) < 0.05, "the glyphs do not span the period 0 .. %g um" % L
print("state: loaded, %d sources" % len(GetSources()))
EOF
paraview pvpython "$work/load_state.py" "$work/cs.pvsm" "$work/cs_reloaded.png" "$work/cs"

echo "== the pictures"
"$PY" - "$work" <<'EOF'
import os
import sys

import matplotlib
import matplotlib.image
import numpy as np

work = sys.argv[1]
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def colours(path):
    img = matplotlib.image.imread(path)[..., :3]
    return img, np.round(img.reshape(-1, 3) * 255).astype(int)


def distance(u, ramp):
    return np.min(np.linalg.norm(u[:, None, :] - ramp[None, :, :], axis=2), axis=1)


def near(img, ramp, tol, unlike=None):
    """The mask of the pixels within tol (0..1 RGB) of the colour ramp (and farther than 2 tol from the
    ramp `unlike`), grey ones left out."""
    px = np.round(img.reshape(-1, 3) * 255).astype(int)
    uniq, inverse = np.unique(px, axis=0, return_inverse=True)
    u = uniq / 255.0
    keep = (distance(u, ramp) < tol) & (u.max(axis=1) - u.min(axis=1) > 0.15)
    if unlike is not None:
        keep &= distance(u, unlike) > 2 * tol
    return keep[inverse.reshape(-1)].reshape(img.shape[:2])


def spread(mask):
    """The fraction of the pixels in the mask, and how many columns and rows it covers (a colour bar is
    a narrow column; the disks and the chains cover the cell)."""
    return mask.mean(), int(mask.any(axis=0).sum()), int(mask.any(axis=1).sum())


viridis = matplotlib.colormaps["viridis"](np.linspace(0, 1, 256))[:, :3]
plasma = matplotlib.colormaps["plasma"](np.linspace(0, 1, 256))[:, :3]
# The force chains' colour map (scripts/paraview_view.py): salmon, red, dark red.
s = np.linspace(0, 1, 64)[:, None]
chain = np.vstack([(1 - s) * [0.99, 0.70, 0.58] + s * [0.89, 0.18, 0.13],
                   (1 - s) * [0.89, 0.18, 0.13] + s * [0.40, 0.0, 0.05]])

# (picture, its size, its panels, the disk colour map of the first panel, which has the chains)
for name, size, panels, disk_map, disk_label in (("cs", (450, 1000), 2, viridis, "damage (viridis)"),
                                                 ("qs", (500, 700), 1, plasma, "speed (plasma)")):
    path = os.path.join(work, name + ".png")
    check(os.path.isfile(path), "%s.png exists" % name)
    if not os.path.isfile(path):
        continue
    img, px = colours(path)
    check(img.shape[:2] == size, "%s.png is %dx%d (got %dx%d)" % (name, size[1], size[0], img.shape[1], img.shape[0]))
    n_colours = len(np.unique(px, axis=0))
    check(n_colours > 500, "%s.png has %d distinct colours (> 500)" % (name, n_colours))
    white = np.mean(np.all(px >= 250, axis=1))
    check(0.2 < white < 0.9, "%s.png: white background, %.0f %% of the pixels" % (name, 100 * white))
    grey = np.mean(np.all(np.abs(px - 158) <= 3, axis=1))
    check(grey > 0.02, "%s.png: grey wall disks, %.1f %% of the pixels" % (name, 100 * grey))
    first = img[:, :size[1] // panels]
    f, cols, rows = spread(near(first, disk_map, 0.02))
    check(f > 0.015 and cols > 150 and rows > 150, "%s.png: disks in the %s colours, %.1f %% of the panel's pixels "
          "(> 1.5 %%) over %d columns and %d rows (> 150)" % (name, disk_label, 100 * f, cols, rows))
    f, cols, rows = spread(near(first, chain, 0.05, unlike=disk_map))
    check(f > 0.004 and cols > 150 and rows > 150, "%s.png: force chains in their reds, %.1f %% of the "
          "panel's pixels (> 0.4 %%) over %d columns and %d rows (> 150)" % (name, 100 * f, cols, rows))

a, b = (colours(os.path.join(work, n))[0] for n in ("cs.png", "cs_reloaded.png"))
diff = float(np.mean(np.abs(a - b))) if a.shape == b.shape else 1.0
check(diff < 0.01, "the state file renders the same picture (mean difference %.4f)" % diff)
sys.exit(1 if failures else 0)
EOF
echo "PASS"
