#!/usr/bin/env pvbatch
"""A tribosim snapshot drawn by ParaView: the disks at their radius, the force chains, a state file.

    pvbatch scripts/paraview_view.py RUN_DIR [--snapshot K | --time T] [--out view.png]
        [--color beta_i|T|speed|kind[,...]] [--chains | --no-chains] [--size 1600x600] [--state view.pvsm]

RUN_DIR is a tribosim output directory (its snapshots.xdmf, and run.json for the period, the drive and the
title). The snapshot is K (0 first, negative from the end; default: the last) or the one nearest to the
time T ("5e-5", "50 us", "0.05 ms"). Each disk is a sphere glyph of its true radius (a unit-diameter sphere
scaled by 2 r; no clamping), seen from +z in parallel projection with flat colours and a thin dark rim
(inside the radius), so that touching disks touch and stay apart. One panel per --color field, side by
side (default: beta_i, and T next to it when the deck has heat; speed without bonds):
  beta_i  damage of eq. 18, viridis 0..1; never-bonded particles (kind 0 with beta_i = 0) light grey and
          the third body (kind 1, every bond broken) orange, as scripts/run_overview.py;
  T       temperature (K), pale at the coolest to dark red at the hottest sample disk;
  speed   |v| (m/s), plasma from 0 to the sliding wall's V (faster disks in its top colour);
  kind    first body / third body.
Wall disks (kind 2) are grey in every panel, the third body has a cyan rim. When the snapshot has contacts
(output.contacts: true) the first panel shows the force chains above the disks: every compressive contact
(R_n > 0) as a band between the two centres, its width growing linearly with R_n and its colour by R_n
(N, per the deck's depth L_z), on a white halo. In a periodic cell the disks and the chains that the
period cuts are drawn on both sides and clipped to [0, L], so that a contact across the boundary shows as
its two halves. Lengths in um.

--out is the PNG (default RUN_DIR/view.png), --size its width x height in pixels (the panels share the
width). --state also writes a ParaView state file that File > Load State opens in the GUI (the same
pipeline and camera, the animation at the snapshot's time; "Search files under specified directory" in
the Load State dialog if the run folder has moved).

The contacts are read from either layout of the run's indexes: a collection of "disks" and "contacts" per
snapshot in snapshots.xdmf, or snapshots.xdmf of the disks only and contacts.xdmf beside it. In the first,
the first snapshots of a run without bonds have no contacts (plain grids among the collections), which
ParaView 5.11's readers do not follow from one step to the next; then the script reads an equivalent
index next to the state file (STATE.xdmf) or a temporary one, in which every snapshot is a collection. The
blocks are picked by the beginning of their names (ParaView calls them disks, disks[1], ...).

Runs in pvbatch or pvpython (ParaView 5.11, Debian's). Debian's ParaView renders through X only
(--force-offscreen-rendering needs a display too): without a DISPLAY the script restarts itself under
`xvfb-run -a` when it is installed.

The figure docs/figures/paraview-cell-small.png:

    tribosim run decks/paper/cell-small.yaml -o /tmp/cs -q --set "time.duration=50 us" \\
        --set "output.snapshots.interval=10 us" --set output.contacts=true
    xvfb-run -a pvbatch scripts/paraview_view.py /tmp/cs --out docs/figures/paraview-cell-small.png \\
        --size 1800x820
"""
import argparse
import json
import math
import os
import re
import shutil
import sys
import tempfile
import textwrap
import xml.etree.ElementTree as ET

UNDER_XVFB = "TRIBOSIM_PARAVIEW_XVFB"

DISKS_SELECTOR = "/Root/*[starts-with(name(),'disks')]"
CONTACTS_SELECTOR = "/Root/*[starts-with(name(),'contacts')]"
# ParaView names the blocks of the k-th snapshot "disks[k]" (node "disksk" in its hierarchy): a selector
# "/Root/disks" selects nothing after the first snapshot, so the selectors match the names' beginning.

WALL_GREY = [0.62, 0.62, 0.62]
RIM = [0.18, 0.18, 0.18]
THIRD_BODY_RIM = [0.0, 0.85, 0.95]      # cyan, as scripts/run_overview.py's third-body outline
THIRD_BODY_FILL = [1.0, 0.27, 0.0]      # orangered, its fill in the damage panel
NEVER_BONDED_GREY = [0.85, 0.85, 0.85]
CORE = 0.86          # the coloured core's radius over the disk's: the rest is its dark rim
UM = 1e6             # lengths drawn in um
# Debian's ParaView draws "[" as "(" and has no Greek in its own font: DejaVu Sans when it is installed.
FONTS = ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
         "/usr/share/fonts/TTF/DejaVuSans.ttf",
         "/usr/lib/python3/dist-packages/matplotlib/mpl-data/fonts/ttf/DejaVuSans.ttf"]
FONT = next((f for f in FONTS if os.path.isfile(f)), None)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="paraview_view.py", description=__doc__.split("\n")[0])
    p.add_argument("run_dir", help="a tribosim output directory (with snapshots.xdmf)")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--snapshot", type=int, help="snapshot index (0 first, negative from the end; default -1)")
    which.add_argument("--time", help="the snapshot nearest this time: seconds, or with a unit (50 us, 0.05 ms)")
    p.add_argument("--out", help="the PNG (default RUN_DIR/view.png)")
    p.add_argument("--color", help="beta_i, T, speed or kind, or several separated by commas (one panel each);"
                   " default beta_i (and T with heat), speed without bonds")
    p.add_argument("--chains", action=argparse.BooleanOptionalAction, default=True,
                   help="draw the compressive contacts (R_n > 0) as force chains when the snapshot has contacts")
    p.add_argument("--size", default="1600x600", help="the PNG's WIDTHxHEIGHT in pixels (default 1600x600)")
    p.add_argument("--state", help="also write a ParaView state file (.pvsm) for File > Load State")
    args = p.parse_args(argv)
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", args.size)
    if not m or int(m.group(1)) < 100 or int(m.group(2)) < 100:
        p.error("--size must be WIDTHxHEIGHT, each at least 100 pixels (e.g. 1600x600)")
    args.size = [int(m.group(1)), int(m.group(2))]
    if args.time is not None:
        args.time = parse_time(args.time, p)
    return args


def parse_time(text, parser):
    units = {"": 1.0, "s": 1.0, "ms": 1e-3, "us": 1e-6, "\u00b5s": 1e-6, "\u03bcs": 1e-6, "ns": 1e-9}
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([a-zA-Z\u00b5\u03bc]*)\s*", text)
    if not m or m.group(2) not in units:
        parser.error("--time %r: a number of seconds or a number and s, ms, us or ns" % text)
    try:
        return float(m.group(1)) * units[m.group(2)]
    except ValueError:
        parser.error("--time %r is not a number" % text)


def ensure_display():
    """Debian's ParaView renders through X: without a display, run again under xvfb-run (once)."""
    if os.environ.get("DISPLAY") or os.environ.get(UNDER_XVFB):
        return
    xvfb, exe = shutil.which("xvfb-run"), shutil.which("pvbatch") or shutil.which("pvpython")
    if xvfb is None or exe is None:
        print("paraview_view.py: no DISPLAY and no xvfb-run: rendering may fail", file=sys.stderr)
        return
    os.environ[UNDER_XVFB] = "1"
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(xvfb, [xvfb, "-a", "-s", "-screen 0 1920x1200x24", exe, os.path.abspath(__file__)] + sys.argv[1:])


# -- the index -----------------------------------------------------------------------------------------

def read_index(path, what="disks"):
    """The snapshots of an XDMF temporal collection: name, time, whether it is a collection, how many
    contacts it has (a collection's "contacts" grid; with what="contacts", each grid's cells), the disks'
    attribute names."""
    root = ET.parse(path).getroot()
    top = root.find("Domain/Grid")
    if top is None:
        raise SystemExit("%s: no Grid in its Domain" % path)
    grids = top.findall("Grid") if top.get("CollectionType") == "Temporal" else [top]
    snaps = []
    for g in grids:
        time = g.find("Time")
        spatial = g.get("GridType") == "Collection"
        children = {c.get("Name"): c for c in g.findall("Grid")} if spatial else {what: g}
        if what == "contacts":
            children.setdefault("disks", ET.Element("Grid"))
        disks = children.get("disks")
        if disks is None:
            raise SystemExit("%s: snapshot %s has no grid named disks" % (path, g.get("Name")))
        contacts = children.get("contacts")
        n_contacts = 0
        if contacts is not None and contacts.find("Topology") is not None:
            n_contacts = int(contacts.find("Topology").get("NumberOfElements", "0"))
        snaps.append({"name": g.get("Name"), "t": float(time.get("Value")) if time is not None else 0.0,
                      "spatial": spatial, "contacts": n_contacts,
                      "arrays": {a.get("Name") for a in disks.findall("Attribute")}})
    if not snaps:
        raise SystemExit("%s: no snapshot" % path)
    return snaps


def uniform_index(src, dst):
    """Write to dst the index src with each plain snapshot grid made a collection holding it as "disks"
    (the HDF5 references made absolute), so that every time step gives ParaView the same kind of data."""
    tree = ET.parse(src)
    top = tree.getroot().find("Domain/Grid")
    for i, g in enumerate(list(top)):
        if g.tag != "Grid" or g.get("GridType", "Uniform") == "Collection":
            continue
        wrapper = ET.Element("Grid", Name=g.get("Name"), GridType="Collection", CollectionType="Spatial")
        time = g.find("Time")
        if time is not None:
            g.remove(time)
            wrapper.append(time)
        g.set("Name", "disks")
        wrapper.append(g)
        top.remove(g)
        top.insert(i, wrapper)
    base = os.path.dirname(os.path.abspath(src))
    for item in tree.getroot().iter("DataItem"):
        if item.get("Format") == "HDF" and item.text:
            name, sep, dataset = item.text.strip().partition(":")
            if sep and not os.path.isabs(name):
                item.text = os.path.join(base, name) + ":" + dataset
    tree.write(dst, xml_declaration=True, encoding="utf-8")


def resolved(run_dir):
    """run.json's resolved deck (key -> value in SI), or {} without it."""
    try:
        with open(os.path.join(run_dir, "run.json")) as f:
            return {k: v.get("value") for k, v in json.load(f).get("resolved", {}).items()}
    except (OSError, ValueError, AttributeError):
        return {}


def period_of(deck):
    """The x period (m), 0 when the cell is not periodic or run.json does not say."""
    width = deck.get("packing.width")
    if deck.get("packing.periodic") is False or not isinstance(width, (int, float)) or width <= 0:
        return 0.0
    return float(width)


def drive_text(deck):
    """What the walls do, e.g. "upper wall at P = 10 MPa, lower wall sliding at V = 1 m/s"."""
    parts = []
    for wall in ("upper", "lower"):
        p = deck.get("walls.%s.y.pressure" % wall)
        v = deck.get("walls.%s.x.velocity" % wall)
        said = []
        if isinstance(p, (int, float)) and p:
            said.append("pressed at P = %g MPa" % (p / 1e6))
        if isinstance(v, (int, float)) and v:
            said.append("sliding at V = %g m/s" % v)
        if said:
            parts.append("%s wall %s" % (wall, " and ".join(said)))
    return ", ".join(parts)


# -- the picture ---------------------------------------------------------------------------------------

def main(argv):
    args = parse_args(argv)
    run_dir = os.path.abspath(args.run_dir)
    xdmf = os.path.join(run_dir, "snapshots.xdmf")
    if not os.path.isfile(xdmf):
        raise SystemExit("paraview_view.py: %s has no snapshots.xdmf" % run_dir)
    snaps = read_index(xdmf)
    if args.time is not None:
        k = min(range(len(snaps)), key=lambda i: abs(snaps[i]["t"] - args.time))
    else:
        k = -1 if args.snapshot is None else args.snapshot
        if not -len(snaps) <= k < len(snaps):
            raise SystemExit("paraview_view.py: --snapshot %d: the run has snapshots 0 to %d"
                             % (k, len(snaps) - 1))
        k %= len(snaps)
    snap = snaps[k]
    arrays = snap["arrays"]

    fields = args.color.split(",") if args.color else (
        (["beta_i"] if "beta_i" in arrays else ["speed"]) + (["T"] if "T" in arrays else []))
    for f in fields:
        if f not in ("beta_i", "T", "speed", "kind"):
            raise SystemExit("paraview_view.py: --color %s: one of beta_i, T, speed, kind" % f)
        if f in ("beta_i", "T") and f not in arrays:
            raise SystemExit("paraview_view.py: --color %s: snapshot %s has no %s (the deck has no %s)"
                             % (f, snap["name"], f, "bonds" if f == "beta_i" else "heat"))

    out = os.path.abspath(args.out or os.path.join(run_dir, "view.png"))
    state = os.path.abspath(args.state) if args.state else None
    for path in (out, state):
        if path and not os.path.isdir(os.path.dirname(path)):
            raise SystemExit("paraview_view.py: no directory %s" % os.path.dirname(path))

    # A run whose first snapshots have no contacts mixes plain grids and collections: give the reader a
    # uniform copy of the index (kept beside the state file, which names it).
    index, temporary = xdmf, None
    if len({s["spatial"] for s in snaps}) > 1:
        if state:
            index = os.path.splitext(state)[0] + ".xdmf"
        else:
            temporary = tempfile.mkdtemp(prefix="paraview_view.")
            index = os.path.join(temporary, "snapshots.xdmf")
        uniform_index(xdmf, index)
    composite = any(s["spatial"] for s in snaps)
    # The other layout: snapshots.xdmf of the disks only, the contacts in their own index contacts.xdmf (a
    # grid per snapshot that has a network, of no cells where it has no contact).
    contacts_index = os.path.join(run_dir, "contacts.xdmf")
    if composite or not os.path.isfile(contacts_index):
        contacts_index = None
    else:
        listed = read_index(contacts_index, "contacts")
        for s in snaps:
            s["contacts"] = next((c["contacts"] for c in listed
                                  if abs(c["t"] - s["t"]) <= 1e-9 * max(abs(s["t"]), 1e-300)), 0)

    ensure_display()
    try:
        draw(args, run_dir, index, composite, contacts_index, snaps, k, fields, out, state)
    finally:
        if temporary:
            shutil.rmtree(temporary, ignore_errors=True)


def mathtext():
    """ParaView renders $...$ with matplotlib's mathtext when pvpython can import it."""
    try:
        import matplotlib  # noqa: F401
        return True
    except ImportError:
        return False


class Texts:
    """The labels, in mathtext when ParaView can render it (not "|": its mathtext splits cells at it)."""

    def __init__(self, depth):
        m = mathtext()
        self.beta = "$\\beta_i$" if m else ("\u03b2_i" if FONT else "beta_i")
        self.rn = "$R_n$" if m else "R_n"
        speed = "speed \u2016v\u2016" if FONT else "speed"
        self.panel = {"beta_i": "damage " + self.beta, "T": "temperature T", "speed": speed, "kind": "kind"}
        self.bar = {"beta_i": "damage %s [-]\n(1 intact, 0 broken)" % self.beta, "T": "T [K]",
                    "speed": speed + " [m/s]", "kind": "kind"}
        self.rn_bar = self.rn + " [N]" + ("\nper L_z = %g mm" % (depth * 1e3) if isinstance(depth, (int, float))
                                          else "")


COLOUR_MAPS = {"beta_i": ("Viridis (matplotlib)", False), "T": ("RdOrYl", True),  # T: pale at T0, dark red hot
               "speed": ("Plasma (matplotlib)", False)}


def draw(args, run_dir, index, composite, contacts_index, snaps, k, fields, out, state):
    from paraview import simple as pv
    pv._DisableFirstRenderCameraReset()

    snap = snaps[k]
    t = snap["t"]
    deck = resolved(run_dir)
    L = period_of(deck) * UM
    texts = Texts(deck.get("depth"))

    reader = pv.XDMFReader(registrationName=os.path.basename(run_dir) + "/snapshots.xdmf", FileNames=[index])
    reader.UpdatePipelineInformation()
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = t

    # The disks, lengths in um, with speed = |v| from vx and vy (a point transform would scale v too).
    if composite:
        disks = pv.MergeBlocks(registrationName="disks", Input=pv.ExtractBlock(
            registrationName="disks block", Input=reader, Selectors=[DISKS_SELECTOR]))
    else:
        disks = reader
    disks = um_transform(pv, disks, "disks (um)")
    disks = pv.Calculator(registrationName="speed", Input=disks, ResultArrayName="speed",
                          Function="sqrt(vx^2+vy^2)")
    disks.UpdatePipeline(t)
    r_lo, r_hi = disks.PointData["r"].GetRange()
    r_max, r_mean = r_hi * UM, 0.5 * (r_lo + r_hi) * UM
    has_beta = "beta_i" in snap["arrays"]

    # How many third-body and never-bonded particles (kind 0 with beta_i = 0: a rattler, not "broken").
    n_tb = count(kind_threshold(pv, disks, 0.5, 1.5, "count: third body"), t)
    n_never = 0
    if has_beta:
        n_never = count(never_bonded(pv, kind_threshold(pv, disks, -0.5, 0.5, "count: first body")), t)

    # The periodic images that the period cuts: copies at -L and +L, those within a diameter of [0, L].
    if L > 0:
        disks = periodic_images(pv, disks, L, 2.0 * r_max, "disks")
    sample = kind_threshold(pv, disks, -0.5, 1.5, "sample")
    third_body = kind_threshold(pv, disks, 0.5, 1.5, "third body")
    walls = kind_threshold(pv, disks, 1.5, 2.5, "walls")
    layers = {
        "rims": disk_glyphs(pv, disks, 1.0, L, "rims"),
        "third-body rims": disk_glyphs(pv, third_body, 1.0, L, "third-body rims") if n_tb else None,
        "sample": disk_glyphs(pv, sample, CORE, L, "sample disks"),
        "walls": disk_glyphs(pv, walls, CORE, L, "wall disks"),
        "third body": disk_glyphs(pv, third_body, CORE, L, "third-body disks") if n_tb else None,
        "never bonded": disk_glyphs(pv, never_bonded(pv, kind_threshold(pv, disks, -0.5, 0.5, "first body")),
                                    CORE, L, "never-bonded disks") if n_never else None,
    }

    chains, halo, rn_max = force_chains(pv, args, reader, composite, contacts_index, snaps, k, t, L, r_mean)

    # The layout: one view per field side by side.
    width, height = args.size
    layout = pv.CreateLayout("tribosim view")
    views = [pv.CreateView("RenderView") for _ in fields]
    for view in views:
        view.ViewSize = [width // len(fields), height]
        view.ViewTime = t
    assign_views(layout, views)
    layout.SetSize(width, height)
    panel_w, panel_h = width // len(fields), height
    fs = max(0.8, min(2.0, min(panel_w / 800.0, panel_h / 600.0)))   # font scale

    layers["rims"].UpdatePipeline(t)
    bounds = layers["rims"].GetDataInformation().GetBounds()
    frame = fit(bounds, L, panel_w, panel_h, fs)

    rn_lut = None
    if chains is not None:
        rn_lut = pv.GetColorTransferFunction("R_n")
        rn_lut.AutomaticRescaleRangeMode = "Never"
        # Salmon (weak) to dark red (strong): no white end that would vanish on the background.
        rn_lut.RGBPoints = [0.0, 0.99, 0.70, 0.58, 0.5 * rn_max, 0.89, 0.18, 0.13, rn_max, 0.40, 0.0, 0.05]
        rn_lut.ColorSpace = "Lab"

    V = max([abs(deck.get("walls.%s.x.velocity" % w) or 0.0) for w in ("lower", "upper")
             if isinstance(deck.get("walls.%s.x.velocity" % w), (int, float))] or [0.0])
    ranges, notes_extra = [], []
    for i, (field, view) in enumerate(zip(fields, views)):
        style_view(view)
        z = 3.0 * r_max           # the layers' spacing in z (the spheres reach +-r_max)
        show_flat(pv, layers["rims"], view, RIM, 0.0)
        if layers["third-body rims"] is not None:
            show_flat(pv, layers["third-body rims"], view, THIRD_BODY_RIM, z)
        show_flat(pv, layers["walls"], view, WALL_GREY, 2 * z)
        cores = pv.Show(layers["sample"], view)
        flat(cores, 2 * z)
        lut, lut_range, note = colour_disks(pv, cores, field, sample, t, V)
        if lut_range:
            ranges.append((lut, lut_range))
        if note and note not in notes_extra:
            notes_extra.append(note)
        if field == "beta_i":
            if layers["third body"] is not None:
                show_flat(pv, layers["third body"], view, THIRD_BODY_FILL, 3 * z)
            if layers["never bonded"] is not None:
                show_flat(pv, layers["never bonded"], view, NEVER_BONDED_GREY, 3 * z)
        bar = pv.GetScalarBar(lut, view)
        style_bar(bar, texts.bar[field], [frame["bar_x"], 0.57], 0.28, fs)
        if lut_range:
            bar.RangeLabelFormat = range_format(*lut_range)
        if field == "kind":
            bar.TextPosition = "Ticks left/bottom, annotations right/top"
            bar.ScalarBarLength = 0.16
        cores.SetScalarBarVisibility(view, True)
        if chains is not None and i == 0:
            show_flat(pv, halo, view, [1.0, 1.0, 1.0], 4 * z)
            d = pv.Show(chains, view)
            flat(d, 5 * z)
            pv.ColorBy(d, ("POINTS", "R_n"))
            d.LookupTable = rn_lut
            d.SetScalarBarVisibility(view, True)
            style_bar(pv.GetScalarBar(rn_lut, view), texts.rn_bar, [frame["bar_x"], 0.22], 0.22, fs)
        panel_text(pv, view, "%s, t = %s (snapshot %d of %d)" % (texts.panel[field], time_text(t), k,
                                                                  len(snaps) - 1), "Upper Center", 16 * fs)
        axes(view, fs)

    # What the colours mean, and the run, in the first panel's lower left.
    title = deck.get("title")
    head = os.path.basename(run_dir) + (": " + title if isinstance(title, str) and title else "")
    notes = [head if len(head) <= 120 else head[:117] + "..."]
    if drive_text(deck):
        notes.append(drive_text(deck))
    legend = ["grey: wall disks"]
    if n_tb:
        legend.append("cyan rim: third body (%d particle%s%s)" % (n_tb, "" if n_tb == 1 else "s",
                                                                   ", orange in the damage panel"
                                                                   if "beta_i" in fields else ""))
    if n_never and "beta_i" in fields:
        legend.append("light grey: never bonded (%d)" % n_never)
    if chains is not None:
        legend.append("red bands: compressive contacts, width and colour by %s (max %.3g N)" % (texts.rn, rn_max))
    notes.append("; ".join(legend + notes_extra))
    chars = max(40, int(panel_w / (11 * fs * 0.62)))        # DejaVu Sans: about 0.6 em a character
    lines = [piece for n in notes for piece in textwrap.wrap(n, chars, subsequent_indent="  ")]
    panel_text(pv, views[0], "\n".join(lines), "Lower Left Corner", 11 * fs)

    # The colour ranges once every display is coloured (ColorBy rescales), the cameras once all is shown.
    for lut, (lo, hi) in ranges:
        lut.RescaleTransferFunction(lo, hi)
    if rn_lut is not None:
        rn_lut.RescaleTransferFunction(0.0, rn_max)
    for view in views:
        view.CameraPosition = frame["position"]
        view.CameraFocalPoint = frame["focal"]
        view.CameraViewUp = [0.0, 1.0, 0.0]
        view.CameraParallelScale = frame["scale"]
        pv.Render(view)
    pv.SaveScreenshot(out, layout, ImageResolution=[width, height], TransparentBackground=0)
    print("paraview_view.py: %s (snapshot %s, t = %s, %s)" % (out, snap["name"], time_text(t), ", ".join(fields)))
    if state:
        pv.SetActiveView(views[0])
        pv.SaveState(state)
        print("paraview_view.py: %s (File > Load State)" % state)


def force_chains(pv, args, reader, composite, contacts_index, snaps, k, t, L, r_mean):
    """The compressive contacts (R_n > 0) of snapshot k as tubes between the centres, radius w0 at R_n = 0
    growing linearly to w0 F at the largest R_n, and a white halo wider by dw below them (so that they
    stand out on dark disks too); (None, None, 0) without any. The contacts are the "contacts" block of
    the snapshot's collection, or contacts.xdmf's grid at its time."""
    snap = snaps[k]
    if not args.chains:
        return None, None, 0.0
    if not (composite or contacts_index) or snap["contacts"] == 0:
        why = ("the deck's output.contacts: true writes them" if not (composite or contacts_index) else
               "a run without bonds has none before its first step")
        print("paraview_view.py: snapshot %s has no contacts (%s): no force chains" % (snap["name"], why),
              file=sys.stderr)
        return None, None, 0.0
    if composite:
        contacts = pv.MergeBlocks(registrationName="contacts", Input=pv.ExtractBlock(
            registrationName="contacts block", Input=reader, Selectors=[CONTACTS_SELECTOR]))
    else:
        # (the Xdmf3 reader: the XDMF reader fails on a grid of no cells, which contacts.xdmf may have)
        contacts = pv.Xdmf3ReaderT(registrationName=os.path.basename(os.path.dirname(contacts_index)) +
                                   "/contacts.xdmf", FileName=[contacts_index])
    contacts.UpdatePipeline(t)
    rn_max = contacts.CellData["R_n"].GetRange()[1] if "R_n" in contacts.CellData.keys() else 0.0
    if not rn_max > 0:
        print("paraview_view.py: snapshot %s has no compressive contact (R_n > 0; at t = 0 no step has made "
              "a force yet): no force chains" % snap["name"], file=sys.stderr)
        return None, None, 0.0
    contacts = um_transform(pv, contacts, "contacts (um)")
    compressive = pv.Threshold(registrationName="compressive R_n > 0", Input=contacts, Scalars=["CELLS", "R_n"],
                               ThresholdMethod="Above Upper Threshold", UpperThreshold=1e-9 * rn_max)
    lines = pv.CellDatatoPointData(registrationName="R_n at the line ends", Input=compressive)
    lines.PassCellData = 1
    if L > 0:
        lines = periodic_images(pv, lines, L, 0.0, "chains", near=False)
    lines = pv.ExtractSurface(registrationName="chain lines", Input=lines)
    w0, factor, dw = 0.05 * r_mean, 8.0, 0.07 * r_mean
    tubes = pv.Tube(registrationName="force chains", Input=lines, Scalars=["POINTS", "R_n"],
                    VaryRadius="By Scalar", Radius=w0, RadiusFactor=factor, NumberofSides=8, Capping=1)
    halo = pv.Tube(registrationName="force chain halo", Input=lines, Scalars=["POINTS", "R_n"],
                   VaryRadius="By Scalar", Radius=w0 + dw, RadiusFactor=1 + (factor - 1) * w0 / (w0 + dw),
                   NumberofSides=8, Capping=1)
    if L > 0:
        tubes, halo = box_clip(pv, tubes, L, "force chains"), box_clip(pv, halo, L, "force chain halo")
    return tubes, halo, rn_max


def um_transform(pv, src, name):
    tr = pv.Transform(registrationName=name, Input=src)
    tr.Transform = "Transform"
    tr.Transform.Scale = [UM, UM, UM]
    return tr


def periodic_images(pv, src, L, margin, name, near=True):
    """src and its copies shifted by -L and +L; with `near`, only the points within margin of [0, L]."""
    plus = pv.Transform(registrationName=name + " +L", Input=src)
    plus.Transform = "Transform"
    plus.Transform.Translate = [L, 0.0, 0.0]
    minus = pv.Transform(registrationName=name + " -L", Input=src)
    minus.Transform = "Transform"
    minus.Transform.Translate = [-L, 0.0, 0.0]
    images = pv.AppendDatasets(registrationName=name + " and images", Input=[src, plus, minus])
    if not near:
        return images
    xc = pv.Calculator(registrationName=name + " x", Input=images, ResultArrayName="x_drawn", Function="coordsX")
    return pv.Threshold(registrationName=name + " within the cell", Input=xc, Scalars=["POINTS", "x_drawn"],
                        LowerThreshold=-margin, UpperThreshold=L + margin, ThresholdMethod="Between")


def kind_threshold(pv, src, lo, hi, name):
    return pv.Threshold(registrationName=name, Input=src, Scalars=["POINTS", "kind"], LowerThreshold=lo,
                        UpperThreshold=hi, ThresholdMethod="Between")


def never_bonded(pv, first_body):
    return pv.Threshold(registrationName="never bonded", Input=first_body, Scalars=["POINTS", "beta_i"],
                        ThresholdMethod="Below Lower Threshold", LowerThreshold=0.0)


def count(src, t):
    src.UpdatePipeline(t)
    return src.GetDataInformation().GetNumberOfPoints()


def box_clip(pv, src, L, name):
    """src clipped to 0 <= x <= L (exact: a disk cut by the period shows its straight edge)."""
    big = 1e9
    clip = pv.Clip(registrationName=name + " in [0, L]", Input=src, ClipType="Box", Exact=1)
    clip.ClipType.Position = [0.0, -big, -big]
    clip.ClipType.Length = [L, 2 * big, 2 * big]
    clip.ClipType.UseReferenceBounds = 0
    clip.Invert = 1
    return clip


def disk_glyphs(pv, src, fraction, L, name):
    """A sphere of radius fraction * r at each point (r in m, coordinates in um: the unit-diameter sphere
    scaled by 2 r UM), clipped to the cell when it is periodic."""
    g = pv.Glyph(registrationName=name, Input=src, GlyphType="Sphere")
    g.OrientationArray = ["POINTS", "No orientation array"]
    g.ScaleArray = ["POINTS", "r"]
    g.ScaleFactor = 2.0 * UM * fraction
    g.GlyphMode = "All Points"
    # PhiResolution counts the points from pole to pole: an odd one puts a ring on the equator (the disk's
    # outline seen from +z), which is the inscribed 48-gon (0.2 % short of r between its vertices).
    g.GlyphType.ThetaResolution = 48
    g.GlyphType.PhiResolution = 13
    return box_clip(pv, g, L, name) if L > 0 else g


def flat(display, z):
    """Flat colours (no shading: the colour is the legend's) at height z (drawing order in the 2D view)."""
    display.Ambient = 1.0
    display.Diffuse = 0.0
    display.Specular = 0.0
    display.Position = [0.0, 0.0, z]


def show_flat(pv, src, view, colour, z):
    d = pv.Show(src, view)
    d.ColorArrayName = ["POINTS", ""]
    d.AmbientColor = colour
    d.DiffuseColor = colour
    flat(d, z)
    return d


def colour_disks(pv, display, field, sample, t, V):
    """Colour the sample's disks by field; (its colour map, its range or None, a note or None)."""
    pv.ColorBy(display, ("POINTS", field))
    lut = pv.GetColorTransferFunction(field)
    lut.AutomaticRescaleRangeMode = "Never"
    if field == "kind":
        lut.InterpretValuesAsCategories = 1
        lut.Annotations = ["0", "first body", "1", "third body"]
        lut.IndexedColors = [0.27, 0.51, 0.71, 1.0, 0.27, 0.0]
        return lut, None, None
    lut.ApplyPreset(COLOUR_MAPS[field][0], True)
    if COLOUR_MAPS[field][1]:
        lut.InvertTransferFunction()
    note = None
    if field == "beta_i":
        lo, hi = 0.0, 1.0
    else:
        sample.UpdatePipeline(t)
        lo, hi = sample.PointData[field].GetRange()
        if field == "speed":
            # 0 to the wall's sliding speed, as scripts/run_overview.py (faster ones in the top colour)
            lo, top = 0.0, V if V > 0 else hi
            if hi > top:
                note = "speed colour scale 0 to V = %g m/s (faster: its top colour; max %.3g m/s)" % (top, hi)
            hi = top
        if not hi > lo:
            lo, hi = lo - 0.5, hi + 0.5
    return lut, (lo, hi), note


def range_format(lo, hi):
    """A printf format showing lo and hi apart (300 and 300.004, not 300 and 300)."""
    span, size = abs(hi - lo), max(abs(lo), abs(hi))
    digits = 4 if span <= 0 or size <= 0 else max(4, int(math.ceil(math.log10(size / span))) + 2)
    return "%%.%dg" % min(digits, 10)


def style_view(view):
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 0
    view.CameraParallelProjection = 1


def style_bar(bar, title, position, length, fs):
    bar.Title = title
    bar.ComponentTitle = ""
    bar.WindowLocation = "Any Location"
    bar.Orientation = "Vertical"
    bar.Position = position
    bar.ScalarBarLength = length
    bar.ScalarBarThickness = int(round(14 * fs))
    bar.TitleColor = [0.0, 0.0, 0.0]
    bar.LabelColor = [0.0, 0.0, 0.0]
    bar.TitleFontSize = int(round(15 * fs))
    bar.LabelFontSize = int(round(13 * fs))
    font(bar, "Title")
    font(bar, "Label")
    bar.TitleJustification = "Left"
    bar.HorizontalTitle = 1
    bar.DrawTickMarks = 1
    bar.AddRangeLabels = 1
    bar.RangeLabelFormat = "%.4g"
    bar.AutomaticLabelFormat = 1


def panel_text(pv, view, text, where, size):
    src = pv.Text(registrationName=text.split("\n")[0][:40], Text=text)
    d = pv.Show(src, view)
    d.WindowLocation = where
    d.Color = [0.0, 0.0, 0.0]
    d.FontSize = int(round(size))
    d.Justification = "Left" if "Left" in where else "Center"
    font(d, "")
    return d


def font(proxy, prefix):
    """Text in DejaVu Sans (FONT) when there is one."""
    if FONT:
        setattr(proxy, prefix + "FontFamily", "File")
        setattr(proxy, prefix + "FontFile", FONT)


def axes(view, fs):
    g = view.AxesGrid
    g.Visibility = 1
    g.XTitle = "x [\u00b5m]" if FONT else "x (um)"
    g.YTitle = "y [\u00b5m]" if FONT else "y (um)"
    g.ZTitle = ""
    g.ShowGrid = 0
    g.FacesToRender = 4            # the z = min face: a frame around the cell, seen from +z
    g.AxesToLabel = 3              # labels on the min-x and min-y edges only
    g.GridColor = [0.0, 0.0, 0.0]
    for a in "XY":
        setattr(g, a + "TitleColor", [0.0, 0.0, 0.0])
        setattr(g, a + "LabelColor", [0.0, 0.0, 0.0])
        setattr(g, a + "TitleFontSize", int(round(14 * fs)))
        setattr(g, a + "LabelFontSize", int(round(12 * fs)))
        font(g, a + "Title")
        font(g, a + "Label")


def fit(bounds, L, w, h, fs):
    """The camera of a panel w x h pixels: parallel projection from +z onto the cell (its width the period,
    or the disks' extent; its height the disks'), with room for the y axis (left), the title (top), the x
    axis and the notes (bottom) and the colour bars (right), the cell and its bars centred; and the bars'
    x position (normalised)."""
    x0, x1 = (0.0, L) if L > 0 else (bounds[0], bounds[1])
    y0, y1 = bounds[2], bounds[3]
    left, bars, top, bottom = 100.0 * fs, 230.0 * fs, 0.07 * h, 0.19 * h
    s = max((x1 - x0) / max(w - left - bars, 1.0), (y1 - y0) / max(h - top - bottom, 1.0))  # um per pixel
    cell_w = (x1 - x0) / s
    cell_left = left + 0.5 * max(0.0, w - left - bars - cell_w)        # the cell's left edge, pixels
    cx = x0 + (0.5 * w - cell_left) * s                                 # the view's centre, um
    cy = 0.5 * (y0 + y1) + 0.5 * (top - bottom) * s
    depth = 10.0 * max(x1 - x0, y1 - y0) + bounds[5]
    return {"position": [cx, cy, depth], "focal": [cx, cy, 0.0], "scale": 0.5 * h * s,
            "bar_x": min(0.95, (cell_left + cell_w + 28.0 * fs) / w)}


def assign_views(layout, views):
    """Split the layout into len(views) equal columns."""
    cell = 0
    for i, view in enumerate(views[:-1]):
        layout.SplitHorizontal(cell, 1.0 / (len(views) - i))
        layout.AssignView(2 * cell + 1, view)
        cell = 2 * cell + 2
    layout.AssignView(cell, views[-1])


def time_text(t):
    if t == 0:
        return "0"
    for unit, f in (("s", 1.0), ("ms", 1e-3), ("\u00b5s", 1e-6), ("ns", 1e-9)):
        if abs(t) >= f:
            return "%.4g %s" % (t / f, unit)
    return "%.4g s" % t


if __name__ == "__main__":
    main(sys.argv[1:])
