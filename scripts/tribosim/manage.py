"""Running, watching and collecting a campaign's points (what scripts/campaign does, for every tool that
drives or reads a campaign): the point folders of points.list, their state (new, running, checkpointed,
killed, inconsistent, finished), the campaign lock, the tribosim binary, and the rows of campaign.csv.

Only the standard library, so that `scripts/campaign run`, `slurm` and `status` work where numpy is not
installed (a cluster's login node); collect_row reads the series through the package (numpy).
"""
import bisect
import csv
import fcntl
import json
import math
import os
import shutil
import sys

SCRIPTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # scripts/ (or lib/tribosim/python)
ROOT = os.path.dirname(SCRIPTS)
HERE = SCRIPTS  # (where campaign and campaign-point are)
POINT = os.path.join(SCRIPTS, "campaign-point")

# The steady-state window of mean mu and I (campaign.csv): from the end of the running-in, taken at 2 ms (where
# the paper's H_3c and I are read), to the end of the run; a run shorter than 4 ms averages its second half
# (mu_mean, I_mean). The *_2ms columns keep the paper's window t >= 2 ms whatever the run's length (NaN for a run
# that ends before 2 ms): the same numbers as mu_mean and I_mean for a run of 4 ms or more.
RUNNING_IN = 2e-3
# A point rides the sliding wall (the sample stays with the upper wall, nothing wears) when its mean slip at
# the lower wall over the window, slip_lw, is above this (docs/model.md §7): a wearing rough-wall cell has
# 0.07-0.23, a sample riding a touching row about 1.
RIDING_SLIP = 0.5


def points(folder):
    """The point folders of points.list, whose lines name them relative to the campaign folder (so a campaign
    works from any working directory, and a moved or copied one too)."""
    path = os.path.join(folder, "points.list")
    if not os.path.exists(path):
        sys.exit(f"campaign: {path}: no such file; expand the sweep first (tribosim sweep SWEEP -o {folder})")
    with open(path) as f:
        names = [line.rstrip("\n") for line in f if line.strip()]
    out = []
    for name in names:
        point = os.path.join(folder, name)
        if os.path.isabs(name) or os.path.dirname(os.path.normpath(name)) or not os.path.isdir(point):
            sys.exit(f"campaign: {path}: {name!r} is not a point folder of this campaign (the list names each "
                     f"point relative to the campaign folder); expand the sweep again to rewrite it: "
                     f"tribosim sweep SWEEP -o {folder}")
        out.append(point)
    return out


def refuse_control(what, text):
    """Paths and values that reach a job script or a command line: no control characters (a newline would
    end a line of the script, or of points.list)."""
    if any(ord(c) < 32 or ord(c) == 127 for c in text):
        sys.exit(f"campaign: {what} {text!r} holds a control character; refused")


class CampaignLock:
    """DIR/campaign.lock, held while `campaign run` or `campaign slurm` works on DIR: a second one on the same
    folder stops at once (each point also has its own lock, tribosim.lock)."""

    def __init__(self, folder):
        self.path = os.path.join(folder, "campaign.lock")

    def __enter__(self):
        self.f = open(self.path, "a+")
        try:
            fcntl.flock(self.f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.f.seek(0)
            holder = self.f.read().strip()
            sys.exit(f"campaign: {self.path}: another campaign run works on this folder ({holder}); "
                     f"wait for it, or watch it with scripts/campaign status")
        self.f.seek(0)
        self.f.truncate()
        self.f.write(f"pid {os.getpid()} on {os.uname().nodename}\n")
        self.f.flush()
        return self

    def __exit__(self, *exc):
        self.f.close()
        return False


def parameters(folder):
    with open(os.path.join(folder, "points.csv")) as f:
        return {row["point"]: row for row in csv.DictReader(f)}


def tribosim():
    """The binary: $TRIBOSIM, else this checkout's build/native/tribosim, else the installed one beside this
    script (<prefix>/bin/tribosim for <prefix>/lib/tribosim/python/campaign), else tribosim on the PATH."""
    if "TRIBOSIM" in os.environ:
        binary = os.environ["TRIBOSIM"]
        if not os.path.exists(binary):
            sys.exit(f"campaign: TRIBOSIM={binary}: no such file")
        return binary
    for binary in (os.path.join(ROOT, "build", "native", "tribosim"),
                   os.path.join(HERE, "..", "..", "..", "bin", "tribosim")):
        if os.path.exists(binary):
            return os.path.normpath(binary)
    binary = shutil.which("tribosim")
    if binary is None:
        sys.exit("campaign: no tribosim: not built here (scripts/run builds it), not installed beside this script, "
                 "not on the PATH (TRIBOSIM names one)")
    return binary


def summary(point):
    try:
        with open(os.path.join(point, "run.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def series_rows_on_disk(point):
    """Rows of a point's series.csv (its lines but the header), None when it has none."""
    try:
        with open(os.path.join(point, "series.csv"), "rb") as f:
            return max(0, sum(1 for _ in f) - 1)
    except OSError:
        return None


def state(point):
    s = summary(point)
    if os.path.exists(os.path.join(point, "tribosim.lock")) and (s is None or s.get("status") != "completed"):
        # a lock file alone is left by a killed run; a live run holds it (flock): try it
        try:
            with open(os.path.join(point, "tribosim.lock")) as f:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return "running"
        except OSError:
            pass
    if s is None:
        return "checkpointed" if os.path.exists(os.path.join(point, "checkpoint.h5")) else "new"
    if s.get("status") == "running":
        # run.json says running from a run's start; nobody holds the lock: the run was killed
        return "killed"
    if s.get("status") == "completed":
        # trusted only when the files are what it says (a series cut or replaced after it was written is not)
        rows = series_rows_on_disk(point)
        if s.get("series_rows", 0) and rows != s.get("series_rows"):
            return "inconsistent"
        return "finished"
    if s.get("status") == "interrupted":
        return "checkpointed"
    return s.get("status", "unknown")


def last_time(point):
    """The time of the last row of a point's series.csv (a running point's progress), or None."""
    try:
        with open(os.path.join(point, "series.csv"), "rb") as f:
            f.seek(max(0, os.path.getsize(f.name) - 4096))
            return float(f.read().decode(errors="replace").splitlines()[-1].split(",")[0])
    except (OSError, ValueError, IndexError):
        return None


def read_series(point):
    """A point's series.csv as {column: [values]} (read by the tribosim package), None when it has none."""
    path = os.path.join(point, "series.csv")
    if not os.path.exists(path):
        return None
    from .series import read_series as read_csv

    series, _ = read_csv(path)
    return {name: series[name].tolist() for name in series.columns}


def value_at(series, name, t):
    """The column's value at the last row with time <= t (nan when none, or when the run ended before t); the
    series is a mapping of columns, lists here or a tribosim Series' arrays."""
    ts = series["t"]
    if len(ts) == 0 or ts[-1] < t * (1 - 1e-9) or name not in series:
        return math.nan
    k = bisect.bisect_right(ts, t * (1 + 1e-9)) - 1
    return float(series[name][k]) if k >= 0 else math.nan


def window(series, name, start):
    """The column's values at the rows with t >= start (a relative 1e-9 below start counts: the times are sums
    of steps), [] when the series has no such column."""
    if name not in series:
        return []
    return [v for t, v in zip(series["t"], series[name]) if t >= start * (1 - 1e-9)]


def stats(values):
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return math.nan, math.nan
    m = sum(values) / len(values)
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / len(values))


def resolved_number(j, key):
    try:
        return float(j["resolved"][key]["value"])
    except (KeyError, ValueError, TypeError):
        return math.nan


def collect_row(point, params):
    name = os.path.basename(point.rstrip("/"))
    row = {"point": name}
    row.update({k: v for k, v in params.get(name, {}).items() if k != "point"})
    j = summary(point) or {}
    row["P_MPa"] = resolved_number(j, "walls.upper.y.pressure") / 1e6
    row["V_m_s"] = resolved_number(j, "walls.lower.x.velocity")
    row["gamma_N"] = resolved_number(j, "laws.sample.gamma")
    row["eta"] = resolved_number(j, "laws.sample.eta")
    row["packing_seed"] = resolved_number(j, "packing.seed")
    row["status"] = state(point)
    # (the whole point's cost: its preparation and every segment of its shear)
    shear = sum(s.get("wall_time_s", 0.0) for s in j.get("segments", [])) or j.get("wall_time_s", math.nan)
    row["wall_time_s"] = shear + (j.get("preparation") or {}).get("wall_time_s", 0.0)
    s = read_series(point)
    if not s or not s["t"]:
        return row
    t_end = s["t"][-1]
    start = RUNNING_IN if t_end >= 2 * RUNNING_IN else 0.5 * t_end
    row["t_end_ms"] = 1e3 * t_end
    row["mu_window_ms"] = f"{1e3 * start:g}-{1e3 * t_end:g}"
    row["mu_mean"], row["mu_std"] = stats(window(s, "mu", start))
    # the ratio of the window's mean forces: steadier than the mean of the per-step ratio at a low load
    if "F_t" in s and "F_n" in s:
        ft, _ = stats(window(s, "F_t", start))
        fn, _ = stats(window(s, "F_n", start))
        row["mu_forces"] = ft / fn if fn else math.nan
    # the paper's window, t >= 2 ms to the end, for every run that reaches 2 ms (the mean of the rows, as mu_mean)
    reaches = t_end >= RUNNING_IN * (1 - 1e-9)
    row["mu_mean_2ms"] = stats(window(s, "mu", RUNNING_IN))[0] if reaches else math.nan
    row["beta_2ms"] = value_at(s, "beta", RUNNING_IN)
    row["beta_final"] = s["beta"][-1] if "beta" in s else math.nan
    row["H3c_h_2ms"] = value_at(s, "H_3c_over_h", RUNNING_IN) if "H_3c_over_h" in s else math.nan
    row["H3c_h_end"] = s["H_3c_over_h"][-1] if "H_3c_over_h" in s else math.nan
    if "I" in s:  # the inertial number over the same window (after 2 ms in a full run; NaN while no third body)
        row["I_mean"], _ = stats(window(s, "I", start))
        row["I_mean_2ms"] = stats(window(s, "I", RUNNING_IN))[0] if reaches else math.nan
    if "slip_lw" in s:  # the riding indicator over the window: about 1 when the sample rides the sliding wall
        row["slip_lw_mean"], _ = stats(window(s, "slip_lw", start))
        row["rides"] = int(row["slip_lw_mean"] > RIDING_SLIP)
    row["dT_max_final_K"] = s["dT_max"][-1] if "dT_max" in s else math.nan
    row["T_uw_minus_T_lw_final_K"] = s["T_uw_minus_T_lw"][-1] if "T_uw_minus_T_lw" in s else math.nan
    return row


COLUMNS = ["point", "P_MPa", "V_m_s", "gamma_N", "eta", "packing_seed", "t_end_ms", "mu_mean", "mu_std", "mu_forces",
           "mu_window_ms", "mu_mean_2ms", "beta_2ms", "beta_final", "H3c_h_2ms", "H3c_h_end", "I_mean", "I_mean_2ms",
           "slip_lw_mean", "rides", "dT_max_final_K", "T_uw_minus_T_lw_final_K", "wall_time_s", "status"]


def point_cost(point):
    """What a point has cost and has to do, from its files: state, simulated time done and planned (s; None
    when not known), wall seconds of its shear (every segment) and of its preparation."""
    s = state(point)
    j = summary(point) or {}
    done = last_time(point) if s == "running" else j.get("simulated_time_s")
    planned = resolved_number(j, "time.duration")
    shear = sum(seg.get("wall_time_s", 0.0) for seg in j.get("segments", [])) or j.get("wall_time_s", 0.0)
    prep = (j.get("preparation") or {}).get("wall_time_s", 0.0)
    return {"point": point, "state": s, "done": done, "planned": None if math.isnan(planned) else planned,
            "shear_wall": shear, "prep_wall": prep}


def projection(costs):
    """The wall seconds each point still needs (None for a finished one, or when nothing is known), from the
    finished points' mean cost: shear wall seconds per simulated second, and a preparation for a point not
    started; a point whose planned time is not known yet (never started) is taken to plan what the others do.
    Returns (seconds per point, the finished points' rate in wall s per simulated s, their mean preparation)."""
    finished = [c for c in costs if c["state"] == "finished" and c["done"] and c["shear_wall"] > 0]
    if not finished:
        return [None] * len(costs), None, None
    rate = sum(c["shear_wall"] for c in finished) / sum(c["done"] for c in finished)
    prep = sum(c["prep_wall"] for c in finished) / len(finished)
    plans = [c["planned"] for c in costs if c["planned"]]
    default_plan = max(plans) if plans else None
    left = []
    for c in costs:
        plan = c["planned"] or default_plan
        if c["state"] == "finished" or plan is None:
            left.append(None)
            continue
        done = c["done"] or 0.0
        left.append(max(0.0, plan - done) * rate + (prep if done == 0.0 else 0.0))
    return left, rate, prep


def duration_text(seconds):
    """A wall time for people: 45 s, 12 min, 3.4 h."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"

