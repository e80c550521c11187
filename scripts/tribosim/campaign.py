"""A campaign folder (tribosim sweep): points.csv, points.list, campaign.csv and one run folder a point."""
import os

from .run import load
from .series import read_table


class Campaign:
    """A campaign folder. `path`; `points` (points.csv as a record array: the point name and each axis'
    value, "5 MPa" as written, a column of plain numbers as float); `names` (the points, in points.list's
    order, else points.csv's); `results` (campaign.csv, written by `scripts/campaign collect DIR`, as a
    record array); `point_dir(name)`, `run(name)` (that point's Run) and `runs()` (the points run so far)."""

    def __init__(self, path):
        self.path = os.fspath(path)
        if not os.path.isdir(self.path):
            raise FileNotFoundError("%s: no such campaign folder" % self.path)
        points_csv = os.path.join(self.path, "points.csv")
        if not os.path.isfile(points_csv):
            hint = "; it has run.json: a run folder (tribosim.load)" if os.path.isfile(
                os.path.join(self.path, "run.json")) else ""
            raise FileNotFoundError("%s: not a campaign folder: no points.csv (tribosim sweep SWEEP -o %s "
                                    "writes it)%s" % (self.path, self.path, hint))
        self.points = read_table(points_csv)
        if "point" not in (self.points.dtype.names or ()):
            raise ValueError("%s: no column point" % points_csv)
        listed = os.path.join(self.path, "points.list")
        if os.path.isfile(listed):
            with open(listed) as f:
                names = [line.rstrip("\n") for line in f if line.strip()]
        else:
            names = [str(p) for p in self.points.point]
        for name in names:
            if os.path.isabs(name) or os.path.dirname(os.path.normpath(name)) or name in (".", ".."):
                raise ValueError("%s: %r is not a point folder's name (points.list names each point "
                                 "relative to the campaign folder)" % (listed, name))
        self.names = tuple(names)
        self._results = None

    def __repr__(self):
        return "<Campaign %s: %d points>" % (self.path, len(self.names))

    def __len__(self):
        return len(self.names)

    @property
    def results(self):
        """campaign.csv as a record array (FileNotFoundError before `scripts/campaign collect DIR`)."""
        if self._results is None:
            path = os.path.join(self.path, "campaign.csv")
            if not os.path.isfile(path):
                raise FileNotFoundError("%s: no campaign.csv yet (scripts/campaign collect %s writes it)"
                                        % (self.path, self.path))
            self._results = read_table(path)
        return self._results

    def point_dir(self, name):
        """The folder of the point `name` (KeyError for a name that is not a point of the campaign)."""
        if name not in self.names:
            raise KeyError("%s: no point %r (points: %s)" % (self.path, name, ", ".join(self.names[:5]) +
                                                             (", ..." if len(self.names) > 5 else "")))
        return os.path.join(self.path, name)

    def run(self, name):
        """The point `name` as a Run (FileNotFoundError while it has not been run)."""
        return load(self.point_dir(name))

    def runs(self):
        """(name, Run) of each point that has a run.json (started or finished), in the points' order."""
        for name in self.names:
            if os.path.isfile(os.path.join(self.path, name, "run.json")):
                yield name, load(os.path.join(self.path, name))


def load_campaign(path):
    """The campaign folder `path` as a Campaign (FileNotFoundError when it has no points.csv)."""
    return Campaign(path)
