"""Tests of hostload.py (run by crates/texfilter-cli/tests/bench_cli.rs through
`python3 -m unittest`): the /proc/stat parse, the other processes' share against numbers
worked by hand, and the flag."""

import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hostload  # noqa: E402

STAT = """cpu  1000 20 300 5000 40 5 6 70 9 0
cpu0 500 10 150 2500 20 2 3 35 4 0
intr 12345
"""


def snap(busy, steal, total, own_s, wall_s, cores=2, hz=100):
    return {"stat": (busy, steal, total), "own_s": own_s, "wall_s": wall_s,
            "tick_hz": hz, "cores": cores}


class HostLoad(unittest.TestCase):
    def test_the_aggregate_line_is_parsed(self):
        # busy = user + nice + system + irq + softirq; total adds idle, iowait and steal.
        self.assertEqual(hostload.parse_proc_stat(STAT), (1331, 70, 6441))
        with self.assertRaises(ValueError):
            hostload.parse_proc_stat("cpu0 1 2 3 4\n")

    def test_other_processes_are_the_busy_time_less_our_own(self):
        # 2 cores for 10 s: 20 s of capacity (2000 ticks). 15 s busy, 10 of them ours.
        load = hostload.other_load(snap(0, 0, 0, 0.0, 0.0), snap(1500, 0, 2000, 10.0, 10.0))
        self.assertEqual(load, {"other": 0.25, "steal": 0.0, "busy": True})
        # 10.5 s busy: half a second of others' is 2.5 %, under the flag.
        load = hostload.other_load(snap(0, 0, 0, 0.0, 0.0), snap(1050, 0, 2000, 10.0, 10.0))
        self.assertEqual(load, {"other": 0.025, "steal": 0.0, "busy": False})
        # A hypervisor that stole 3 s of the 20 flags the run too.
        load = hostload.other_load(snap(0, 0, 0, 0.0, 0.0), snap(1000, 300, 2000, 10.0, 10.0))
        self.assertEqual(load, {"other": 0.0, "steal": 0.15, "busy": True})

    def test_own_time_above_the_counted_busy_time_is_no_load(self):
        # Clock ticks are coarse: our own seconds may exceed the ticks counted.
        load = hostload.other_load(snap(0, 0, 0, 0.0, 0.0), snap(990, 0, 2000, 10.0, 10.0))
        self.assertEqual(load["other"], 0.0)
        self.assertFalse(load["busy"])

    def test_the_capacity_is_the_ticks_counted(self):
        # /proc/stat counting one CPU (a container) while the machine has two: 10 s of
        # capacity, 5 s of it others'.
        load = hostload.other_load(snap(0, 0, 0, 0.0, 0.0), snap(600, 0, 1000, 1.0, 10.0))
        self.assertEqual(load["other"], 0.5)
        # Ticks that did not move: the wall clock times the cores.
        load = hostload.other_load(snap(5, 0, 7, 0.0, 0.0), snap(5, 0, 7, 0.0, 10.0))
        self.assertEqual(load, {"other": 0.0, "steal": 0.0, "busy": False})

    def test_without_proc_stat_the_load_is_unknown(self):
        none = {"stat": None, "own_s": 0.0, "wall_s": 0.0, "tick_hz": 100, "cores": 2}
        self.assertIsNone(hostload.other_load(none, snap(1, 0, 2, 0.0, 1.0)))
        self.assertIn("unknown", hostload.describe(None))

    def test_the_header_line_names_a_busy_host(self):
        quiet = hostload.describe({"other": 0.02, "steal": 0.0, "busy": False})
        busy = hostload.describe({"other": 0.31, "steal": 0.0, "busy": True})
        self.assertIn("2.0 %", quiet)
        self.assertNotIn("BUSY", quiet)
        self.assertIn("31.0 %", busy)
        self.assertIn("BUSY HOST", busy)

    def test_a_snapshot_counts_our_own_cpu_time(self):
        def own():
            t = os.times()
            return t.user + t.system + t.children_user + t.children_system

        # Spin for 60 ms of CPU and ask the snapshot to see at least 50:
        # the margin keeps float rounding of the two sums (0.0499999...)
        # from failing a test that measured exactly what it should.
        before = hostload.snapshot()
        x = 0
        while own() < before["own_s"] + 0.06:
            x += 1
        after = hostload.snapshot()
        self.assertGreaterEqual(after["own_s"] - before["own_s"], 0.05)
        if sys.platform.startswith("linux"):
            self.assertIsNotNone(after["stat"])
            self.assertIsNotNone(hostload.other_load(before, after))


if __name__ == "__main__":
    unittest.main()
