"""tribosim: read a tribosim run folder or campaign folder into numpy arrays.

Needs numpy; h5py for the snapshots and run.h5 (imported when they are first read, so a series-only
reader runs without it); pandas only for Run.series_frame() (optional). The figure tools of scripts/
(run_overview.py, ...) need matplotlib too; this package does not.

Import it with the scripts folder of a checkout on the path, or after `cmake --install`, from
<prefix>/lib/tribosim/python:

    PYTHONPATH=<checkout>/scripts /usr/bin/python3 -c 'import tribosim'

    import tribosim
    run = tribosim.load("results/quickstart")       # a Run (FileNotFoundError if not a run folder)
    run.status, run.info["wall_time_s"]             # run.json
    run.series.t, run.series.mu, run.units["mu"]    # series.csv as a record array, SI
    "dT_max" in run.series                          # which columns the deck has
    run.value("walls.upper.y.pressure")             # 1e7 (Pa): the resolved deck, SI
    snap = run.snapshot(-1)                         # or run.snapshot(t=1e-4): the nearest
    snap.t, snap.x, snap["beta_i"], "T" in snap     # per-disk arrays of snap_NNNNNN.h5
    snap.contacts.i, snap.contacts.law_codes        # None when output.contacts is off

    camp = tribosim.load_campaign("results/paper-sweep")
    camp.points.P, camp.results.mu_mean            # points.csv, campaign.csv as record arrays
    camp.run(camp.names[0]).series.beta
"""
import importlib

# The names of the package, each from its module, imported when first used (PEP 562): `tribosim.manage`, the
# campaign tools, needs only the standard library, and importing it must not import numpy.
_FROM = {"Campaign": "campaign", "load_campaign": "campaign", "Quantity": "quantity", "Run": "run", "load": "run",
         "Series": "series", "parse_header": "series", "read_series": "series", "read_table": "series",
         "Contacts": "snapshot", "Snapshot": "snapshot", "parse_law_codes": "snapshot", "snapshot_files": "snapshot"}

__all__ = ["load", "load_campaign", "Run", "Campaign", "Snapshot", "Contacts", "Quantity", "Series",
           "read_series", "read_table", "parse_header", "parse_law_codes", "snapshot_files"]


def __getattr__(name):
    if name in _FROM:
        value = getattr(importlib.import_module("." + _FROM[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_FROM))
