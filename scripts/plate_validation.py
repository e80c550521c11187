#!/usr/bin/python3
"""plate_validation.py: the paper's static thermal validation (§4.2, docs/model.md §6) as a report.

What it does
------------
Runs tribosim on a plate deck (decks/validation/plate-square.yaml or plate-random.yaml: 6241 disks,
T_0 = 300 K, the bottom row held at T_s = 1000 K, the other edges adiabatic, mechanics off) once per
thermal time step and integrator (`--set "time.h=<dt> s" --set thermal.integrator=<explicit|implicit>`),
reads the snapshots (`snap_NNNNNN.h5`: attribute `t`, datasets `x`, `y`, `r`, `kind`, `T`) and the wall
time of each run (`run.json`), and compares the temperature histories at 0.75 mm and 2.25 mm from the
heated edge with

  (a) the exact 1D slab solution: Dirichlet T_s at y = 0, adiabatic at y = L, T_0 at t = 0,
      T(y, t) = T_s + (T_0 - T_s) sum_n 4 / ((2n+1) pi) sin(l_n y) exp(-alpha l_n^2 t),
      l_n = (2n+1) pi / (2 L), alpha = k / (rho c);
  (b) a fine finite-difference solution of the continuum heat equation (paper eq. 12): 2000 cells over L,
      Crank-Nicolson with Rannacher start-up (backward-Euler half steps), time step 0.1 ms. The plate's
      problem is uniform in x (heated along its whole bottom, adiabatic sides), so the 2D solution of
      eq. 12 is this 1D one; (b) is an independent check of (a) (they agree to a few mK).

Choices
-------
- Heights are measured from the heated row's centre line: y_ref = mean y of the lower wall's disks
  (kind 2, the lower half of the wall disks). The slab runs from y_ref (the Dirichlet line: the heated
  row's centres are the fixed nodes of the network) to L = max over the sample of (y_i + r_i) - y_ref,
  the sample's top edge: on the square stack that is half a spacing above the top row's centre,
  L = 157 r = 2.983 mm, exactly the adiabatic edge of the 5-point scheme the network is (H^c, nu = 4);
  on the random stack it is the upper wall's inner tangent. `--slab-length` overrides it.
- Probe temperature T_sim = mean T of the sample's disks (kind != 2) whose centre is within one own
  radius of the probe height (|y_i - y_ref - p| <= r_i). On the square stack that is exactly one row
  (79 disks: y = 0.760 mm for 0.75 mm, 2.242 mm for 2.25 mm). When the snapshots carry the contact
  network (output.contacts: true), disks without an intact bond at t = 0 (the random stack's rattlers:
  they exchange no heat, so they stay at T_0) are left out; their number is printed.
- The references are sampled the same way: T_exact = mean over the probe's disks of the exact solution at
  each disk's own centre (likewise T_fd), so the error measures the model, not the probe's offset from
  the nominal height. The nominal-height values are in the extra columns T_exact_nominal_K.
- On a square stack the script also solves the stack's own particle network exactly, for the run's
  integrator and step (T_net_K; see lattice_network): T_sim - T_net is then the implementation's error
  (round-off), T_net - T_exact the model's (the 2r spacing, nu, the time step). NaN on a random stack.
- Material (k_th, rho, c) and T_0, T_s are read from the run's resolved deck (run.json, by the tribosim
  package) when present, else from the options (defaults: Table 1, 300 K, 1000 K).
- error_K = T_sim_K - T_exact_K. The summary gives per run and probe the largest |error| over the
  snapshots after t = 0 and its RMS; the plot shows the largest |error| against the run's wall time.
- A run tribosim refuses (exit 2: a bad deck or override) is reported as refused and skipped, and one
  that fails (exit 3, e.g. an explicit step needing more than thermal.max_substeps sub-steps) as failed;
  the script goes on with the others. tribosim does not refuse explicit steps above the stability bound:
  it splits them into ceil(dt / (0.9 bound)) sub-steps, so an explicit run at a large time step is an
  explicit run at 0.9 of the bound (on a square stack the run's info line gives the sub-steps).

Outputs (in --out)
------------------
  plate_validation.csv          the table: probe_mm, t_s, T_sim_K, T_exact_K, error_K, wall_s, then
                                dt_s, integrator, T_fd_K, T_net_K, T_exact_nominal_K, y_probe_mm, n_probe
  plate_validation_summary.csv  per run and probe: max |error|, RMS error, wall time, status
  plate_validation_error.png    max |error| at both probes against wall time, per integrator
  plate_validation_history.png  T(t) at both probes: every run, exact and FD
  runs/<integrator>_dt<dt>/     tribosim's output directory of each run

How to run
----------
  /usr/bin/python3 scripts/plate_validation.py decks/validation/plate-square.yaml
  /usr/bin/python3 scripts/plate_validation.py decks/validation/plate-random.yaml \\
      --out results/plate-random --dt 2e-5,5e-5,5e-4 --integrators explicit,implicit --jobs 2
  /usr/bin/python3 scripts/plate_validation.py decks/validation/plate-square.yaml --quick   # smoke test
  /usr/bin/python3 scripts/plate_validation.py --selftest   # reference solutions + table/plot, no tribosim
Options: --tribosim PATH (default build/native/tribosim), --dt LIST (s), --integrators LIST,
--duration S, --snap-interval S, --probes LIST (mm), --no-run (re-read runs already in --out),
--jobs N (runs at once, default 1), --set KEY=VALUE (more tribosim overrides, repeatable). Exit status: 0 when every requested run either ran or was refused
with exit 2, 1 when a run failed otherwise.
"""

import argparse
import csv
import glob
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tribosim  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Table 1 (docs/model.md §1) and the plate's temperatures (§4.2), used when the run's deck does not say.
DEFAULTS = {"k_th": 10.0, "rho": 1750.0, "c": 1500.0, "T0": 300.0, "Ts": 1000.0}  # W/(m K), kg/m^3, J/(kg K), K, K


# ---------------------------------------------------------------------------------------------------------
# Reference solutions
# ---------------------------------------------------------------------------------------------------------

def slab_exact(y, t, L, alpha, T0, Ts):
    """Exact 1D slab: T(0, t) = Ts, dT/dy(L, t) = 0, T(y, 0) = T0. y in m (array), t in s, L in m."""
    y = np.asarray(y, dtype=float)
    if t <= 0.0:
        return np.where(y <= 0.0, Ts, T0)
    # terms until alpha l_n^2 t > 40 (exp < 4e-18), at least 1, at most 200000
    l_max = math.sqrt(40.0 / (alpha * t))
    n_terms = int(min(200000, max(1, math.ceil(l_max * 2.0 * L / math.pi / 2.0) + 1)))
    n = np.arange(n_terms)
    lam = (2 * n + 1) * math.pi / (2.0 * L)  # 1/m
    coef = 4.0 / ((2 * n + 1) * math.pi) * np.exp(-alpha * lam ** 2 * t)
    s = np.sin(np.outer(np.clip(y, 0.0, L), lam)) @ coef
    return Ts + (T0 - Ts) * s


class SlabFD:
    """Fine finite differences of eq. 12 on the slab [0, L]: vertex grid y_j = j L / N, T_0 = Ts (Dirichlet),
    ghost node T_{N+1} = T_{N-1} (adiabatic), Crank-Nicolson in time with 4 backward-Euler half steps first
    (Rannacher) to damp the initial jump at y = 0. solve(times) returns T on the grid at each time."""

    def __init__(self, L, alpha, T0, Ts, n_cells=2000, dt=1e-4):
        from scipy.linalg import solve_banded
        self.solve_banded = solve_banded
        self.L, self.alpha, self.T0, self.Ts, self.N, self.dt = L, alpha, T0, Ts, n_cells, dt
        self.y = np.linspace(0.0, L, n_cells + 1)  # m

    def _operator(self):
        # A T for the unknowns j = 1..N: (T_{j-1} - 2 T_j + T_{j+1}) alpha / dy^2, ghost at N+1
        N = self.N
        c = self.alpha / (self.L / N) ** 2
        lower = np.full(N, c)            # coefficient of T_{j-1}
        diag = np.full(N, -2.0 * c)
        upper = np.full(N, c)            # coefficient of T_{j+1}
        lower[-1] = 2.0 * c              # j = N: T_{N-1} twice (ghost)
        upper[-1] = 0.0
        return lower, diag, upper, c

    def _step(self, u, dt, theta):
        # (I - theta dt A) u+ = (I + (1 - theta) dt A) u + dt bc, on the unknowns j = 1..N
        lower, diag, upper, c = self._operator()
        Au = diag * u
        Au[1:] += lower[1:] * u[:-1]
        Au[:-1] += upper[:-1] * u[1:]
        Au[0] += c * self.Ts             # the Dirichlet node j = 0
        rhs = u + (1.0 - theta) * dt * Au + theta * dt * c * self.Ts * np.eye(1, len(u), 0)[0]
        ab = np.zeros((3, len(u)))
        ab[0, 1:] = -theta * dt * upper[:-1]
        ab[1, :] = 1.0 - theta * dt * diag
        ab[2, :-1] = -theta * dt * lower[1:]
        return self.solve_banded((1, 1), ab, rhs)

    def solve(self, times):
        times = np.asarray(times, dtype=float)
        u = np.full(self.N, self.T0)
        t = 0.0
        started = False
        out = []
        for t_out in times:
            while t_out - t > 1e-12 * max(1.0, t_out):
                if not started:
                    h = min(self.dt, t_out - t)
                    for _ in range(4):   # Rannacher: 4 backward-Euler half steps of the first two steps
                        u = self._step(u, h / 2.0, 1.0)
                        t += h / 2.0
                    started = True
                    continue
                n = max(1, math.ceil((t_out - t) / self.dt - 1e-9))
                h = (t_out - t) / n
                for _ in range(n):
                    u = self._step(u, h, 0.5)
                t = t_out
            out.append(np.concatenate([[self.Ts], u]) if t_out > 0 else
                       np.concatenate([[self.Ts], np.full(self.N, self.T0)]))
        return np.array(out)

    def at(self, grid_T, y):
        return np.interp(np.clip(y, 0.0, self.L), self.y, grid_T)


def lattice_network(snap, sample, heated, y_ref, params, nu_given, integrator, dt, times):
    """The square stack's own particle network, solved exactly for the run's integrator and step: what a
    correct tribosim must give to round-off (so T_sim - T_net is the implementation's error and T_net -
    T_exact the model's). None unless the sample is a square lattice above a straight heated row, with
    nu given (thermal.nu) or the packing's mean coordination (coordination: mean).
    Every bond has H = pi k L_z / nu, so every column is the same 1D chain: rows j = 1..M at 2r j above
    the heated row (j = 0, held at Ts), C dT_j/dt = H (T_j-1 - 2 T_j + T_j+1), the top row with one
    neighbour. nu_mean = bonds counted on the particles (the sample and, with hold_below, the heated row;
    bonds to walls included) / their number, as core::init_thermal. Explicit: ceil(dt / (0.9 bound)) equal
    sub-steps, bound = C / (4 H), as core::thermal_step; implicit: backward Euler; auto: explicit when
    dt <= 0.9 bound."""
    from scipy.spatial import cKDTree
    _, x, y, r, kind, _ = snap
    rs = r[sample]
    if not np.allclose(rs, rs[0], rtol=1e-9):
        return None
    r0 = float(rs[0])
    j = (y[sample] - y_ref) / (2 * r0)
    if not np.allclose(j, np.round(j), atol=1e-6) or np.any(np.abs(y[heated] - y_ref) > 1e-6 * r0):
        return None
    M = int(np.round(j).max())
    if sorted(set(np.round(j).astype(int))) != list(range(1, M + 1)):
        return None
    if nu_given is None:
        # neighbours at a gap below 0.1 r (bonded), counted on the particles
        tree = cKDTree(np.c_[x, y])
        pairs = tree.query_pairs(2.05 * r0, output_type="ndarray")
        gap = np.hypot(*(np.c_[x, y][pairs[:, 0]] - np.c_[x, y][pairs[:, 1]]).T) - r[pairs[:, 0]] - r[pairs[:, 1]]
        pairs = pairs[gap < 0.1 * r0]
        deg = np.bincount(pairs.ravel(), minlength=len(x))
        particles = kind != 2
        nu = float(deg[particles].sum()) / particles.sum()
    else:
        nu = nu_given
    a = params["k_th"] / (nu * params["rho"] * params["c"] * r0 ** 2)  # H / C, 1/s
    A = np.zeros((M, M))
    for i in range(M):
        A[i, i] = -2.0 * a
        if i > 0:
            A[i, i - 1] = a
        if i < M - 1:
            A[i, i + 1] = a
    A[M - 1, M - 1] = -a                 # the top row: one neighbour
    b = np.zeros(M)
    b[0] = a * params["Ts"]
    bound = 1.0 / (4.0 * a)
    if integrator == "auto":
        integrator = "explicit" if dt <= 0.9 * bound else "implicit"
    if integrator == "explicit":
        n_sub = max(1, math.ceil(dt / (0.9 * bound)))
        hs = dt / n_sub
        P = np.eye(M) + hs * A
        P = np.linalg.matrix_power(P, n_sub)
        integrator = f"explicit, {n_sub} sub-steps per step"
        q = np.zeros(M)
        for _ in range(n_sub):
            q = q + hs * (A @ q + b)      # the affine part of n_sub sub-steps from 0
    else:
        integrator = "implicit"
        inv = np.linalg.inv(np.eye(M) - dt * A)
        P = inv
        q = inv @ (dt * b)
    T = np.full(M, params["T0"])
    out, step = [], 0
    for t in times:
        n = int(round(t / dt))
        while step < n:
            T = P @ T + q
            step += 1
        out.append(np.concatenate([[params["Ts"]], T]))
    return {"rows_T": np.array(out), "r": r0, "nu": nu, "bound": bound, "integrator": integrator}


# ---------------------------------------------------------------------------------------------------------
# Runs and their outputs
# ---------------------------------------------------------------------------------------------------------

def run_dir_name(integrator, dt):
    return f"{integrator}_dt{dt:.3g}s".replace("+", "")


def launch(tribosim, deck, out_dir, integrator, dt, duration, snap_interval, extra_sets=()):
    """Starts one tribosim run; returns (Popen, start time)."""
    os.makedirs(out_dir, exist_ok=True)
    cmd = [tribosim, "run", deck, "-o", out_dir, "-q", "--overwrite",
           "--set", f"time.h={dt:.12g} s",
           "--set", f"thermal.integrator={integrator}",
           "--set", f"output.snapshots.interval={snap_interval:.12g} s"]
    if duration is not None:
        cmd += ["--set", f"time.duration={duration:.12g} s"]
    for kv in extra_sets:
        cmd += ["--set", kv]
    with open(os.path.join(out_dir, "command.txt"), "w") as f:
        f.write(" ".join(f"'{c}'" if " " in c else c for c in cmd) + "\n")
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return p, time.monotonic(), cmd


def read_params(run_dir, opts):
    """k_th, rho, c, T0, Ts from the run's resolved deck (SI) when there, else the options."""
    p = {"k_th": opts.k_th, "rho": opts.rho, "c": opts.c, "T0": opts.T0, "Ts": opts.Ts}
    keys = {"k_th": ["material.k_th"], "rho": ["material.rho"], "c": ["material.c"],
            "T0": ["thermal.T0"], "nu": ["thermal.nu"], "Ts": ["thermal.fixed.lower", "thermal.hold_T"], "hold_below": ["thermal.hold_below"]}
    try:
        deck = tribosim.load(run_dir).deck
    except (FileNotFoundError, ValueError, OSError):
        deck = {}
    found = {}
    for name, ks in keys.items():
        for k in ks:
            q = deck.get(k)
            if q is not None and q.is_number() and not math.isnan(q.value):
                found[name] = q.value
                break
    p.update(found)
    return p, sorted(found)


def read_snapshots(run_dir):
    """[(t, x, y, r, kind, T)] of the run's snapshots in time order, and the disks with an intact bond in the
    first snapshot's contact network (None when the snapshots carry no contacts)."""
    snaps, bonded = [], None
    for path in tribosim.snapshot_files(run_dir):
        g = tribosim.Snapshot(path)
        if "T" not in g:
            raise RuntimeError(f"{path}: no dataset T (a build without the thermal model?)")
        snaps.append((g.t, g.x, g.y, g.r, g.kind, g.T))
        c = g.contacts
        if bonded is None and c is not None and "law" in c:
            intact = c.law == 2
            bonded = np.zeros(g.n, dtype=bool)
            bonded[c.i[intact]] = True
            bonded[c.j[intact]] = True
    order = sorted(range(len(snaps)), key=lambda k: snaps[k][0])
    return [snaps[k] for k in order], bonded


def read_wall_time(run_dir, fallback):
    try:
        j = tribosim.load(run_dir).info
    except (FileNotFoundError, ValueError):
        return fallback
    for k in ("wall_s", "wall_time_s"):
        if k in j:
            return float(j[k])
    return fallback


def geometry(snap, slab_length=None, hold_below=None):
    """y_ref (heated row's centre line), L (slab length), sample and heated masks, from one snapshot. The
    heated row: the disks held by thermal.hold_below when the deck has it, else the lower wall (kind 2, the
    lower half of the wall disks)."""
    _, x, y, r, kind, _ = snap
    wall = kind == 2
    if hold_below is not None:
        heated = y < hold_below
    elif wall.any():
        mid = 0.5 * (y[wall].min() + y[wall].max())
        heated = wall & (y <= mid + 1e-12)
    else:
        raise RuntimeError("no wall disks (kind 2) and no thermal.hold_below: where is the heated row?")
    if not heated.any():
        raise RuntimeError("the heated row is empty")
    y_ref = float(np.mean(y[heated]))
    sample = ~wall & ~heated
    L = slab_length if slab_length else float(np.max(y[sample] + r[sample]) - y_ref)
    return y_ref, L, sample, heated


def analyse_run(run_dir, meta, opts, probes_m, fd_cache):
    """Rows of the table for one run, and the run's parameters."""
    snaps, bonded = read_snapshots(run_dir)
    if not snaps:
        raise RuntimeError(f"{run_dir}: no snapshots")
    params, from_deck = read_params(run_dir, opts)
    y_ref, L, sample, lower = geometry(snaps[0], opts.slab_length, params.get("hold_below"))
    alpha = params["k_th"] / (params["rho"] * params["c"])
    times = [s[0] for s in snaps]
    key = (round(L, 12), alpha, params["T0"], params["Ts"], tuple(np.round(times, 12)))
    if key not in fd_cache:
        fd = SlabFD(L, alpha, params["T0"], params["Ts"], opts.fd_cells, opts.fd_dt)
        fd_cache[key] = (fd, fd.solve(times))
    fd, fd_T = fd_cache[key]
    net = lattice_network(snaps[0], sample, lower, y_ref, params, params.get("nu"), meta["integrator"], meta["dt"],
                          times)
    # disks without an intact bond at t = 0 (rattlers of a random stack) never warm up: left out of the probes
    isolated = sample & ~bonded if bonded is not None else np.zeros_like(sample)
    probe_set = sample & ~isolated
    rows = []
    for k, (t, x, y, r, kind, T) in enumerate(snaps):
        h = y - y_ref
        for p in probes_m:
            sel = probe_set & (np.abs(h - p) <= r)
            if not sel.any():
                raise RuntimeError(f"{run_dir}: no sample disk within one radius of {p * 1e3:g} mm")
            T_sim = float(np.mean(T[sel]))
            T_ex = float(np.mean(slab_exact(h[sel], t, L, alpha, params["T0"], params["Ts"])))
            T_fd = float(np.mean(fd.at(fd_T[k], h[sel])))
            T_net = float(np.mean(net["rows_T"][k][np.round(h[sel] / (2 * net["r"])).astype(int)])) if net else float("nan")
            T_nom = float(slab_exact(np.array([p]), t, L, alpha, params["T0"], params["Ts"])[0])
            rows.append({
                "probe_mm": round(p * 1e3, 9), "t_s": t, "T_sim_K": T_sim, "T_exact_K": T_ex, "error_K": T_sim - T_ex,
                "wall_s": meta["wall_s"], "dt_s": meta["dt"], "integrator": meta["integrator"], "T_fd_K": T_fd,
                "T_net_K": T_net,
                "T_exact_nominal_K": T_nom, "y_probe_mm": float(np.mean(h[sel])) * 1e3, "n_probe": int(sel.sum()),
            })
    # sanity: the heated row at Ts, everything at T0 at t = 0
    T_lower = snaps[-1][5][lower]
    info = {"L_mm": L * 1e3, "alpha": alpha, "net": None if net is None else
            f"lattice network: nu {net['nu']:.4f}, explicit bound {net['bound']:.4g} s, {net['integrator']}", "params": params, "from_deck": from_deck,
            "heated_row_K": (float(T_lower.min()), float(T_lower.max())),
            "t0_sample_K": (float(snaps[0][5][sample].min()), float(snaps[0][5][sample].max())),
            "t0": snaps[0][0], "n_sample": int(sample.sum()), "n_lower": int(lower.sum()),
            "n_isolated": int(isolated.sum()) if bonded is not None else None,
            "T_isolated_end_K": (float(snaps[-1][5][isolated].min()), float(snaps[-1][5][isolated].max()))
            if bonded is not None and isolated.any() else None}
    return rows, info


# ---------------------------------------------------------------------------------------------------------
# Table, summary, plots
# ---------------------------------------------------------------------------------------------------------

COLUMNS = ["probe_mm", "t_s", "T_sim_K", "T_exact_K", "error_K", "wall_s",
           "dt_s", "integrator", "T_fd_K", "T_net_K", "T_exact_nominal_K", "y_probe_mm", "n_probe"]
FORMATS = {"probe_mm": "{:.2f}", "t_s": "{:.4g}", "T_sim_K": "{:.3f}", "T_exact_K": "{:.3f}",
           "error_K": "{:+.3f}", "wall_s": "{:.3f}", "dt_s": "{:.3g}", "integrator": "{}",
           "T_fd_K": "{:.3f}", "T_net_K": "{:.3f}", "T_exact_nominal_K": "{:.3f}", "y_probe_mm": "{:.4f}", "n_probe": "{}"}


def write_table(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([repr(r[c]) if isinstance(r[c], float) else r[c] for c in COLUMNS])


def print_table(rows, columns=COLUMNS, formats=FORMATS, out=sys.stdout):
    cells = [[formats.get(c, "{}").format(r[c]) for c in columns] for r in rows]
    widths = [max(len(c), *(len(x[i]) for x in cells)) if cells else len(c) for i, c in enumerate(columns)]
    print("  ".join(c.rjust(wd) for c, wd in zip(columns, widths)), file=out)
    for x in cells:
        print("  ".join(v.rjust(wd) for v, wd in zip(x, widths)), file=out)


def summarize(rows, runs):
    """Per run and probe: max |error| and RMS error over t > 0, and the FD-exact difference."""
    out = []
    for run in runs:
        for p in sorted({r["probe_mm"] for r in rows}):
            rs = [r for r in rows if r["integrator"] == run["integrator"] and r["dt_s"] == run["dt"]
                  and r["probe_mm"] == p and r["t_s"] > 0]
            if run["status"] != "ok" or not rs:
                out.append({"integrator": run["integrator"], "dt_s": run["dt"], "probe_mm": p, "status": run["status"],
                            "wall_s": run.get("wall_s", float("nan")), "max_abs_error_K": float("nan"),
                            "rms_error_K": float("nan"), "error_end_K": float("nan"), "max_fd_minus_exact_K": float("nan"),
                            "max_abs_sim_minus_net_K": float("nan"), "max_abs_net_minus_exact_K": float("nan")})
                continue
            e = np.array([r["error_K"] for r in rs])
            out.append({"integrator": run["integrator"], "dt_s": run["dt"], "probe_mm": p, "status": "ok",
                        "wall_s": run["wall_s"], "max_abs_error_K": float(np.max(np.abs(e))),
                        "rms_error_K": float(np.sqrt(np.mean(e ** 2))), "error_end_K": float(e[-1]),
                        "max_fd_minus_exact_K": float(max(abs(r["T_fd_K"] - r["T_exact_K"]) for r in rs)),
                        "max_abs_sim_minus_net_K": float(max(abs(r["T_sim_K"] - r["T_net_K"]) for r in rs)),
                        "max_abs_net_minus_exact_K": float(max(abs(r["T_net_K"] - r["T_exact_K"]) for r in rs))})
    return out


SUMMARY_COLUMNS = ["integrator", "dt_s", "probe_mm", "status", "wall_s", "max_abs_error_K", "rms_error_K",
                   "error_end_K", "max_fd_minus_exact_K", "max_abs_sim_minus_net_K", "max_abs_net_minus_exact_K"]
SUMMARY_FORMATS = {"integrator": "{}", "dt_s": "{:.3g}", "probe_mm": "{:.2f}", "status": "{}", "wall_s": "{:.3f}",
                   "max_abs_error_K": "{:.3f}", "rms_error_K": "{:.3f}", "error_end_K": "{:+.3f}",
                   "max_fd_minus_exact_K": "{:.4f}", "max_abs_sim_minus_net_K": "{:.4f}",
                   "max_abs_net_minus_exact_K": "{:.3f}"}


def plot_error(summary, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    probes = sorted({s["probe_mm"] for s in summary})
    fig, axes = plt.subplots(1, len(probes), figsize=(5.2 * len(probes), 4.2), squeeze=False)
    markers = {"explicit": "o", "implicit": "s"}
    for ax, p in zip(axes[0], probes):
        for integ in sorted({s["integrator"] for s in summary}):
            ss = sorted([s for s in summary if s["probe_mm"] == p and s["integrator"] == integ
                         and s["status"] == "ok"], key=lambda s: s["wall_s"])
            if not ss:
                continue
            w = [max(s["wall_s"], 1e-3) for s in ss]
            e = [max(s["max_abs_error_K"], 1e-6) for s in ss]
            ax.plot(w, e, marker=markers.get(integ, "^"), label=integ)
            for n, (s, wi, ei) in enumerate(zip(ss, w, e)):
                # alternate the labels above and below: sub-cycled explicit runs sit at about one wall time
                ax.annotate(f"{s['dt_s']:.2g} s", (wi, ei), textcoords="offset points",
                            xytext=(4, 4 + 9 * (n % 3)) if integ != "explicit" else (4, -10 - 9 * (n % 3)), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the run [s]")
        ax.set_ylabel("max |T_sim - T_exact| [K]")
        ax.set_title(f"probe at {p:g} mm from the heated edge")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_history(rows, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    probes = sorted({r["probe_mm"] for r in rows})
    fig, axes = plt.subplots(1, len(probes), figsize=(5.2 * len(probes), 4.2), squeeze=False)
    for ax, p in zip(axes[0], probes):
        runs = sorted({(r["integrator"], r["dt_s"]) for r in rows})
        for integ, dt in runs:
            rs = [r for r in rows if r["probe_mm"] == p and r["integrator"] == integ and r["dt_s"] == dt]
            ax.plot([r["t_s"] for r in rs], [r["T_sim_K"] for r in rs], marker=".", lw=0.8, label=f"{integ} {dt:.2g} s")
        rs = [r for r in rows if r["probe_mm"] == p and (r["integrator"], r["dt_s"]) == runs[0]]
        ax.plot([r["t_s"] for r in rs], [r["T_exact_K"] for r in rs], "k-", lw=1.5, label="exact slab")
        ax.plot([r["t_s"] for r in rs], [r["T_fd_K"] for r in rs], "k:", lw=1.5, label="FD of eq. 12")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("T [K]")
        ax.set_title(f"{p:g} mm from the heated edge")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------------
# Self-test: the references against each other, and the pipeline on synthetic snapshots
# ---------------------------------------------------------------------------------------------------------

def selftest(opts):
    import h5py
    r = 0.019e-3
    L = 157 * r
    alpha = DEFAULTS["k_th"] / (DEFAULTS["rho"] * DEFAULTS["c"])
    T0, Ts = DEFAULTS["T0"], DEFAULTS["Ts"]
    ok = True

    # (1) exact series: limits and the adiabatic end
    e_inf = slab_exact(np.array([0.0, 0.75e-3, L]), 1e3, L, alpha, T0, Ts)
    ok &= np.allclose(e_inf, Ts, atol=1e-6)
    e_0 = slab_exact(np.array([0.75e-3]), 1e-9, L, alpha, T0, Ts)
    ok &= abs(e_0[0] - T0) < 1e-9
    d = slab_exact(np.array([L - 1e-7, L]), 0.2, L, alpha, T0, Ts)
    ok &= abs(d[1] - d[0]) < 1e-3
    # erfc limit at early times (semi-infinite solid): T = Ts + (T0 - Ts) erf(y / (2 sqrt(alpha t)))
    t = 0.01
    y = np.array([0.05e-3, 0.1e-3, 0.2e-3])
    semi = Ts + (T0 - Ts) * np.array([math.erf(v / (2 * math.sqrt(alpha * t))) for v in y])
    err_semi = np.max(np.abs(slab_exact(y, t, L, alpha, T0, Ts) - semi))
    ok &= err_semi < 1e-6
    print(f"selftest: exact slab, early times vs erfc: {err_semi:.2e} K; t -> inf: {np.max(np.abs(e_inf - Ts)):.2e} K")

    # (2) FD vs exact at the probes
    times = np.linspace(0.0, 0.5, 21)
    fd = SlabFD(L, alpha, T0, Ts, opts.fd_cells, opts.fd_dt)
    grid = fd.solve(times)
    worst = 0.0
    for k, t in enumerate(times):
        for p in (0.75e-3, 2.25e-3):
            worst = max(worst, abs(fd.at(grid[k], np.array([p]))[0] - slab_exact(np.array([p]), t, L, alpha, T0, Ts)[0]))
    ok &= worst < 0.02
    print(f"selftest: FD ({opts.fd_cells} cells, dt {opts.fd_dt:g} s) vs exact at the probes, 0-0.5 s: max {worst:.2e} K")
    for p in (0.75e-3, 2.25e-3):
        vals = [slab_exact(np.array([p]), t, L, alpha, T0, Ts)[0] for t in (0.1, 0.25, 0.5)]
        print(f"selftest: exact T at {p * 1e3:g} mm, t = 0.1/0.25/0.5 s: " + " / ".join(f"{v:.2f} K" for v in vals))

    # (3) the pipeline on synthetic runs: a 79 x 79 square stack, T = exact + a known offset
    out = os.path.join(opts.out, "selftest")
    runs = []
    offsets = {("explicit", 5e-5): 0.5, ("implicit", 1e-3): -2.0}
    nx, ny = 79, 78
    xs = np.r_[np.tile((2 * np.arange(nx) + 1) * r, ny), (2 * np.arange(nx) + 1) * r]
    ys = np.r_[np.repeat(2 * r * (np.arange(ny) + 1), nx), np.zeros(nx)]
    kind = np.r_[np.zeros(nx * ny, dtype=np.int32), np.full(nx, 2, dtype=np.int32)]
    for (integ, dt), off in offsets.items():
        d = os.path.join(out, run_dir_name(integ, dt))
        os.makedirs(d, exist_ok=True)
        for k, t in enumerate(times):
            T = slab_exact(ys, t, L, alpha, T0, Ts) + (off if t > 0 else 0.0)
            T[kind == 2] = Ts
            name = f"snap_{k:06d}"
            with h5py.File(os.path.join(d, name + ".h5"), "w") as f:
                g = f.create_group(name)
                g.attrs["t"] = t
                for n, v in (("x", xs), ("y", ys), ("r", np.full(len(xs), r)), ("kind", kind), ("T", T)):
                    g.create_dataset(n, data=v)
        with open(os.path.join(d, "run.json"), "w") as f:
            json.dump({"wall_time_s": 1.0 + 10 * dt / 1e-3}, f)
        runs.append({"integrator": integ, "dt": dt, "dir": d})
    opts_self = argparse.Namespace(**vars(opts))
    opts_self.out = out
    code, summary = report(runs, opts_self, title="selftest: synthetic square stack (exact + offset)")
    for s in summary:
        want = abs(offsets[(s["integrator"], s["dt_s"])])
        ok &= abs(s["max_abs_error_K"] - want) < 1e-9
    print("selftest: " + ("passed" if ok else "FAILED"))
    return 0 if ok else 1


# ---------------------------------------------------------------------------------------------------------
# Main
# ---------------------------------------------------------------------------------------------------------

def report(runs, opts, title):
    """Reads every run that ran, writes the table, the summary and the plots. Returns (exit code, summary)."""
    probes_m = [p * 1e-3 for p in opts.probes]
    rows, fd_cache = [], {}
    for run in runs:
        run.setdefault("status", "ok")
        if run["status"] != "ok":
            continue
        run["wall_s"] = read_wall_time(run["dir"], run.get("wall_proc_s", float("nan")))
        try:
            rs, info = analyse_run(run["dir"], {"wall_s": run["wall_s"], "dt": run["dt"],
                                                "integrator": run["integrator"]}, opts, probes_m, fd_cache)
        except (RuntimeError, OSError, KeyError) as e:
            run["status"] = "unreadable"
            print(f"plate_validation: {run['dir']}: {e}", file=sys.stderr)
            continue
        rows += rs
        run["info"] = info
    os.makedirs(opts.out, exist_ok=True)
    summary = summarize(rows, runs)
    if rows:
        table = os.path.join(opts.out, "plate_validation.csv")
        write_table(rows, table)
        print_table(rows)
        print()
    for run in runs:
        if "info" in run:
            i = run["info"]
            print(f"{run['integrator']} dt {run['dt']:.3g} s: L = {i['L_mm']:.4f} mm, alpha = {i['alpha']:.4g} m^2/s, "
                  f"T0 {i['params']['T0']:g} K, Ts {i['params']['Ts']:g} K (from the deck: {', '.join(i['from_deck']) or 'none'}), "
                  + (f"{i['net']}, " if i["net"] else "") +
                  f"{i['n_sample']} sample + {i['n_lower']} heated disks, heated row {i['heated_row_K'][0]:.2f}-"
                  f"{i['heated_row_K'][1]:.2f} K, sample at t = {i['t0']:g} s: {i['t0_sample_K'][0]:.2f}-{i['t0_sample_K'][1]:.2f} K, "
                  + ("no contact network in the snapshots (every sample disk probed)" if i["n_isolated"] is None else
                     f"{i['n_isolated']} sample disks without a bond left out of the probes"
                     + (f" (at {i['T_isolated_end_K'][0]:.1f}-{i['T_isolated_end_K'][1]:.1f} K at the end)"
                        if i["T_isolated_end_K"] else "")))
    print()
    print_table(summary, SUMMARY_COLUMNS, SUMMARY_FORMATS)
    with open(os.path.join(opts.out, "plate_validation_summary.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(SUMMARY_COLUMNS)
        for s in summary:
            w.writerow([s[c] for c in SUMMARY_COLUMNS])
    if rows:
        plot_error(summary, os.path.join(opts.out, "plate_validation_error.png"), title)
        plot_history(rows, os.path.join(opts.out, "plate_validation_history.png"), title)
        print(f"\nwritten: {os.path.join(opts.out, 'plate_validation.csv')}, plate_validation_summary.csv, "
              f"plate_validation_error.png, plate_validation_history.png")
    failed = [r for r in runs if r["status"] not in ("ok", "refused")]
    return (1 if failed or not rows else 0), summary


def float_list(s):
    return [float(v) for v in s.split(",") if v.strip()]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("deck", nargs="?", help="plate deck (decks/validation/plate-square.yaml, plate-random.yaml)")
    ap.add_argument("--out", "-o", help="output directory (default results/<deck name>-validation)")
    ap.add_argument("--tribosim", default=os.path.join(REPO, "build", "native", "tribosim"), help="tribosim binary")
    ap.add_argument("--dt", type=float_list, help="thermal time steps in s, comma-separated "
                    "(default 5e-5,9e-5,1e-3,1e-2,2.5e-2; --quick: 5e-5,1e-3)")
    ap.add_argument("--integrators", default="explicit,implicit", help="comma-separated: explicit, implicit, auto")
    ap.add_argument("--duration", type=float, help="simulated time in s (default: the deck's; --quick: 0.05)")
    ap.add_argument("--snap-interval", type=float, help="time between snapshots in s (default duration / 20)")
    ap.add_argument("--probes", type=float_list, default=[0.75, 2.25], help="probe heights in mm (default 0.75,2.25)")
    ap.add_argument("--quick", action="store_true", help="smoke test: 50 ms, two time steps")
    ap.add_argument("--no-run", action="store_true", help="do not run tribosim: re-read the runs already in --out")
    ap.add_argument("--set", action="append", default=[], dest="sets", metavar="KEY=VALUE",
                    help="more tribosim --set overrides for every run (repeatable), e.g. --set thermal.nu=4")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (default 1)")
    ap.add_argument("--slab-length", type=float, help="slab length L in m (default: from the snapshot)")
    ap.add_argument("--fd-cells", type=int, default=2000, help="cells of the FD reference (default 2000)")
    ap.add_argument("--fd-dt", type=float, default=1e-4, help="time step of the FD reference in s (default 1e-4)")
    ap.add_argument("--k-th", type=float, default=DEFAULTS["k_th"], help="W/(m K), if the run's deck does not say")
    ap.add_argument("--rho", type=float, default=DEFAULTS["rho"], help="kg/m^3, if the run's deck does not say")
    ap.add_argument("--c", type=float, default=DEFAULTS["c"], help="J/(kg K), if the run's deck does not say")
    ap.add_argument("--T0", type=float, default=DEFAULTS["T0"], help="K, if the run's deck does not say")
    ap.add_argument("--Ts", type=float, default=DEFAULTS["Ts"], help="K, if the run's deck does not say")
    ap.add_argument("--selftest", action="store_true", help="check the references and the table/plot code, no tribosim")
    opts = ap.parse_args(argv)

    if opts.selftest:
        opts.out = opts.out or os.path.join("results", "plate-validation-selftest")
        return selftest(opts)
    if not opts.deck:
        ap.error("a deck is needed (or --selftest)")
    name = os.path.splitext(os.path.basename(opts.deck))[0]
    opts.out = opts.out or os.path.join("results", name + "-validation" + ("-quick" if opts.quick else ""))
    dts = opts.dt or ([5e-5, 1e-3] if opts.quick else [5e-5, 9e-5, 1e-3, 1e-2, 2.5e-2])
    integrators = [s.strip() for s in opts.integrators.split(",") if s.strip()]
    duration = opts.duration if opts.duration is not None else (0.05 if opts.quick else None)
    snap = opts.snap_interval or ((duration if duration is not None else 0.5) / 20.0)

    runs = []
    for integ in integrators:
        for dt in dts:
            runs.append({"integrator": integ, "dt": dt,
                         "dir": os.path.join(opts.out, "runs", run_dir_name(integ, dt))})
    if not opts.no_run:
        if not os.access(opts.tribosim, os.X_OK):
            print(f"plate_validation: no tribosim at {opts.tribosim} (--tribosim PATH)", file=sys.stderr)
            return 2
        pending = list(runs)
        active = []
        while pending or active:
            while pending and len(active) < max(1, opts.jobs):
                run = pending.pop(0)
                for old in glob.glob(os.path.join(run["dir"], "snap_*.h5")):
                    os.remove(old)
                p, t0, cmd = launch(opts.tribosim, opts.deck, run["dir"], run["integrator"], run["dt"], duration, snap,
                                    opts.sets)
                active.append((run, p, t0, cmd))
            time.sleep(0.05)
            for item in list(active):
                run, p, t0, cmd = item
                if p.poll() is None:
                    continue
                active.remove(item)
                _, err = p.communicate()
                run["wall_proc_s"] = time.monotonic() - t0
                run["returncode"] = p.returncode
                first = next((l for l in err.splitlines() if "error" in l), err.strip().splitlines()[0] if err.strip() else "")
                if p.returncode == 0:
                    run["status"] = "ok"
                    print(f"ran {run['integrator']} dt {run['dt']:.3g} s in {run['wall_proc_s']:.1f} s", flush=True)
                elif p.returncode == 2:
                    run["status"] = "refused"
                    print(f"refused {run['integrator']} dt {run['dt']:.3g} s (exit 2): {first}", flush=True)
                else:
                    run["status"] = f"failed (exit {p.returncode})"
                    print(f"FAILED {run['integrator']} dt {run['dt']:.3g} s (exit {p.returncode}): {err.strip()}",
                          file=sys.stderr, flush=True)
                with open(os.path.join(run["dir"], "stderr.txt"), "w") as f:
                    f.write(err)
    else:
        for run in runs:
            run["status"] = "ok" if glob.glob(os.path.join(run["dir"], "snap_*.h5")) else "missing"
    title = f"{opts.deck}: probes {', '.join(f'{p:g}' for p in opts.probes)} mm" + (" (quick)" if opts.quick else "")
    code, _ = report(runs, opts, title)
    return code


if __name__ == "__main__":
    sys.exit(main())
