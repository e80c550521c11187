"""The snapshot files snap_NNNNNN.h5: per-disk arrays and, with output.contacts, the contact network."""
import os
import re

_SNAP = re.compile(r"^snap_(\d{6,})\.h5$")


def snapshot_files(folder):
    """The snap_NNNNNN.h5 files of a folder, in the order of their number."""
    found = []
    for name in os.listdir(folder):
        m = _SNAP.match(name)
        if m:
            found.append((int(m.group(1)), os.path.join(folder, name)))
    return [path for _, path in sorted(found)]


def _text(v):
    return v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)


def _split_top_level(text):
    """Split at the commas that are outside parentheses."""
    parts, depth, start = [], 0, 0
    for k, c in enumerate(text):
        depth += (c == "(") - (c == ")")
        if c == "," and depth == 0:
            parts.append(text[start:k])
            start = k + 1
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def parse_law_codes(text):
    """The `codes` attribute of contacts/law, "0 coulomb (docs/model.md 4.1), 1 cohesive (...), 2 intact
    czm bond (4.3)" -> {0: "coulomb", 1: "cohesive", 2: "intact czm bond"} (the remarks in parentheses
    dropped). A part that does not start with a code is a ValueError."""
    codes = {}
    for part in _split_top_level(_text(text)):
        m = re.match(r"^(-?\d+)\s+(.*)$", part)
        if not m:
            raise ValueError("law codes %r: %r does not start with a code" % (text, part))
        codes[int(m.group(1))] = re.sub(r"\s*\(.*\)\s*$", "", m.group(2)).strip()
    return codes


class _Arrays:
    """Arrays read by name as attributes or items: `a.x`, `a["x"]`, `"x" in a`, `a.keys()`."""

    def __init__(self, arrays, units):
        self._arrays = arrays
        self.units = units

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._arrays[name]
        except KeyError:
            raise AttributeError("%s has no array %r (it has: %s)"
                                 % (self._what(), name, ", ".join(self._arrays))) from None

    def __getitem__(self, name):
        try:
            return self._arrays[name]
        except KeyError:
            raise KeyError("%s has no array %r (it has: %s)" % (self._what(), name, ", ".join(self._arrays))) from None

    def __contains__(self, name):
        return name in self._arrays

    def keys(self):
        return self._arrays.keys()

    def items(self):
        return self._arrays.items()


class Contacts(_Arrays):
    """The contact network of a snapshot's last step (group contacts): per contact `i`, `j` (indices of
    the two disks into the snapshot's arrays), `R_n`, `R_t` (N, impulse / h), `law`, `beta`, and any
    other dataset of the group (e.g. `xyz`, 2M x 3 endpoints, and `connectivity` for the XDMF index).
    `law_codes` maps a law code to its meaning ({0: "coulomb", 1: "cohesive", 2: "intact czm bond"}),
    `law_text` is the attribute as written. len() is the number of contacts."""

    def __init__(self, arrays, units, law_text, where):
        super().__init__(arrays, units)
        self.law_text = law_text
        self.law_codes = parse_law_codes(law_text) if law_text else {}
        self._where = where

    def _what(self):
        return self._where

    def __len__(self):
        return len(self._arrays["i"]) if "i" in self._arrays else 0

    def __repr__(self):
        return "<Contacts %d of %s>" % (len(self), self._where)


class Snapshot(_Arrays):
    """One snapshot file: `t` (s), `step` (None when the file has none), `index` (its NNNNNN), the
    per-disk arrays by name (`x`, `y`, `r` in m, `vx`, `vy` in m/s, `omega` in rad/s, `kind`: 0 first
    body, 1 third body, 2 wall disk; `beta_i` with bonds, `T` (K) with heat, `xyz`, `connectivity`, and
    any other dataset of the group, e.g. the velocity vector `v`, N x 3),
    `units` (array name -> unit attribute, "" when it has none), `contacts` (a Contacts, or None when
    the file has no contacts group) and `n`, the number of disks."""

    def __init__(self, path):
        import h5py

        self.path = os.fspath(path)
        self.name = os.path.splitext(os.path.basename(self.path))[0]
        m = _SNAP.match(os.path.basename(self.path))
        self.index = int(m.group(1)) if m else None
        try:
            f = h5py.File(self.path, "r")
        except OSError as e:
            raise ValueError("%s: not a readable HDF5 file (%s)" % (self.path, e)) from None
        with f:
            if self.name in f and isinstance(f[self.name], h5py.Group):
                g = f[self.name]
            else:
                groups = [k for k in f if isinstance(f[k], h5py.Group)]
                if len(groups) != 1:
                    raise ValueError("%s: no group /%s (a snapshot holds one group, named as its file)"
                                     % (self.path, self.name))
                g = f[groups[0]]
            if "t" not in g.attrs:
                raise ValueError("%s: group %s has no attribute t (the snapshot's time)" % (self.path, g.name))
            self.t = float(g.attrs["t"])
            self.step = int(g.attrs["step"]) if "step" in g.attrs else None
            arrays, units = {}, {}
            for k, v in g.items():
                if isinstance(v, h5py.Dataset):
                    arrays[k] = v[()]
                    units[k] = _text(v.attrs.get("unit", ""))
            super().__init__(arrays, units)
            self.contacts = None
            if "contacts" in g and isinstance(g["contacts"], h5py.Group):
                c = g["contacts"]
                carrays, cunits = {}, {}
                for k, v in c.items():
                    if isinstance(v, h5py.Dataset):
                        carrays[k] = v[()]
                        cunits[k] = _text(v.attrs.get("unit", ""))
                codes = c["law"].attrs.get("codes", "") if "law" in c else c.attrs.get("codes", "")
                self.contacts = Contacts(carrays, cunits, _text(codes), "%s contacts" % self.path)

    def _what(self):
        return self.path

    @property
    def n(self):
        """The number of disks (the sample's, then the walls')."""
        return len(self._arrays["x"]) if "x" in self._arrays else 0

    def __repr__(self):
        return "<Snapshot %s t=%g s step=%s, %d disks>" % (self.name, self.t, self.step, self.n)
