"""A resolved deck value with its SI unit, read from run.json or from run.h5's /deck text."""
import re
from typing import NamedTuple, Union

# "1e+07 Pa", "-0.5", "nan", "10 W/(m K)": a leading number, then the unit after white space.
_NUMBER_UNIT = re.compile(r"^\s*([-+]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|nan))(?:\s+(.*?))?\s*$",
                          re.IGNORECASE)


class Quantity(NamedTuple):
    """One deck key's resolved value: `value` is a float for a number (in SI), a bool, a str, or None
    for a key the deck leaves unset; `unit` is its SI unit ("" for a dimensionless or non-numeric key)."""

    value: Union[float, bool, str, None]
    unit: str = ""

    def __float__(self):
        if isinstance(self.value, bool) or not isinstance(self.value, float):
            raise TypeError("Quantity %r is not a number" % (self.value,))
        return self.value

    def __str__(self):
        if self.value is None:
            return "(unset)"
        text = "%.15g" % self.value if isinstance(self.value, float) else str(self.value)
        return text + (" " + self.unit if self.unit else "")

    @classmethod
    def from_json(cls, entry):
        """run.json's {"value": v, "unit": u}: a number becomes a float, "" (tribosim's unset key) None."""
        if not isinstance(entry, dict) or "value" not in entry:
            raise ValueError("a resolved deck entry is {\"value\": ..., \"unit\": ...}, not %r" % (entry,))
        v, unit = entry["value"], entry.get("unit", "") or ""
        if isinstance(v, bool) or v is None:
            return cls(v, unit)
        if isinstance(v, (int, float)):
            return cls(float(v), unit)
        if isinstance(v, str):
            return cls(v if v != "" else None, unit)
        raise ValueError("a resolved deck value is a number, bool or string, not %r" % (v,))

    @classmethod
    def parse(cls, text):
        """run.h5's /deck attribute text, "value unit" ("1e+07 Pa", "true", "czm", ""): a leading number
        becomes a float and the rest its unit, true/false a bool, "" None, anything else a str (so a
        string value that starts with a number, e.g. a title "3 disks", reads as a number: prefer run.json)."""
        if isinstance(text, bytes):
            text = text.decode("utf-8", "replace")
        text = str(text)
        if text.strip() == "":
            return cls(None, "")
        if text.strip() in ("true", "false"):
            return cls(text.strip() == "true", "")
        m = _NUMBER_UNIT.match(text)
        if m:
            return cls(float(m.group(1)), m.group(2) or "")
        return cls(text, "")

    def is_number(self):
        """True when the value is a float (not a bool, str or None)."""
        return isinstance(self.value, float) and not isinstance(self.value, bool)
