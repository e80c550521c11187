"""A tribosim run folder: run.json, series.csv, the resolved deck and the snapshots."""
import difflib
import json
import os
from collections.abc import Sequence

import numpy as np

from .quantity import Quantity
from .series import read_series
from .snapshot import Snapshot, snapshot_files

_NO_DEFAULT = object()


class _Snapshots(Sequence):
    """A run's snapshots in file order, each read when indexed (negative indices count from the end)."""

    def __init__(self, files):
        self._files = files

    def __len__(self):
        return len(self._files)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [Snapshot(p) for p in self._files[k]]
        return Snapshot(self._files[k])

    @property
    def files(self):
        return list(self._files)


class Run:
    """A run folder. `path`; `info` (run.json as a dict) and `status`; `series` (series.csv, a Series
    record array in SI: `run.series.mu`) with `units` (column -> unit) and `columns`; `deck` (key path ->
    Quantity, the resolved deck in SI) and `value(key)`; `snapshots` (len(), [k]), `snapshot_times` and
    `snapshot(k)` / `snapshot(t=...)`. Each file is read on first use and kept: load the run again to
    see what a running run has written since."""

    def __init__(self, path):
        self.path = os.fspath(path)
        if not os.path.isdir(self.path):
            raise FileNotFoundError("%s: no such run folder" % self.path)
        info_path = os.path.join(self.path, "run.json")
        if not os.path.isfile(info_path):
            hint = ""
            if os.path.isfile(os.path.join(self.path, "points.csv")):
                hint = "; it has points.csv: a campaign folder (tribosim.load_campaign)"
            elif os.path.isfile(os.path.join(self.path, "deck.yaml")):
                hint = "; it has deck.yaml: a campaign point not run yet"
            raise FileNotFoundError("%s: not a tribosim run folder: no run.json%s" % (self.path, hint))
        try:
            with open(info_path) as f:
                self.info = json.load(f)
        except ValueError as e:
            raise ValueError("%s: not valid JSON (%s)" % (info_path, e)) from None
        if not isinstance(self.info, dict):
            raise ValueError("%s: not a JSON object" % info_path)
        self._series = None
        self._deck = None
        self._files = None
        self._times = None

    def __repr__(self):
        return "<Run %s: %s>" % (self.path, self.status)

    @property
    def name(self):
        """The folder's name."""
        return os.path.basename(os.path.normpath(self.path))

    @property
    def status(self):
        """run.json's status: completed, running, interrupted, numerical_failure, ... (None when absent)."""
        return self.info.get("status")

    # ---- the time series

    def _read_series(self):
        if self._series is None:
            path = os.path.join(self.path, "series.csv")
            if not os.path.isfile(path):
                raise FileNotFoundError("%s: no series.csv (a run whose deck writes no series, "
                                        "output.series, or a preparation)" % self.path)
            self._series = read_series(path)
        return self._series

    @property
    def series(self):
        """series.csv as a Series record array, one field a column, named without its unit."""
        return self._read_series()[0]

    @property
    def units(self):
        """series.csv's unit of each column ("t" -> "s", "mu" -> "-")."""
        return dict(self._read_series()[1])

    @property
    def columns(self):
        """series.csv's column names, in its order."""
        return self.series.columns

    def series_frame(self):
        """series.csv as a pandas DataFrame (pandas is optional: ImportError without it)."""
        try:
            import pandas
        except ImportError:
            raise ImportError("series_frame() needs pandas, which tribosim's Python package does not require "
                              "(Debian: apt-get install python3-pandas); run.series is the same table as a "
                              "numpy record array") from None
        s = self.series
        return pandas.DataFrame({name: np.asarray(s[name]) for name in s.columns})

    # ---- the resolved deck

    @property
    def deck(self):
        """Key path -> Quantity(value, unit), every deck key in SI (run.json's resolved; run.h5's /deck
        text when run.json has none; {} when neither has it). An unset key's value is None."""
        if self._deck is None:
            resolved = self.info.get("resolved")
            if isinstance(resolved, dict):
                deck = {}
                for key, entry in resolved.items():
                    try:
                        deck[key] = Quantity.from_json(entry)
                    except ValueError as e:
                        raise ValueError("%s: resolved %s: %s" % (os.path.join(self.path, "run.json"), key, e)) from None
                self._deck = deck
            else:
                self._deck = self._deck_from_h5()
        return self._deck

    def _deck_from_h5(self):
        path = os.path.join(self.path, "run.h5")
        if not os.path.isfile(path):
            return {}
        import h5py

        with h5py.File(path, "r") as f:
            if "deck" not in f:
                return {}
            return {k: Quantity.parse(v) for k, v in f["deck"].attrs.items()}

    def value(self, key, default=_NO_DEFAULT):
        """The resolved value of a deck key, in SI: a float for a number ("walls.upper.y.pressure" ->
        1e7 for 10 MPa), else the bool or str, None for a key the deck leaves unset. With `default`, that
        is returned for an unset key and for a key the deck does not have; without, such a key is a
        KeyError (a misspelt key is named with the nearest one)."""
        deck = self.deck
        if key not in deck:
            if default is not _NO_DEFAULT:
                return default
            near = difflib.get_close_matches(key, list(deck), n=1)
            raise KeyError("%s: %r is not a key of the resolved deck%s"
                           % (self.path, key, "; did you mean %r?" % near[0] if near else ""))
        v = deck[key].value
        if v is None and default is not _NO_DEFAULT:
            return default
        return v

    # ---- the snapshots

    @property
    def snapshot_files(self):
        """The snap_NNNNNN.h5 paths, in order."""
        if self._files is None:
            self._files = snapshot_files(self.path)
        return list(self._files)

    @property
    def snapshots(self):
        """The snapshots as a sequence: len(run.snapshots), run.snapshots[k] (read when indexed)."""
        return _Snapshots(self.snapshot_files)

    @property
    def snapshot_times(self):
        """Each snapshot's time t (s), a numpy array in file order."""
        if self._times is None:
            import h5py

            times = []
            for p in self.snapshot_files:
                name = os.path.splitext(os.path.basename(p))[0]
                with h5py.File(p, "r") as f:
                    g = f[name] if name in f else None
                    if g is None or "t" not in g.attrs:
                        times.append(Snapshot(p).t)  # (the full reader says what is wrong with the file)
                    else:
                        times.append(float(g.attrs["t"]))
            self._times = np.array(times, dtype=float)
        return self._times.copy()

    def snapshot(self, k=None, t=None):
        """Snapshot k (0 the first, -1 the last, the default), or with t= the snapshot nearest to time t
        (s; the earlier one of two as near). IndexError when there is none."""
        if k is not None and t is not None:
            raise ValueError("snapshot(): give k or t, not both")
        files = self.snapshot_files
        if not files:
            raise IndexError("%s: no snapshot (snap_NNNNNN.h5): output.snapshots is off, or the run wrote "
                             "none yet" % self.path)
        if t is None:
            k = -1 if k is None else int(k)
        else:
            k = int(np.argmin(np.abs(self.snapshot_times - float(t))))
        if not -len(files) <= k < len(files):
            raise IndexError("%s: snapshot %d, of %d" % (self.path, k, len(files)))
        return Snapshot(files[k])


def load(path):
    """The run folder `path` as a Run (FileNotFoundError when it is not one, ValueError when its run.json
    is not valid)."""
    return Run(path)
