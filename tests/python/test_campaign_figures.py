"""Tests of campaign.csv's windows (tribosim.manage.collect_row, scripts/campaign collect) and of
scripts/campaign_figures.py's ensembles (--members, --table) and of scripts/paper_statements.py's measures, on
synthetic campaigns written here, and of scripts/paper_study.py's state at 2, 5 and 10 ms (what
`scripts/rough_walls.py paper` tables) on synthetic run folders: no binary.

Two campaign folders: the main one (seed 1 of each point) and a member folder, whose points at the main
point's P, V and gamma are seeds 2 and 4 (finished) and 5 (killed: out of the statistics), and one point at
a gamma the main folder does not have. Every series is a known function of t, so the windowed means, the
values at 2 ms and at the end, and the ensembles' mean, min and max are known in closed form.

    PYTHONPATH=scripts /usr/bin/python3 -m unittest -v tests.python.test_campaign_figures
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")
sys.path.insert(0, SCRIPTS)
import tribosim  # noqa: E402
from tribosim import manage  # noqa: E402

try:
    import matplotlib  # noqa: F401
except ImportError:  # the figure script needs it; the windows do not
    cf = None
else:
    import campaign_figures as cf

MS = 1e-3
HEADER = "t[s],mu[-],beta[-],H_3c_over_h[-],I[-],slip_lw[-],F_t[N],F_n[N],dT_max[K],T_uw_minus_T_lw[K]\n"
# A member's series (t in s, u = t / 1 ms): mu = 5 during the running-in (t < 2 ms), then c + 2 t (its mean over
# the rows t >= 2 ms, evenly spaced from 2 to 10 ms: c + 0.012); I NaN before 1 ms (no third body) and at 5 ms,
# 0.5 up to 2 ms, then d + t; beta = 1 - g u; H_3c/h = h (1 + u); dT_max = q u; T_uw - T_lw = -r u.
SEEDS = {1: dict(c=0.228, d=0.05, g=0.01, h=0.010, q=5.0, r=0.4, wall=1000.0, prep=10.0),
         2: dict(c=0.238, d=0.06, g=0.015, h=0.012, q=6.0, r=0.5, wall=1200.0, prep=20.0),
         4: dict(c=0.258, d=0.08, g=0.02, h=0.014, q=8.0, r=0.6, wall=900.0, prep=30.0),
         5: dict(c=1.000, d=0.90, g=0.09, h=0.050, q=90.0, r=9.0, wall=50.0, prep=5.0)}


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def rows_of(dt, t_end):
    return [j * dt for j in range(int(round(t_end / dt)) + 1)]


def series_text(times, c, d, g, h, q, r, **_):
    lines = [HEADER]
    for t in times:
        u = t / MS
        mu = 5.0 if t < 2 * MS * (1 - 1e-9) else c + 2.0 * t
        if t < 1 * MS * (1 - 1e-9) or abs(t - 5 * MS) < 1e-12:
            i = math.nan
        elif t < 2 * MS * (1 - 1e-9):
            i = 0.5
        else:
            i = d + t
        row = [t, mu, 1.0 - g * u, h * (1.0 + u), i, 0.1, mu, 1.0, q * u, -r * u]
        lines.append(",".join("%.17g" % v for v in row) + "\n")
    return "".join(lines)


def point(folder, name, P, V, gamma, seed, t_end, dt=0.1 * MS, status="completed"):
    """A point folder with run.json and series.csv: seed's series (SEEDS) sampled every dt to t_end."""
    p = os.path.join(folder, name)
    os.makedirs(p)
    s = SEEDS[seed]
    times = rows_of(dt, t_end)
    write(os.path.join(p, "series.csv"), series_text(times, **s))
    resolved = {"walls.upper.y.pressure": {"value": P * 1e6, "unit": "Pa"},
                "walls.lower.x.velocity": {"value": V, "unit": "m/s"},
                "laws.sample.gamma": {"value": gamma, "unit": "N"},
                "laws.sample.eta": {"value": gamma / (P * 1e6 * 3.8e-5 * 1e-3), "unit": ""},
                "packing.seed": {"value": seed, "unit": ""}, "time.duration": {"value": t_end, "unit": "s"}}
    write(os.path.join(p, "run.json"), json.dumps(
        {"status": status, "series_rows": len(times), "simulated_time_s": t_end, "wall_time_s": s["wall"],
         "segments": [], "preparation": {"wall_time_s": s["prep"]}, "resolved": resolved}))
    return p


def campaign(folder, points, seed_column=False):
    """points.csv and points.list of the point folders `points` (names)."""
    os.makedirs(folder, exist_ok=True)
    head = "point,P,V,gamma" + (",seed" if seed_column else "")
    lines = [head]
    for name in points:
        lines.append(name + ',"x","y","z"' + (",%s" % name.rsplit("=", 1)[-1] if seed_column else ""))
    write(os.path.join(folder, "points.csv"), "\n".join(lines) + "\n")
    write(os.path.join(folder, "points.list"), "\n".join(points) + "\n")


MAIN = "P=10MPa_V=1m-s_gamma=3.8e-2N"  # seed 1, 10 ms, with members
ALONE = "P=10MPa_V=1m-s_gamma=3.8e-3N"  # seed 1, 10 ms, no member
SHORT = "P=10MPa_V=1m-s_gamma=3.8e-1N"  # 1.5 ms: no value of the 2 ms window
THREE = "P=1MPa_V=10m-s_gamma=3.8e-3N"  # 3 ms: mu_mean over its second half, mu_mean_2ms over 2-3 ms
M2, M4, M5 = MAIN + "_seed=2", MAIN + "_seed=4", MAIN + "_seed=5"
OTHER = "P=10MPa_V=1m-s_gamma=5e-1N_seed=2"  # a gamma the main campaign does not have


def make_campaigns(top):
    main, members = os.path.join(top, "main"), os.path.join(top, "members")
    campaign(main, [MAIN, ALONE, SHORT, THREE])
    point(main, MAIN, 10, 1, 0.038, 1, 10 * MS)
    point(main, ALONE, 10, 1, 0.0038, 2, 10 * MS)
    point(main, SHORT, 10, 1, 0.38, 1, 1.5 * MS)
    point(main, THREE, 1, 10, 0.0038, 1, 3 * MS)
    campaign(members, [M2, M4, M5, OTHER], seed_column=True)
    point(members, M2, 10, 1, 0.038, 2, 10 * MS)
    point(members, M4, 10, 1, 0.038, 4, 10 * MS, dt=0.2 * MS)  # every 0.2 ms: interpolated on the main's times
    point(members, M5, 10, 1, 0.038, 5, 4 * MS, status="running")  # killed at 4 ms (run.json running, no lock)
    point(members, OTHER, 10, 1, 0.5, 2, 10 * MS)
    return main, members


def collect(folder):
    subprocess.run([sys.executable, os.path.join(SCRIPTS, "campaign"), "collect", folder], check=True,
                   stdout=subprocess.DEVNULL)


def expected(seed, t_end=10 * MS, dt=0.1 * MS):
    """A 10 ms member's campaign.csv values, in closed form (I's mean over its rows, NaN at 5 ms left out)."""
    s = SEEDS[seed]
    ts = [t for t in rows_of(dt, t_end) if t >= 2 * MS * (1 - 1e-9) and abs(t - 5 * MS) > 1e-12]
    return {"mu_mean_2ms": s["c"] + 2.0 * 6 * MS, "I_mean_2ms": s["d"] + sum(ts) / len(ts),
            "beta_2ms": 1 - 2 * s["g"], "beta_final": 1 - 10 * s["g"], "H3c_h_2ms": 3 * s["h"],
            "H3c_h_end": 11 * s["h"], "dT_max_final_K": 10 * s["q"], "T_uw_minus_T_lw_final_K": -10 * s["r"],
            "wall_time_s": s["wall"] + s["prep"], "packing_seed": float(seed)}


class Windows(unittest.TestCase):
    """campaign.csv's columns of the paper's windows."""

    @classmethod
    def setUpClass(cls):
        cls.top = tempfile.mkdtemp(prefix="tribosim-windows-")
        cls.main, cls.members = make_campaigns(cls.top)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.top, ignore_errors=True)

    def row(self, folder, name):
        return manage.collect_row(os.path.join(folder, name), manage.parameters(folder))

    def test_a_10ms_run(self):
        r = self.row(self.main, MAIN)
        for k, v in expected(1).items():
            self.assertAlmostEqual(r[k], v, delta=1e-12 * max(1.0, abs(v)), msg=k)
        # the existing window of a run of 4 ms or more is the same: t >= 2 ms to the end
        self.assertEqual(r["mu_window_ms"], "2-10")
        self.assertEqual(r["mu_mean"], r["mu_mean_2ms"])
        self.assertEqual(r["I_mean"], r["I_mean_2ms"])
        self.assertEqual(r["status"], "finished")

    def test_a_member_on_a_coarser_grid(self):
        r = self.row(self.members, M4)
        for k, v in expected(4, dt=0.2 * MS).items():
            self.assertAlmostEqual(r[k], v, delta=1e-12 * max(1.0, abs(v)), msg=k)

    def test_a_run_shorter_than_2ms(self):
        r = self.row(self.main, SHORT)
        for k in ("mu_mean_2ms", "I_mean_2ms", "beta_2ms", "H3c_h_2ms"):
            self.assertTrue(math.isnan(r[k]), k)
        self.assertEqual(r["mu_window_ms"], "0.75-1.5")
        self.assertAlmostEqual(r["mu_mean"], 5.0, delta=1e-12)  # its second half, all running-in
        self.assertAlmostEqual(r["I_mean"], 0.5, delta=1e-12)  # rows 1-1.5 ms (NaN before 1 ms left out)
        self.assertAlmostEqual(r["beta_final"], 1 - 1.5 * SEEDS[1]["g"], delta=1e-12)

    def test_a_run_of_3ms(self):
        r = self.row(self.main, THREE)
        c, d = SEEDS[1]["c"], SEEDS[1]["d"]
        self.assertAlmostEqual(r["mu_mean_2ms"], c + 2.0 * 2.5 * MS, delta=1e-12)  # rows 2.0 ... 3.0 ms
        self.assertAlmostEqual(r["I_mean_2ms"], d + 2.5 * MS, delta=1e-12)
        # mu_mean keeps its meaning: the second half, 1.5-3 ms, 5 rows of the running-in and 11 after
        self.assertEqual(r["mu_window_ms"], "1.5-3")
        self.assertAlmostEqual(r["mu_mean"], (5 * 5.0 + 11 * (c + 2.0 * 2.5 * MS)) / 16, delta=1e-12)
        self.assertAlmostEqual(r["beta_2ms"], 1 - 2 * SEEDS[1]["g"], delta=1e-12)
        self.assertAlmostEqual(r["H3c_h_2ms"], 3 * SEEDS[1]["h"], delta=1e-12)

    def test_campaign_csv(self):
        out = os.path.join(self.top, "campaign-main.csv")
        subprocess.run([sys.executable, os.path.join(SCRIPTS, "campaign"), "collect", self.main, "--out", out],
                       check=True, stdout=subprocess.DEVNULL)
        t = tribosim.read_table(out)
        names = t.dtype.names
        for k in ("mu_mean", "mu_std", "mu_forces", "I_mean", "H3c_h_2ms", "H3c_h_end", "beta_final", "wall_time_s",
                  "mu_mean_2ms", "I_mean_2ms", "beta_2ms", "packing_seed"):
            self.assertIn(k, names)
        self.assertEqual(list(t.point), [MAIN, ALONE, SHORT, THREE])
        k = list(t.point).index(MAIN)
        for col, v in expected(1).items():  # written with 6 significant digits
            self.assertAlmostEqual(t[col][k], v, delta=5e-6 * abs(v), msg=col)
        self.assertTrue(math.isnan(t.mu_mean_2ms[list(t.point).index(SHORT)]))


@unittest.skipIf(cf is None, "matplotlib is not installed (scripts/campaign_figures.py needs it)")
class Ensembles(unittest.TestCase):
    """scripts/campaign_figures.py --members: the members of a point, their statistics, bands and table."""

    @classmethod
    def setUpClass(cls):
        cls.top = tempfile.mkdtemp(prefix="tribosim-ensembles-")
        cls.main, cls.members = make_campaigns(cls.top)
        collect(cls.main)
        collect(cls.members)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.top, ignore_errors=True)

    def rows(self):
        rows = cf.drawable(cf.load(self.main))
        lone = cf.attach_members(rows, cf.drawable(cf.load(self.members)))
        return {r["point"]: r for r in rows}, lone

    def test_members_of_a_point(self):
        rows, lone = self.rows()
        self.assertEqual([m["point"] for m in lone], [OTHER])
        r = rows[MAIN]
        self.assertEqual([m["point"] for m in r["ensemble"]], [MAIN, M2, M4, M5])
        self.assertEqual([cf.seed(m) for m in r["counted"]], [1.0, 2.0, 4.0])  # seed 5 was killed: out
        self.assertEqual([m["status"] for m in r["ensemble"]], ["finished"] * 3 + ["killed"])
        self.assertEqual(len(cf.spread(r)), 3)
        self.assertIsNone(rows[ALONE]["ensemble"])
        self.assertIsNone(cf.spread(rows[ALONE]))
        v, lo, hi, n = cf.point_value(rows[ALONE], "mu_mean")
        self.assertEqual((v, n), (rows[ALONE]["mu_mean"], 1))
        self.assertTrue(math.isnan(lo) and math.isnan(hi))

    def test_ensemble_mean_min_max(self):
        rows, _ = self.rows()
        r = rows[MAIN]
        e = {s: expected(s, dt=0.2 * MS if s == 4 else 0.1 * MS) for s in (1, 2, 4)}
        for key in ("mu_mean_2ms", "I_mean_2ms", "beta_2ms", "H3c_h_end", "dT_max_final_K", "T_uw_minus_T_lw_final_K",
                    "wall_time_s"):
            vals = [e[s][key] for s in (1, 2, 4)]
            mean, lo, hi, n = cf.point_value(r, key)
            self.assertEqual(n, 3, key)
            tol = 1e-5 * max(abs(x) for x in vals)  # (campaign.csv's 6 significant digits)
            self.assertAlmostEqual(mean, sum(vals) / 3, delta=tol, msg=key)
            self.assertAlmostEqual(lo, min(vals), delta=tol, msg=key)
            self.assertAlmostEqual(hi, max(vals), delta=tol, msg=key)
        # the numbers themselves: mu 0.24, 0.25, 0.27; 1 - beta at the end 0.1, 0.15, 0.2 (min and max of the
        # transformed values, not the transform of beta's)
        mean, lo, hi, _ = cf.point_value(r, "mu_mean_2ms")
        self.assertAlmostEqual(mean, 0.76 / 3, delta=1e-6)
        self.assertAlmostEqual(lo, 0.24, delta=1e-6)
        self.assertAlmostEqual(hi, 0.27, delta=1e-6)
        mean, lo, hi, _ = cf.point_value(r, "beta_final", lambda b: 1.0 - b)
        self.assertAlmostEqual(mean, 0.15, delta=1e-6)
        self.assertAlmostEqual(lo, 0.10, delta=1e-6)
        self.assertAlmostEqual(hi, 0.20, delta=1e-6)
        self.assertEqual(cf.ensemble_stats([1.0, math.nan, 3.0]), (2.0, 1.0, 3.0, 2))
        self.assertEqual(cf.ensemble_stats([math.nan])[3], 0)

    def test_band_on_a_common_grid(self):
        # three lines on their own grids; the band on the first one's times where all three have rows
        t = np.arange(0.0, 10.5, 0.5)
        curves = [(t, 1.0 + t), (np.arange(1.0, 10.1, 1.5), 2.0 - 0.5 * np.arange(1.0, 10.1, 1.5)),
                  (np.linspace(0.0, 8.0, 7), 0.25 * np.linspace(0.0, 8.0, 7))]
        grid, lo, hi = cf.band_on_grid(t, curves)
        self.assertEqual(grid[0], 1.0)  # the latest start
        self.assertEqual(grid[-1], 8.0)  # the earliest end
        exact = np.array([1.0 + grid, 2.0 - 0.5 * grid, 0.25 * grid])
        self.assertTrue(np.allclose(lo, exact.min(axis=0), rtol=0, atol=1e-12))
        self.assertTrue(np.allclose(hi, exact.max(axis=0), rtol=0, atol=1e-12))
        nan = (t, np.where(t == 4.0, np.nan, 3.0 + 0 * t))  # a NaN of one curve is left out there
        _, lo, hi = cf.band_on_grid(t, [(t, 1.0 + 0 * t), nan])
        self.assertEqual(lo[8], 1.0)
        self.assertEqual(hi[8], 1.0)
        self.assertEqual(hi[7], 3.0)

    def test_band_of_a_point(self):
        rows, _ = self.rows()
        t, lo, hi = cf.ensemble_band(rows[MAIN], "dT_max")  # q u of seeds 1, 2, 4 (seed 4 every 0.2 ms)
        self.assertTrue(np.allclose(t, np.arange(101) * 0.1, rtol=0, atol=1e-9))
        self.assertTrue(np.allclose(lo, 5.0 * t, rtol=1e-12, atol=1e-12))
        self.assertTrue(np.allclose(hi, 8.0 * t, rtol=1e-12, atol=1e-12))
        t, lo, hi = cf.ensemble_band(rows[MAIN], "T_uw_minus_T_lw")
        self.assertTrue(np.allclose(lo, -0.6 * t, rtol=1e-12, atol=1e-12))
        self.assertTrue(np.allclose(hi, -0.4 * t, rtol=1e-12, atol=1e-12))
        self.assertIsNone(cf.ensemble_band(rows[ALONE], "dT_max"))

    def run_script(self, *args):
        p = subprocess.run([sys.executable, os.path.join(SCRIPTS, "campaign_figures.py")] + list(args),
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           env=dict(os.environ, PYTHONDONTWRITEBYTECODE="1"))
        return p.returncode, p.stdout

    FIGURES = ["fig07_mu.png", "fig08_beta.png", "fig09_dT_walls.png", "fig10_dTmax_damage.png", "fig11_dTmax_mu.png",
               "fig12_mu_eta.png", "fig13_H3c_time.png", "fig14_H3c_eta.png", "fig15_damage_eta.png",
               "fig16_dTmax_eta.png"]

    def pngs(self, folder):
        out = {}
        for name in self.FIGURES:
            with open(os.path.join(folder, name), "rb") as f:
                data = f.read()
            self.assertEqual(data[:8], b"\x89PNG\r\n\x1a\n", name)
            self.assertGreater(len(data), 10000, name)
            out[name] = data
        return out

    def test_figures_and_table(self):
        figs, table = os.path.join(self.top, "figs"), os.path.join(self.top, "tables", "ensembles.md")
        code, out = self.run_script(self.main, "--members", self.members, "--out", figs, "--table", table)
        self.assertEqual(code, 0, out)
        self.assertIn("members/%s: no point of the campaign" % OTHER, out)
        self.assertIn("members/%s (killed) not finished" % M5, out)
        self.pngs(figs)
        with open(table) as f:
            text = f.read()
        self.assertEqual(text.count("\n## "), 1)
        self.assertIn("## P = 10 MPa, V = 1 m/s, gamma = 0.038 N", text)
        lines = [line for line in text.splitlines() if line.startswith("| ")]
        cells = {line.split(" | ")[0][2:]: [c.strip() for c in line.strip("| \n").split(" | ")] for line in lines}
        self.assertEqual(sorted(cells), sorted(["member", "main/" + MAIN, "members/" + M2, "members/" + M4,
                                                "members/" + M5, "**mean** (3 finished)", "**min to max**"]))
        head = cells["member"]
        col = lambda name: head.index(name)  # noqa: E731
        self.assertEqual(cells["members/" + M4][col("seed")], "4")
        self.assertEqual(cells["members/" + M5][col("status")], "killed")
        self.assertEqual(cells["main/" + MAIN][col("mu mean, t >= 2 ms")], "0.24")
        self.assertEqual(cells["**mean** (3 finished)"][col("mu mean, t >= 2 ms")], "0.2533")
        self.assertEqual(cells["**min to max**"][col("mu mean, t >= 2 ms")], "0.24 to 0.27")
        self.assertEqual(cells["**mean** (3 finished)"][col("beta at 2 ms")], "0.97")
        self.assertEqual(cells["**min to max**"][col("beta at end")], "0.8 to 0.9")
        self.assertEqual(cells["**mean** (3 finished)"][col("H_3c/h at end")], "0.132")
        self.assertEqual(cells["**min to max**"][col("H_3c/h at 2 ms")], "0.03 to 0.042")
        self.assertEqual(cells["**mean** (3 finished)"][col("dT_max at end [K]")], "63.33")
        self.assertEqual(cells["**min to max**"][col("T_uw - T_lw at end [K]")], "-6 to -4")
        self.assertEqual(cells["**mean** (3 finished)"][col("wall time [s]")], "1053")  # 1010, 1220, 930
        i_mean = np.mean([expected(s, dt=0.2 * MS if s == 4 else 0.1 * MS)["I_mean_2ms"] for s in (1, 2, 4)])
        self.assertEqual(cells["**mean** (3 finished)"][col("I mean, t >= 2 ms")], "%.4g" % i_mean)

    def test_finished_only(self):
        # the member folder's seed 5 was killed at 4 ms: --finished leaves it out of the figures, and says so
        plain, done = os.path.join(self.top, "all-members"), os.path.join(self.top, "finished-members")
        code, out = self.run_script(self.members, "--out", plain)
        self.assertEqual(code, 0, out)
        self.assertIn("4 points -> ", out)
        code, out = self.run_script(self.members, "--out", done, "--finished")
        self.assertEqual(code, 0, out)
        self.assertIn("1 of 4 points left out (not finished)", out)
        self.assertIn("3 points -> ", out)
        import matplotlib.image as mpimg
        self.assertFalse(np.array_equal(mpimg.imread(os.path.join(plain, "fig08_beta.png")),
                                        mpimg.imread(os.path.join(done, "fig08_beta.png"))))

    def test_without_members_as_before(self):
        # no --members, and --members whose points match none: the same figures (points without members
        # are drawn as without the option)
        plain, unmatched = os.path.join(self.top, "plain"), os.path.join(self.top, "unmatched")
        code, out = self.run_script(self.main, "--out", plain)
        self.assertEqual(code, 0, out)
        lonely = os.path.join(self.top, "lonely")
        campaign(lonely, [OTHER], seed_column=True)
        point(lonely, OTHER, 10, 1, 0.5, 2, 10 * MS)
        collect(lonely)
        code, out = self.run_script(self.main, "--members", lonely, "--out", unmatched)
        self.assertEqual(code, 0, out)
        import matplotlib.image as mpimg
        a, b = self.pngs(plain), self.pngs(unmatched)
        for name in self.FIGURES:
            self.assertTrue(np.array_equal(mpimg.imread(os.path.join(plain, name)),
                                           mpimg.imread(os.path.join(unmatched, name))), name)
        self.assertEqual(sorted(a), sorted(b))
        # with the members: every figure has MAIN's bars or band, so each differs
        ens = os.path.join(self.top, "with-members")
        code, out = self.run_script(self.main, "--members", self.members, "--out", ens)
        self.assertEqual(code, 0, out)
        for name in self.FIGURES:
            self.assertFalse(np.array_equal(mpimg.imread(os.path.join(plain, name)),
                                            mpimg.imread(os.path.join(ens, name))), name)
        code, out = self.run_script(self.main, "--table", os.path.join(self.top, "t.md"))
        self.assertEqual(code, 2, out)  # --table needs --members
        self.assertIn("needs --members", out)


@unittest.skipIf(cf is None, "matplotlib is missing")
class PaperStatements(unittest.TestCase):
    """scripts/paper_statements.py's measures, on the synthetic series: beta = 1 - g t/ms, so its damage rate
    is g in every window; mu is 5 before 2 ms, then c + 2 t."""

    @classmethod
    def setUpClass(cls):
        import paper_statements
        cls.ps = paper_statements
        cls.top = tempfile.mkdtemp(prefix="tribosim-statements-")
        cls.main, _ = make_campaigns(cls.top)
        collect(cls.main)
        cls.rows = {r["point"]: r for r in cf.drawable(cf.load(cls.main))}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.top, ignore_errors=True)

    def test_mu_course(self):
        c = SEEDS[1]["c"]
        early, mid, late, ratio = self.ps.mu_course(self.rows[MAIN])
        self.assertAlmostEqual(early, 5.0, delta=1e-12)
        # 1-3 ms: the rows 1.0-1.9 ms at 5, then 2.0-3.0 ms at c + 2 t
        self.assertAlmostEqual(mid, (50.0 + 11 * c + 2.0 * sum(k * 0.1 * MS for k in range(20, 31))) / 21, delta=1e-12)
        self.assertAlmostEqual(late, c + 2.0 * 9 * MS, delta=1e-12)  # the rows of 8-10 ms
        self.assertAlmostEqual(ratio, late / mid, delta=1e-15)

    def test_groups_and_rates(self):
        pts = sorted(self.rows.values(), key=lambda r: r["eta"])
        ten = [r for r in pts if r["P_MPa"] == 10]
        labels = [label for label, _ in self.ps.groups(ten)]
        self.assertEqual(labels[0], "eta <= 0.1 (2)")  # gamma 3.8e-3 and 3.8e-2 N at 10 MPa: eta 0.01, 0.1
        self.assertEqual(labels[1:], ["eta = 1"])
        for name, seed in ((MAIN, 1), (ALONE, 2)):
            t, beta = self.rows[name]["series"]["t"] * 1e3, self.rows[name]["series"]["beta"]
            for a, b in self.ps.ps.RATE_WINDOWS:
                self.assertAlmostEqual(self.ps.ps.window_rate(t, 1.0 - beta, a, b), SEEDS[seed]["g"], delta=1e-12)
        text = self.ps.report([r for r in pts if r["status"] == "finished"])

        def cells(prefix):
            line = [ln for ln in text.splitlines() if ln.startswith(prefix)][0]
            return [c.strip() for c in line.strip("| ").split("|")][2:]
        # MAIN and ALONE (g 0.01 and 0.015): the median 0.0125 /ms in every window
        rates = cells("| 10 MPa, 1 m/s | eta <= 0.1 (2) | 0.0")
        self.assertEqual(len(rates), len(self.ps.ps.RATE_WINDOWS))
        for v in rates:
            self.assertAlmostEqual(float(v), 0.0125, delta=0.0006)
        # SHORT (eta 1, 1.5 ms): g in the windows it covers, none in those it does not reach
        self.assertEqual(cells("| 10 MPa, 1 m/s | eta = 1 | 0.0"), ["0.01", "0.01", "-", "-", "-"])

RUN_HEADER = ("t[s],mu[-],beta[-],broken_bonds[-],third_body_particles[-],H_3c[m],H_3c_over_h[-],I[-],"
              "energy_residual[-],upper_wall_y[m],dT_max[K],T_uw_minus_T_lw[K]\n")


def run_folder(path, t_end, g=0.01, q=3.0, r=0.2, dt=0.1 * MS):
    """A run folder whose series is known in closed form (u = t / 1 ms): beta = 1 - g u; H_3c = (2 + u) mean
    diameters; mu 1 before 1 ms, then 0.2 + 0.01 u; I NaN before 1 ms, then 0.01 u; dT_max = q u,
    T_uw - T_lw = -r u; the upper wall 3 mm, 50 um higher at the row of 0.03 ms only, 4 um lower at the end."""
    os.makedirs(path)
    d = 2 * 19e-6
    times = rows_of(dt, t_end)
    lines = [RUN_HEADER]
    for j, t in enumerate(times):
        u = t / MS
        late = t >= 1 * MS * (1 - 1e-9)
        y = 3e-3 + (50e-6 if abs(t - 0.03 * MS) < 1e-12 else 0.0) - (4e-6 if j == len(times) - 1 else 0.0)
        row = [t, 0.2 + 0.01 * u if late else 1.0, 1.0 - g * u, 10 * u, 5 * u, (2 + u) * d, (2 + u) * d / 3e-3,
               0.01 * u if late else math.nan, 0.0, y, q * u, -r * u]
        lines.append(",".join("%.17g" % v for v in row) + "\n")
    write(os.path.join(path, "series.csv"), "".join(lines))
    write(os.path.join(path, "run.json"), json.dumps({"status": "completed", "series_rows": len(times),
                                                      "simulated_time_s": t_end, "wall_time_s": 60.0}))
    return path


@unittest.skipIf(cf is None, "matplotlib is missing")
class PaperMeasures(unittest.TestCase):
    """paper_study.measures' state at the paper's times and its windows after the running-in, on rows every
    0.01 ms (so 0.03 ms is a row) of a 10 ms run and a 3 ms one."""

    @classmethod
    def setUpClass(cls):
        import paper_study
        cls.ps = paper_study
        cls.top = tempfile.mkdtemp(prefix="tribosim-measures-")
        cls.ten = paper_study.measures(run_folder(os.path.join(cls.top, "ten"), 10 * MS, dt=0.01 * MS))
        cls.three = paper_study.measures(run_folder(os.path.join(cls.top, "three"), 3 * MS, g=0.02, dt=0.01 * MS))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.top, ignore_errors=True)

    def test_the_state_at_2_5_10_ms(self):
        m = self.ten
        for T in (2, 5, 10):
            self.assertAlmostEqual(m[f"a_damage_{T}ms"], 0.01 * T, delta=1e-12)  # the row at T, not the one before
            self.assertAlmostEqual(m[f"f_dTmax_{T}ms"], 3.0 * T, delta=1e-9)
            self.assertAlmostEqual(m[f"f_Tuw_Tlw_{T}ms"], -0.2 * T, delta=1e-9)
            # H_3c's mean over the rows T - 0.1 .. T: 2 + (T - 0.05) diameters
            self.assertAlmostEqual(m[f"c_H_diameters_{T}ms"], 2 + T - 0.05, delta=1e-9)

    def test_a_run_shorter_than_a_time_has_no_state_there(self):
        m = self.three
        self.assertAlmostEqual(m["a_damage_2ms"], 0.04, delta=1e-12)
        for k in ("a_damage_5ms", "a_damage_10ms", "c_H_diameters_5ms", "f_dTmax_10ms", "d_mu_last_2ms"):
            self.assertTrue(math.isnan(m[k]), k)

    def test_the_windows_after_the_running_in(self):
        m = self.ten
        self.assertAlmostEqual(m["d_mu_1_3"], 0.22, delta=1e-12)  # u's mean over the rows 1-3 ms is 2
        self.assertAlmostEqual(m["d_mu_last_2ms"], 0.29, delta=1e-12)  # and over 8-10 ms 9
        self.assertAlmostEqual(m["e_I_after_2ms"], 0.06, delta=1e-12)  # over 2-10 ms 6
        self.assertAlmostEqual(self.three["d_mu_1_3"], 0.22, delta=1e-12)
        self.assertAlmostEqual(m["upper_wall_rise_um"], 50.0, delta=1e-6)
        self.assertAlmostEqual(m["upper_wall_rise_at_ms"], 0.03, delta=1e-12)
        self.assertAlmostEqual(m["upper_wall_end_um"], -4.0, delta=1e-6)

    def test_the_tables_name_every_measure(self):
        keys = {k for k, _, _ in self.ps.TABLE}
        for k in ("a_damage_5ms", "c_H_diameters_2ms", "f_Tuw_Tlw_10ms", "d_mu_1_3", "e_I_after_2ms"):
            self.assertIn(k, keys)
            self.assertIn(k, self.ten)


if __name__ == "__main__":
    unittest.main()
