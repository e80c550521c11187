"""series.csv and the campaign tables (points.csv, campaign.csv) as numpy record arrays."""
import csv
import math
import re

import numpy as np

_COLUMN = re.compile(r"^([^\[\]]+?)\s*(?:\[([^\[\]]*)\])?$")


class Series(np.recarray):
    """series.csv as a record array, one field a column, in the CSV's order: `s.mu`, `s["t"]`,
    `s[-1]` (the last row). `"dT_max" in s` tests for a column (not for a value, as an ndarray's `in`)."""

    def __contains__(self, name):
        return name in (self.dtype.names or ())

    @property
    def columns(self):
        """The column names, in the CSV's order."""
        return tuple(self.dtype.names or ())


def parse_header(line):
    """A series.csv header, "t[s],mu[-],..." -> (["t", "mu", ...], {"t": "s", "mu": "-", ...});
    a column without [unit] gets the unit ""."""
    names, units = [], {}
    for k, field in enumerate(line.rstrip("\r\n").split(",")):
        m = _COLUMN.match(field.strip())
        if not m:
            raise ValueError("column %d, %r: not name[unit]" % (k + 1, field))
        name = m.group(1)
        if name in units:
            raise ValueError("column %d: %r appears twice" % (k + 1, name))
        names.append(name)
        units[name] = m.group(2) or ""
    return names, units


def read_series(path):
    """series.csv -> (Series, units). tribosim writes a row at a time, so a last line without its newline
    is a row being written (or cut off by a full disk): it is left out. Any other row whose field count
    differs from the header's is a ValueError naming the file and line."""
    with open(path, newline="") as f:
        text = f.read()
    lines = text.split("\n")
    if not lines[0].strip():
        raise ValueError("%s: empty, no header line" % path)
    try:
        names, units = parse_header(lines[0])
    except ValueError as e:
        raise ValueError("%s: header: %s" % (path, e)) from None
    body = lines[1:-1]  # the last piece follows the last newline: "" for a whole file, else a partial row
    rows = []
    for k, line in enumerate(body):
        fields = line.rstrip("\r").split(",")
        if len(fields) != len(names):
            raise ValueError("%s:%d: %d fields, the header has %d" % (path, k + 2, len(fields), len(names)))
        rows.append(fields)
    try:
        data = np.array(rows, dtype=float) if rows else np.zeros((0, len(names)))
    except ValueError as e:
        raise ValueError("%s: a value that is not a number (%s)" % (path, e)) from None
    series = np.rec.fromarrays([data[:, k] for k in range(len(names))], names=names).view(Series)
    return series, units


def _number(text):
    """A CSV cell as a float ("" is NaN), or None when it is not a number."""
    if text.strip() == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        return None


def read_table(path, convert=True):
    """A CSV file with a header row (points.csv, campaign.csv) as a record array, one field a column.
    With `convert`, a column whose cells are all numbers or empty is float (empty is NaN); any other
    column, and every column without `convert`, is str."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise ValueError("%s: empty, no header line" % path) from None
        rows = [r for r in reader if r]
    if len(set(header)) != len(header):
        raise ValueError("%s: a column name appears twice in the header" % path)
    for k, r in enumerate(rows):
        if len(r) != len(header):
            raise ValueError("%s: row %d has %d fields, the header has %d" % (path, k + 2, len(r), len(header)))
    columns = []
    for k in range(len(header)):
        cells = [r[k] for r in rows]
        numbers = [_number(c) for c in cells] if convert else [None]
        if convert and all(v is not None for v in numbers):
            columns.append(np.array(numbers, dtype=float))
        else:
            columns.append(np.array(cells, dtype=str) if cells else np.zeros(0, dtype=str))
    return np.rec.fromarrays(columns, names=header)
