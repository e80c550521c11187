"""Tests of scripts/tribosim, the Python loader of run and campaign folders.

The helpers are tested on files written here; the loader on tiny runs of the binary $TRIBOSIM_EXE (the
tests that need it are skipped without it): a bonded quickstart cell with heat and contacts, run as a point
of a two-point sweep, and one without bonds. What is loaded is checked against what run.json, run.h5 and
h5py's direct read of the snapshots say, and the deck against the SI values of what it was given.

    TRIBOSIM_EXE=build/native/tribosim PYTHONPATH=scripts /usr/bin/python3 -m unittest -v tests.python.test_tribosim
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import tribosim  # noqa: E402
from tribosim import Quantity  # noqa: E402

EXE = os.environ.get("TRIBOSIM_EXE", "")
DECK = os.path.join(ROOT, "decks", "quickstart.yaml")
H = 1e-8  # s, the quickstart's time.h
INTERVAL = 1e-7  # s, its output.series.interval
SNAP_INTERVAL = 1e-6  # s, set below
DURATION = 3e-6  # s, set below: 300 steps, 31 rows, 4 snapshots
# Every run: short, and a looser rest criterion for the preparation (the loader is tested, not the physics).
COMMON = {"time.duration": "3 us", "output.snapshots.interval": "1 us", "preparation.rest": "1e-6"}
_tmp = None
_runs = {}


def _write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def _run(*args):
    """Run the binary; its output on failure."""
    p = subprocess.run([EXE] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise AssertionError("%s %s: exit %d\n%s" % (EXE, " ".join(args), p.returncode, p.stdout))
    return p.stdout


def runs():
    """The tiny runs, made once: {"campaign": sweep folder, "bonded": its first point, run, "bondless": a run}."""
    global _tmp
    if _runs:
        return _runs
    if not os.access(EXE, os.X_OK):
        raise AssertionError("TRIBOSIM_EXE=%r is not an executable" % EXE)
    _tmp = tempfile.mkdtemp(prefix="tribosim-py-")
    # A sweep of two points (P = 5 MPa and 8 MPa), the first one run: a bonded cell with heat and contacts.
    sets = dict(COMMON, **{"output.contacts": "true", "thermal.T0": "300 K"})
    sweep = _write(os.path.join(_tmp, "sweep.yaml"),
                   "base: %s\nset:\n%saxes:\n  - P: {key: walls.upper.y.pressure, values: [5 MPa, 8 MPa]}\n"
                   % (json.dumps(DECK), "".join("  %s: %s\n" % kv for kv in sets.items())))
    camp = os.path.join(_tmp, "campaign")
    _run("sweep", sweep, "-o", camp)
    with open(os.path.join(camp, "points.list")) as f:
        first = f.readline().strip()
    bonded = os.path.join(camp, first)
    _run("run", os.path.join(bonded, "deck.yaml"), "-o", bonded, "-q")
    # No bonds: Coulomb sample-sample and sample-upper wall laws (the deck's CZM keys are then warned about).
    bondless = os.path.join(_tmp, "bondless")
    args = ["run", DECK, "-o", bondless, "-q", "--set", "laws.sample.kind=coulomb", "--set", "walls.upper.law.kind=coulomb"]
    for k, v in COMMON.items():
        args += ["--set", "%s=%s" % (k, v)]
    _run(*args)
    _runs.update(campaign=camp, bonded=bonded, bondless=bondless)
    return _runs


def tearDownModule():
    if _tmp:
        shutil.rmtree(_tmp, ignore_errors=True)


def same(a, b):
    """Arrays of one shape and type, equal element by element (NaN equal to NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    return bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))


class Helpers(unittest.TestCase):
    """The pure readers, on text and files written here (no binary)."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="tribosim-py-unit-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_quantity_from_run_json(self):
        self.assertEqual(Quantity.from_json({"value": 10000000.0, "unit": "Pa"}), Quantity(1e7, "Pa"))
        q = Quantity.from_json({"value": 232, "unit": ""})
        self.assertIsInstance(q.value, float)  # an integer key reads as a float, as every number
        self.assertEqual(q, Quantity(232.0, ""))
        self.assertIs(Quantity.from_json({"value": True, "unit": ""}).value, True)
        self.assertEqual(Quantity.from_json({"value": "czm", "unit": ""}), Quantity("czm", ""))
        self.assertEqual(Quantity.from_json({"value": "", "unit": ""}), Quantity(None, ""))  # an unset key
        self.assertEqual(float(Quantity(1e-8, "s")), 1e-8)
        self.assertEqual(str(Quantity(1e7, "Pa")), "10000000 Pa")
        with self.assertRaises(TypeError):
            float(Quantity("czm"))
        with self.assertRaises(ValueError):
            Quantity.from_json(3.0)

    def test_quantity_from_run_h5_text(self):
        self.assertEqual(Quantity.parse("1e+07 Pa"), Quantity(1e7, "Pa"))
        self.assertEqual(Quantity.parse("10 W/(m K)"), Quantity(10.0, "W/(m K)"))
        self.assertEqual(Quantity.parse("-9.81 m/s^2"), Quantity(-9.81, "m/s^2"))
        self.assertEqual(Quantity.parse(b"232"), Quantity(232.0, ""))
        self.assertEqual(Quantity.parse("true"), Quantity(True, ""))
        self.assertEqual(Quantity.parse("false"), Quantity(False, ""))
        self.assertEqual(Quantity.parse(""), Quantity(None, ""))
        self.assertEqual(Quantity.parse("anderson"), Quantity("anderson", ""))
        self.assertTrue(math.isnan(Quantity.parse("nan").value))

    def test_series_header(self):
        names, units = tribosim.parse_header("t[s],mu[-],H_3c[m],W_walls[J],T_uw_minus_T_lw[K],step\n")
        self.assertEqual(names, ["t", "mu", "H_3c", "W_walls", "T_uw_minus_T_lw", "step"])
        self.assertEqual(units, {"t": "s", "mu": "-", "H_3c": "m", "W_walls": "J", "T_uw_minus_T_lw": "K", "step": ""})
        with self.assertRaises(ValueError):
            tribosim.parse_header("t[s],t[s]")

    def test_series_leaves_out_a_row_being_written(self):
        path = _write(os.path.join(self.dir, "series.csv"), "t[s],mu[-]\n0,0\n1e-07,0.5\n2e-07,nan\n3e-07,0.2")
        s, units = tribosim.read_series(path)
        self.assertEqual(len(s), 3)  # the last line has no newline yet: a row tribosim is still writing
        self.assertEqual(list(s.t), [0.0, 1e-7, 2e-7])
        self.assertEqual(s.mu[1], 0.5)
        self.assertTrue(math.isnan(s["mu"][2]))
        self.assertIn("mu", s)
        self.assertNotIn("beta", s)
        self.assertEqual(s.columns, ("t", "mu"))
        self.assertEqual(units["t"], "s")
        empty, _ = tribosim.read_series(_write(os.path.join(self.dir, "empty.csv"), "t[s],mu[-]\n"))
        self.assertEqual(len(empty), 0)
        self.assertIn("mu", empty)

    def test_series_refuses_a_bad_row(self):
        path = _write(os.path.join(self.dir, "series.csv"), "t[s],mu[-]\n0,0\n1e-07\n2e-07,0.1\n")
        with self.assertRaisesRegex(ValueError, r"series\.csv:3: 1 fields, the header has 2"):
            tribosim.read_series(path)
        path = _write(os.path.join(self.dir, "bad.csv"), "t[s],mu[-]\n0,abc\n")
        with self.assertRaisesRegex(ValueError, "bad.csv: a value that is not a number"):
            tribosim.read_series(path)

    def test_table_columns_numbers_or_text(self):
        path = _write(os.path.join(self.dir, "points.csv"),
                      'point,P,eta,rides,status\nP=5MPa,"5 MPa",0.1,1,finished\nP=10MPa,"10 MPa",,0,new\n')
        t = tribosim.read_table(path)
        self.assertEqual(list(t.point), ["P=5MPa", "P=10MPa"])
        self.assertEqual(list(t.P), ["5 MPa", "10 MPa"])  # a value with its unit stays text
        self.assertEqual(t.eta[0], 0.1)
        self.assertTrue(math.isnan(t.eta[1]))  # an empty cell of a number column
        self.assertEqual(t.rides.dtype, np.float64)
        self.assertEqual(list(tribosim.read_table(path, convert=False).eta), ["0.1", ""])

    def test_law_codes(self):
        text = ("0 coulomb (docs/model.md 4.1), 1 cohesive (4.2; also czm pairs not bonded or broken), "
                "2 intact czm bond (4.3)")
        self.assertEqual(tribosim.parse_law_codes(text), {0: "coulomb", 1: "cohesive", 2: "intact czm bond"})
        self.assertEqual(tribosim.parse_law_codes("0 a (x, y), 1 b"), {0: "a", 1: "b"})
        with self.assertRaises(ValueError):
            tribosim.parse_law_codes("coulomb, cohesive")

    def test_a_folder_that_is_not_a_run(self):
        missing = os.path.join(self.dir, "nowhere")
        with self.assertRaisesRegex(FileNotFoundError, "nowhere: no such run folder"):
            tribosim.load(missing)
        with self.assertRaises(FileNotFoundError) as e:
            tribosim.load(self.dir)
        self.assertIn(self.dir, str(e.exception))
        self.assertIn("no run.json", str(e.exception))
        _write(os.path.join(self.dir, "points.csv"), "point\n")
        with self.assertRaisesRegex(FileNotFoundError, "a campaign folder"):
            tribosim.load(self.dir)
        _write(os.path.join(self.dir, "run.json"), '{"status": "compl')
        with self.assertRaisesRegex(ValueError, "run.json: not valid JSON"):
            tribosim.load(self.dir)
        _write(os.path.join(self.dir, "run.json"), '{"status": "completed"}')
        run = tribosim.load(self.dir)
        with self.assertRaisesRegex(FileNotFoundError, "no series.csv"):
            run.series
        with self.assertRaisesRegex(IndexError, "no snapshot"):
            run.snapshot()
        self.assertEqual(run.deck, {})

    def test_a_folder_that_is_not_a_campaign(self):
        with self.assertRaises(FileNotFoundError) as e:
            tribosim.load_campaign(self.dir)
        self.assertIn(self.dir, str(e.exception))
        self.assertIn("no points.csv", str(e.exception))

    def test_series_frame_needs_pandas_only_there(self):
        _write(os.path.join(self.dir, "run.json"), '{"status": "completed"}')
        _write(os.path.join(self.dir, "series.csv"), "t[s],mu[-]\n0,0\n1e-07,0.5\n")
        run = tribosim.load(self.dir)
        saved = sys.modules.get("pandas")
        sys.modules["pandas"] = None  # import pandas then raises ImportError, as without pandas
        try:
            with self.assertRaisesRegex(ImportError, "pandas.*does not require"):
                run.series_frame()
        finally:
            if saved is None:
                del sys.modules["pandas"]
            else:
                sys.modules["pandas"] = saved
        self.assertEqual(list(run.series.mu), [0.0, 0.5])  # the record array needs no pandas

    def test_snapshots_of_files_written_here(self):
        _write(os.path.join(self.dir, "run.json"), '{"status": "completed"}')
        times = [0.0, 1e-3, 2e-3, 4e-3]
        for k, t in enumerate(times):
            with h5py.File(os.path.join(self.dir, "snap_%06d.h5" % k), "w") as f:
                g = f.create_group("snap_%06d" % k)
                g.attrs["t"] = t
                if k:  # the first one without a step (as plate_validation's self-test writes them)
                    g.attrs["step"] = 10 * k
                d = g.create_dataset("x", data=np.arange(3.0) + k)
                d.attrs["unit"] = "m"
                g.create_dataset("kind", data=np.array([0, 1, 2], dtype=np.int32))
        run = tribosim.load(self.dir)
        self.assertEqual(len(run.snapshots), 4)
        self.assertTrue(np.array_equal(run.snapshot_times, times))
        self.assertIsNone(run.snapshot(0).step)
        self.assertEqual(run.snapshot(-1).step, 30)
        self.assertEqual(run.snapshot().index, 3)  # the default: the last
        self.assertEqual(run.snapshot(t=1.4e-3).t, 1e-3)  # the nearest
        self.assertEqual(run.snapshot(t=3.1e-3).t, 4e-3)
        self.assertEqual(run.snapshot(t=1.5e-3).t, 1e-3)  # as near to both: the earlier
        self.assertEqual(run.snapshot(t=-1.0).t, 0.0)
        snap = run.snapshots[2]
        self.assertEqual(list(snap.x), [2.0, 3.0, 4.0])
        self.assertIs(snap["x"], snap.x)
        self.assertEqual(snap.units, {"x": "m", "kind": ""})
        self.assertNotIn("T", snap)
        self.assertIsNone(snap.contacts)
        self.assertEqual(snap.n, 3)
        with self.assertRaisesRegex(AttributeError, "no array 'beta_i'"):
            snap.beta_i
        with self.assertRaises(KeyError):
            snap["T"]
        with self.assertRaises(IndexError):
            run.snapshot(4)
        with self.assertRaises(ValueError):
            run.snapshot(0, t=0.0)


@unittest.skipUnless(EXE, "TRIBOSIM_EXE names no tribosim binary")
class Manage(unittest.TestCase):
    """tribosim.manage, the campaign tools: a point's state from its files, no binary needed."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="tribosim-manage-")
        self.addCleanup(shutil.rmtree, self.dir)

    def point(self, name, status=None, rows=None, series_rows=None, checkpoint=False, lock=False):
        from tribosim import manage
        p = os.path.join(self.dir, name)
        os.makedirs(p)
        if status is not None:
            _write(os.path.join(p, "run.json"), json.dumps({"status": status, "series_rows": series_rows or 0}))
        if rows is not None:
            _write(os.path.join(p, "series.csv"), "t[s]\n" + "".join("%g\n" % k for k in range(rows)))
        if checkpoint:
            _write(os.path.join(p, "checkpoint.h5"), "")
        if lock:
            _write(os.path.join(p, "tribosim.lock"), "pid 1 on elsewhere\n")
        return manage.state(p)

    def test_states(self):
        self.assertEqual(self.point("new"), "new")
        self.assertEqual(self.point("stopped", checkpoint=True), "checkpointed")
        self.assertEqual(self.point("interrupted", status="interrupted", rows=3, checkpoint=True), "checkpointed")
        self.assertEqual(self.point("finished", status="completed", rows=5, series_rows=5), "finished")
        # a series cut (or replaced) after run.json was written
        self.assertEqual(self.point("cut", status="completed", rows=4, series_rows=5), "inconsistent")
        # run.json says running and nobody holds the lock: killed
        self.assertEqual(self.point("killed", status="running", rows=2, lock=True), "killed")
        self.assertEqual(self.point("failed", status="numerical_failure", rows=2), "numerical_failure")

    def test_running_is_a_held_lock(self):
        import fcntl
        from tribosim import manage
        self.point("live", status="running", rows=2, lock=True)
        with open(os.path.join(self.dir, "live", "tribosim.lock")) as f:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)  # (as a live tribosim holds it)
            self.assertEqual(manage.state(os.path.join(self.dir, "live")), "running")
        self.assertEqual(manage.state(os.path.join(self.dir, "live")), "killed")

    def test_points_are_the_folders_of_points_list(self):
        from tribosim import manage
        for name in ("a", "b"):
            os.makedirs(os.path.join(self.dir, name))
        _write(os.path.join(self.dir, "points.list"), "a\nb\n")
        self.assertEqual(manage.points(self.dir), [os.path.join(self.dir, "a"), os.path.join(self.dir, "b")])
        _write(os.path.join(self.dir, "points.list"), "a\n../b\n")  # not a point of this campaign
        with self.assertRaises(SystemExit):
            manage.points(self.dir)

    def test_projection_from_the_finished_points_cost(self):
        from tribosim import manage
        # two finished points of 10 ms: 100 s and 300 s of shear (20 s a simulated ms), 10 s and 30 s to prepare
        costs = [{"state": "finished", "done": 0.01, "planned": 0.01, "shear_wall": 100.0, "prep_wall": 10.0},
                 {"state": "finished", "done": 0.01, "planned": 0.01, "shear_wall": 300.0, "prep_wall": 30.0},
                 {"state": "running", "done": 0.004, "planned": 0.01, "shear_wall": 0.0, "prep_wall": 0.0},
                 {"state": "new", "done": None, "planned": None, "shear_wall": 0.0, "prep_wall": 0.0}]
        left, rate, prep = manage.projection(costs)
        self.assertAlmostEqual(rate, 20000.0)  # wall s per simulated s
        self.assertAlmostEqual(prep, 20.0)
        self.assertIsNone(left[0])
        self.assertAlmostEqual(left[2], 0.006 * 20000.0)  # 6 ms left at 20 s a ms
        self.assertAlmostEqual(left[3], 0.01 * 20000.0 + 20.0)  # the others' 10 ms, and a preparation
        self.assertEqual(manage.projection(costs[2:]), ([None, None], None, None))  # nothing finished: unknown
        self.assertEqual([manage.duration_text(x) for x in (45, 720, 12240)], ["45 s", "12 min", "3.4 h"])

    def test_manage_needs_only_the_standard_library(self):
        code = ("import sys; sys.path.insert(0, sys.argv[1]); import tribosim.manage; "
                "print('numpy' in sys.modules, 'h5py' in sys.modules)")
        out = subprocess.run([sys.executable, "-c", code, os.path.join(ROOT, "scripts")], stdout=subprocess.PIPE,
                             text=True, check=True).stdout
        self.assertEqual(out.strip(), "False False")


class BondedRun(unittest.TestCase):
    """The bonded cell with heat and contacts: what is loaded against what the run wrote."""

    @classmethod
    def setUpClass(cls):
        cls.dir = runs()["bonded"]
        cls.r = tribosim.load(cls.dir)
        with open(os.path.join(cls.dir, "run.json")) as f:
            cls.info = json.load(f)

    def test_completed(self):
        self.assertEqual(self.r.status, "completed")
        self.assertEqual(self.r.info, self.info)

    def test_series_rows_are_run_json_series_rows(self):
        self.assertEqual(len(self.r.series), self.info["series_rows"])
        self.assertEqual(len(self.r.series), round(DURATION / INTERVAL) + 1)

    def test_time_column(self):
        t = self.r.series.t
        self.assertEqual(t[0], 0.0)
        self.assertTrue(np.all(np.diff(t) > 0), "t strictly increasing")
        self.assertTrue(np.allclose(np.diff(t), INTERVAL, rtol=1e-9), "a row every output.series.interval")
        self.assertLessEqual(abs(t[-1] - self.info["simulated_time_s"]), INTERVAL)
        self.assertAlmostEqual(self.info["simulated_time_s"], DURATION, delta=H / 2)

    def test_columns_and_units(self):
        for col, unit in (("t", "s"), ("mu", "-"), ("beta", "-"), ("F_n", "N"), ("H_3c", "m"), ("dT_max", "K")):
            self.assertIn(col, self.r.series)
            self.assertEqual(self.r.units[col], unit, col)
        self.assertEqual(self.r.columns[0], "t")

    def test_series_equals_run_h5_series(self):
        with h5py.File(os.path.join(self.dir, "run.h5"), "r") as f:
            g = f["series"]
            self.assertEqual(sorted(g), sorted(self.r.columns))
            for col in self.r.columns:
                self.assertTrue(same(g[col][()], self.r.series[col]), col)
                self.assertEqual(g[col].attrs["unit"], self.r.units[col], col)

    def test_mu_is_the_force_ratio(self):
        s = self.r.series
        on = s.F_n > 0
        self.assertGreater(on.sum(), len(s) // 2)
        self.assertTrue(np.allclose(s.mu[on], s.F_t[on] / s.F_n[on], rtol=1e-12, atol=0.0), "mu = F_t / F_n (eq. 20)")

    def test_deck_values_in_si(self):
        run = self.r
        self.assertEqual(run.deck["walls.upper.y.pressure"], Quantity(5e6, "Pa"))  # the sweep's 5 MPa
        self.assertEqual(run.value("walls.upper.y.pressure"), 5e6)
        self.assertEqual(run.deck["packing.r_mean"].unit, "m")
        self.assertAlmostEqual(run.value("packing.r_mean"), 0.019e-3, delta=1e-18)  # the deck's 0.019 mm
        self.assertAlmostEqual(run.value("packing.width"), 0.6e-3, delta=1e-18)  # 0.6 mm
        self.assertAlmostEqual(run.value("laws.sample.C_n"), 1e14, delta=1.0)  # 1e5 MPa/mm in Pa/m
        self.assertEqual(run.deck["laws.sample.C_n"].unit, "Pa/m")
        self.assertAlmostEqual(run.value("laws.sample.w"), 100.0, delta=1e-12)  # 0.1 mJ/mm^2 in J/m^2
        self.assertAlmostEqual(run.value("time.h"), H, delta=1e-22)
        self.assertAlmostEqual(run.value("time.duration"), DURATION, delta=1e-20)  # the sweep's 3 us
        self.assertEqual(run.value("thermal.T0"), 300.0)
        self.assertEqual(run.value("packing.count"), 232.0)
        self.assertIs(run.value("output.contacts"), True)
        self.assertEqual(run.value("laws.sample.kind"), "czm")
        self.assertIsNone(run.value("packing.nx"))  # unset by the deck
        self.assertEqual(run.value("packing.nx", 4), 4)
        self.assertEqual(run.value("no.such.key", "x"), "x")
        with self.assertRaisesRegex(KeyError, "did you mean 'walls.upper.y.pressure'"):
            run.value("walls.upper.y.presure")

    def test_deck_equals_run_h5_deck(self):
        with h5py.File(os.path.join(self.dir, "run.h5"), "r") as f:
            attrs = dict(f["deck"].attrs)
        self.assertEqual(sorted(attrs), sorted(self.r.deck))
        for key, q in self.r.deck.items():
            text = Quantity.parse(attrs[key])
            if q.is_number():
                self.assertAlmostEqual(text.value, q.value, delta=1e-14 * abs(q.value), msg=key)
                self.assertEqual(text.unit, q.unit, key)
            elif key != "title":  # (a title is any text)
                self.assertEqual(text.value, q.value, key)

    def test_snapshot_times(self):
        self.assertEqual(len(self.r.snapshots), self.info["snapshots"])
        self.assertTrue(np.allclose(self.r.snapshot_times, [0.0, 1e-6, 2e-6, 3e-6], rtol=0.0, atol=1e-15))
        self.assertEqual(self.r.snapshot(-1).t, self.r.snapshot_times[-1])
        self.assertEqual(self.r.snapshot(t=1.4e-6).index, 1)
        self.assertEqual(self.r.snapshot(t=1.6e-6).index, 2)
        self.assertEqual(self.r.snapshot(t=1.0).index, 3)
        with self.assertRaises(IndexError):
            self.r.snapshot(4)

    def test_snapshot_equals_h5py(self):
        for k in (0, 2):
            snap = self.r.snapshot(k)
            with h5py.File(os.path.join(self.dir, "snap_%06d.h5" % k), "r") as f:
                g = f["snap_%06d" % k]
                self.assertEqual(snap.t, g.attrs["t"])
                self.assertEqual(snap.step, g.attrs["step"])
                self.assertEqual(snap.step, round(snap.t / H))
                names = [n for n in g if isinstance(g[n], h5py.Dataset)]
                self.assertEqual(sorted(snap.keys()), sorted(names))
                for n in names:
                    self.assertTrue(same(snap[n], g[n][()]), n)
                    self.assertEqual(snap.units[n], g[n].attrs.get("unit", ""), n)
                c = g["contacts"]
                for n in c:
                    self.assertTrue(same(snap.contacts[n], c[n][()]), n)

    def test_snapshot_arrays(self):
        snap = self.r.snapshot(-1)
        for n in ("x", "y", "r", "vx", "vy", "omega", "kind", "beta_i", "T"):
            self.assertIn(n, snap)
            self.assertEqual(len(snap[n]), snap.n, n)
        self.assertGreater(snap.n, self.r.value("packing.count"))  # the sample's disks, then the walls'
        self.assertEqual(snap.units["x"], "m")
        self.assertEqual(snap.units["vx"], "m/s")
        self.assertEqual(snap.units["T"], "K")
        self.assertTrue(set(np.unique(snap.kind)) <= {0, 1, 2})
        wall, sample = snap.kind == 2, snap.kind != 2
        self.assertTrue(np.all(np.isnan(snap.beta_i[wall])), "beta_i is NaN on wall disks")
        self.assertTrue(np.all((snap.beta_i[sample] >= 0) & (snap.beta_i[sample] <= 1)))
        self.assertTrue(np.all(snap.r > 0))
        self.assertTrue(np.all(np.abs(snap.T - 300.0) < 50.0), "T near T0 after 3 us")

    def test_contacts(self):
        L = self.r.value("packing.width")  # the period in x
        reach = self.r.value("detection.skin") + self.r.value("walls.upper.law.bond_distance")
        for k in range(1, len(self.r.snapshots)):
            snap = self.r.snapshot(k)
            c = snap.contacts
            self.assertIsNotNone(c)
            m = len(c)
            self.assertGreater(m, 0)
            for n in ("i", "j", "R_n", "R_t", "law", "beta"):
                self.assertEqual(len(c[n]), m, n)
            self.assertEqual(c.units["R_n"], "N")
            self.assertTrue(np.all((c.i >= 0) & (c.i < snap.n)) and np.all((c.j >= 0) & (c.j < snap.n)))
            self.assertTrue(np.all(c.i != c.j))
            self.assertEqual(c.law_codes, {0: "coulomb", 1: "cohesive", 2: "intact czm bond"})
            self.assertTrue(set(np.unique(c.law)) <= set(c.law_codes))
            self.assertTrue(np.all(c.beta[c.law == 2] > 0), "an intact bond has beta > 0")
            if "xyz" in c:  # the endpoints for the XDMF index, where the C++ side writes them
                self.assertEqual(c.xyz.shape, (2 * m, 3))
            # the pairs are near each other (across the period): i and j index the snapshot's disks
            dx = snap.x[c.j] - snap.x[c.i]
            dx -= L * np.round(dx / L)
            gap = np.hypot(dx, snap.y[c.j] - snap.y[c.i]) - snap.r[c.i] - snap.r[c.j]
            self.assertLess(gap.max(), reach)
            self.assertGreater(gap.min(), -0.05 * snap.r.min())
            # the series row of the same step counts them
            row = int(np.argmin(np.abs(self.r.series.t - snap.t)))
            self.assertEqual(self.r.series.contacts[row], m, "t = %g" % snap.t)


@unittest.skipUnless(EXE, "TRIBOSIM_EXE names no tribosim binary")
class BondlessRun(unittest.TestCase):
    """The cell without bonds: no damage columns, no beta_i, no contacts group."""

    @classmethod
    def setUpClass(cls):
        cls.r = tribosim.load(runs()["bondless"])

    def test_what_a_run_without_bonds_has(self):
        run = self.r
        self.assertEqual(run.status, "completed")
        self.assertEqual(len(run.series), run.info["series_rows"])
        self.assertEqual(run.value("laws.sample.kind"), "coulomb")
        for col in ("beta", "broken_bonds", "H_3c", "dT_max"):
            self.assertNotIn(col, run.series)
        self.assertIn("mu", run.series)
        snap = run.snapshot(-1)
        self.assertNotIn("beta_i", snap)
        self.assertNotIn("T", snap)
        self.assertIsNone(snap.contacts)
        self.assertFalse(np.any(snap.kind == 1), "no third body without bonds")


@unittest.skipUnless(EXE, "TRIBOSIM_EXE names no tribosim binary")
class Campaign(unittest.TestCase):
    """The sweep folder: points.csv, points.list, one point run, campaign.csv from scripts/campaign collect."""

    @classmethod
    def setUpClass(cls):
        cls.dir = runs()["campaign"]

    def test_campaign(self):
        camp = tribosim.load_campaign(self.dir)
        with open(os.path.join(self.dir, "points.list")) as f:
            self.assertEqual(list(camp.names), [line.strip() for line in f if line.strip()])
        self.assertEqual(len(camp), 2)
        self.assertEqual(list(camp.points.P), ["5 MPa", "8 MPa"])
        self.assertEqual(camp.run(camp.names[0]).value("walls.upper.y.pressure"), 5e6)
        with self.assertRaisesRegex(FileNotFoundError, "not run yet"):
            camp.run(camp.names[1])
        with self.assertRaises(KeyError):
            camp.run("no-such-point")
        self.assertEqual([n for n, _ in camp.runs()], [camp.names[0]])
        if not os.path.exists(os.path.join(self.dir, "campaign.csv")):
            with self.assertRaisesRegex(FileNotFoundError, "scripts/campaign collect"):
                camp.results
            subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "campaign"), "collect", self.dir],
                           check=True, stdout=subprocess.DEVNULL)
        table = tribosim.load_campaign(self.dir).results
        self.assertEqual(list(table.point), list(camp.names))
        self.assertEqual(list(table.P_MPa[:1]), [5.0])
        run = camp.run(camp.names[0])
        self.assertAlmostEqual(table.t_end_ms[0], 1e3 * run.series.t[-1], delta=1e-9)
        self.assertAlmostEqual(table.beta_final[0], run.series.beta[-1], delta=1e-6)


@unittest.skipUnless(EXE, "TRIBOSIM_EXE names no tribosim binary")
class Overview(unittest.TestCase):
    """scripts/run_overview.py draws a run without bonds and one with bonds and heat."""

    def test_png_of_each_run(self):
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            self.skipTest("matplotlib is not installed (the figure tools need it)")
        folders = runs()
        for name in ("bondless", "bonded"):
            png = os.path.join(_tmp, "overview-%s.png" % name)
            p = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "run_overview.py"), folders[name],
                                "--out", png], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            self.assertEqual(p.returncode, 0, p.stdout)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
            self.assertGreater(os.path.getsize(png), 20000, name)


if __name__ == "__main__":
    unittest.main()


@unittest.skipUnless(EXE, "TRIBOSIM_EXE names no tribosim binary")
class BenchThreads(unittest.TestCase):
    """scripts/bench_threads.py continues a checkpointed run on one and two threads, in copies: the same sweeps a
    step either way (a run's results do not depend on the threads), the run left as it was."""

    def test_continues_a_run_on_each_thread_count(self):
        tmp = tempfile.mkdtemp(prefix="tribosim-bench-")
        try:
            out = os.path.join(tmp, "run")
            args = ["run", DECK, "-o", out, "-q", "--threads", "1"]
            for k, v in dict(COMMON, **{"output.checkpoint.interval": "1 us"}).items():
                args += ["--set", "%s=%s" % (k, v)]
            _run(*args)
            before = os.path.getmtime(os.path.join(out, "run.json"))
            md = os.path.join(tmp, "threads.md")
            p = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "bench_threads.py"), out, "--bin", EXE,
                                "--window", "0.5 us", "--threads", "1,2", "--repeat", "1", "--md", md],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            self.assertEqual(p.returncode, 0, p.stdout)
            with open(md) as f:
                rows = [line.split("|")[1:-1] for line in f if line.startswith("| run ") and "threads" not in line]
            self.assertEqual([r[1].strip() for r in rows], ["1", "2"])
            self.assertEqual(rows[0][3], rows[1][3])  # sweeps a step
            self.assertEqual(rows[0][5].strip(), "1.00")
            self.assertEqual(os.path.getmtime(os.path.join(out, "run.json")), before)  # the run itself untouched
        finally:
            shutil.rmtree(tmp)


class HeatCompare(unittest.TestCase):
    """scripts/heat_compare.py: two runs whose heat alone differs (psi 1 against 0.5) have the same mechanics, and
    the table gives each run's temperatures and their difference."""

    def test_same_mechanics_other_heat(self):
        tmp = tempfile.mkdtemp(prefix="tribosim-heat-")
        try:
            outs = []
            for psi in ("1", "0.5"):
                out = os.path.join(tmp, "psi" + psi)
                args = ["run", DECK, "-o", out, "-q", "--threads", "1"]
                for k, v in dict(COMMON, **{"thermal.T0": "300 K", "thermal.psi": psi}).items():
                    args += ["--set", "%s=%s" % (k, v)]
                _run(*args)
                outs.append(out)
            md = os.path.join(tmp, "heat.md")
            p = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "heat_compare.py"), outs[0], outs[1],
                                "--times", "0.001,0.002,0.003", "--md", md],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            self.assertEqual(p.returncode, 0, p.stdout)
            with open(md) as f:
                text = f.read()
            self.assertIn("Mechanics (mu, beta, broken_bonds): the same at every row.", text)
            rows = [line.split("|")[1:-1] for line in text.splitlines() if line.startswith("| 0.00")]
            self.assertEqual([r[0].strip() for r in rows], ["0.001", "0.002", "0.003"])
            last = rows[-1]
            q_before, q_after = float(last[7]), float(last[8])
            self.assertGreater(q_before, 0.0)
            self.assertAlmostEqual(q_after / q_before, 0.5, places=3)  # psi halves the heat (4 digits printed)
            self.assertLess(float(last[3]), 0.0)                      # so the hottest disk is cooler
        finally:
            shutil.rmtree(tmp)
