"""Tests of scripts/fretting_loop.py on a synthetic fretting run written here (no binary): a lower wall
displaced A sin(2 pi f t) under a Coulomb plateau F_t = mu F_n sign(v) (gross slip, a rectangle of a loop)
encloses 4 A mu F_n a cycle, and an elastic F_t = k x (no slip) none; and scripts/run_overview.py's title of
such a run while it runs.

    PYTHONPATH=scripts /usr/bin/python3 -m unittest -v tests.python.test_fretting_loop
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")
sys.path.insert(0, SCRIPTS)
import tribosim  # noqa: E402
import fretting_loop  # noqa: E402

A, F, MU, FN = 20e-6, 1000.0, 0.3, 5.0  # m, Hz, -, N
ROWS_PER_CYCLE = 2000


def write_run(folder, force, cycles=3, status="completed"):
    """A run folder of `cycles` cycles, F_t = force(phase) with phase 2 pi f t."""
    os.makedirs(folder)
    n = cycles * ROWS_PER_CYCLE
    lines = ["t[s],mu[-],beta[-],F_t[N],F_n[N],lower_wall_x[m],dT_max[K]"]
    for k in range(n + 1):
        t = k / (F * ROWS_PER_CYCLE)
        ph = 2 * math.pi * F * t
        Ft = force(ph)
        lines.append(f"{t!r},{Ft / FN!r},{1 - 0.01 * k / n!r},{Ft!r},{FN!r},{1e-3 + A * math.sin(ph)!r},{2.0 * k / n!r}")
    with open(os.path.join(folder, "series.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    resolved = {"walls.lower.x.amplitude": {"value": A, "unit": "m"}, "walls.lower.x.frequency": {"value": F, "unit": "Hz"}}
    with open(os.path.join(folder, "run.json"), "w") as f:
        json.dump({"status": status, "series_rows": n + 1, "resolved": resolved}, f)


def plateau(ph):  # Coulomb's gross slip: mu F_n along the velocity A omega cos(ph)
    c = math.cos(ph)
    return MU * FN * (1.0 if c > 0 else -1.0 if c < 0 else 0.0)


class FrettingLoop(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="fretting_loop_")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_cycles_and_the_energy_of_gross_slip(self):
        path = os.path.join(self.dir, "slip")
        write_run(path, plateau)
        run = tribosim.load(path)
        amplitude, frequency, rows = fretting_loop.cycles(run)
        self.assertEqual((amplitude, frequency), (A, F))
        self.assertEqual(rows, [(0, 2000), (2000, 4000), (4000, 6000)])
        x = run.series.lower_wall_x - run.series.lower_wall_x[0]
        for a, b in rows:
            E = fretting_loop.loop_energy(run.series.F_t[a:b + 1], x[a:b + 1])
            # the rectangle 2 A by 2 mu F_n; the trapezoid rule misses at most one row's travel at each reversal
            self.assertAlmostEqual(E / (4 * A * MU * FN), 1.0, delta=2e-3)

    def test_an_elastic_loop_encloses_nothing(self):
        path = os.path.join(self.dir, "stick")
        write_run(path, lambda ph: 1e4 * A * math.sin(ph))
        run = tribosim.load(path)
        x = run.series.lower_wall_x - run.series.lower_wall_x[0]
        for a, b in fretting_loop.cycles(run)[2]:
            self.assertLess(abs(fretting_loop.loop_energy(run.series.F_t[a:b + 1], x[a:b + 1])), 1e-9 * 4 * A * MU * FN)

    def test_the_script_writes_its_table_and_figure(self):
        path = os.path.join(self.dir, "slip")
        write_run(path, plateau)
        table = os.path.join(self.dir, "loops.md")
        out = subprocess.run([sys.executable, os.path.join(SCRIPTS, "fretting_loop.py"), path, "--table", table],
                             capture_output=True, text=True, check=True).stdout
        self.assertIn("amplitude 20 um, frequency 1000 Hz, 3 whole cycle(s)", out)
        with open(table) as f:
            rows = [line for line in f if line.startswith("| 1 ") or line.startswith("| 3 ")]
        self.assertEqual(len(rows), 2)
        self.assertIn("| 0.300 |", rows[0])  # mean |mu|
        self.assertTrue(os.path.isfile(os.path.join(path, "fretting.png")))

    def test_a_run_without_an_oscillating_wall_is_refused(self):
        path = os.path.join(self.dir, "sliding")
        write_run(path, plateau)
        with open(os.path.join(path, "run.json"), "w") as f:
            json.dump({"status": "completed", "resolved": {"walls.lower.x.velocity": {"value": 1.0, "unit": "m/s"}}}, f)
        with self.assertRaises(SystemExit) as e:
            fretting_loop.cycles(tribosim.load(path))
        self.assertIn("does not oscillate", str(e.exception))


class OverviewTitle(unittest.TestCase):
    """scripts/run_overview.py's title and |v| scale of an oscillating lower wall, and of a run still running."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="overview_title_")
        try:
            import run_overview  # noqa: F401  (needs matplotlib)
        except ImportError:
            self.skipTest("matplotlib is not installed (the figure tools need it)")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_a_running_fretting_run(self):
        import run_overview
        path = os.path.join(self.dir, "running")
        write_run(path, plateau, status="running")  # run.json has no simulated time yet: the series has 3 ms
        run = tribosim.load(path)
        lines = run_overview.title_lines(run, run.series)
        self.assertEqual(lines[0], "running: running, 3 ms simulated")
        self.assertIn("lower wall oscillating +-20 um at 1000 Hz", lines[-1])
        self.assertAlmostEqual(run_overview.wall_speed(run), 2 * math.pi * A * F)

    def test_a_sliding_run_keeps_its_time_and_speed(self):
        import run_overview
        path = os.path.join(self.dir, "sliding")
        write_run(path, plateau)
        with open(os.path.join(path, "run.json"), "w") as f:
            json.dump({"status": "completed", "simulated_time_s": 0.01,
                       "resolved": {"walls.lower.x.velocity": {"value": 2.0, "unit": "m/s"}}}, f)
        run = tribosim.load(path)
        lines = run_overview.title_lines(run, run.series)
        self.assertEqual(lines[0], "sliding: completed, 10 ms simulated")
        self.assertEqual(lines[-1], "lower wall sliding at V = 2 m/s")
        self.assertEqual(run_overview.wall_speed(run), 2.0)

    def test_a_title_replaces_the_decks(self):
        import run_overview
        path = os.path.join(self.dir, "titled")
        write_run(path, plateau)
        with open(os.path.join(path, "run.json"), "w") as f:
            json.dump({"status": "completed", "simulated_time_s": 0.01,
                       "resolved": {"title": {"value": "cell at P = 10 MPa", "unit": ""},
                                    "walls.upper.y.pressure": {"value": 1e6, "unit": "Pa"}}}, f)
        run = tribosim.load(path)
        self.assertEqual(run_overview.title_lines(run, run.series),
                         ["titled: completed, 10 ms simulated", "cell at P = 10 MPa",
                          "upper wall pressed at P = 1 MPa"])
        self.assertEqual(run_overview.title_lines(run, run.series, "cell at 1 MPa")[1], "cell at 1 MPa")
        self.assertEqual(run_overview.title_lines(run, run.series, ""),
                         ["titled: completed, 10 ms simulated", "upper wall pressed at P = 1 MPa"])


class OverviewMuPanel(unittest.TestCase):
    """run_overview's mu panel with the raw rows: its frame is the running mean's range after the
    running-in (two windows), so a running-in spike of 40 and rows swinging by +-5 leave a mean of 0.25 readable."""

    def test_the_spike_is_clipped(self):
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
            import numpy as np
            import run_overview
        except ImportError:
            self.skipTest("matplotlib is not installed (the figure tools need it)")
        t = np.arange(0, 10001) * 1e-6  # 10 ms, a row every 1 us
        mu = 0.25 + 5.0 * np.where(np.arange(t.size) % 2, 1.0, -1.0)  # rows swinging +-5 about 0.25
        mu[:20] = 40.0  # the interlock's spike, in the first 0.02 ms
        fig, ax = plt.subplots()
        run_overview.series_panels([ax], [("run", {"t": t, "mu": mu})], mu_window=0.25, keys=["mu"], raw=True)
        lo, hi = ax.get_ylim()
        plt.close(fig)
        self.assertEqual(lo, 0.0)
        self.assertGreater(hi, 0.25)
        self.assertLess(hi, 0.3)  # the mean over 0.25 ms (250 rows, 125 of each sign) is 0.25; 10 % to spare


if __name__ == "__main__":
    unittest.main()
