"""How busy the host was, apart from the benchmark itself, over a run.

On a shared machine a frame's time moves with the other processes' load (round fifteen:
the same build's 1024x1024 trilinear frame took 5.7 to 8.5 ms within minutes). compare.py
takes a snapshot of /proc/stat's CPU time and of its own and its children's CPU time
before and after the run; the difference is what the rest of the host used. The table's
header reports it, and a run whose other processes kept more than BUSY of the cores busy
(or whose hypervisor stole more than BUSY of their time) is flagged: its ratios are less
reliable, because the two sides of a ratio need not have seen the same load. It counts
every CPU of the machine, also those outside the run's affinity mask.
"""

import os
import time

# The share of the cores' time, used by other processes or stolen, above which a run is
# flagged as taken on a busy host.
BUSY = 0.10


def parse_proc_stat(text):
    """The aggregate `cpu` line of /proc/stat: (busy, steal, total) in clock ticks.

    busy is user + nice + system + irq + softirq (guest time is inside user); idle and
    iowait are not busy; steal is time the hypervisor gave to other machines.
    """
    for line in text.splitlines():
        fields = line.split()
        if fields and fields[0] == "cpu":
            v = [int(x) for x in fields[1:9]] + [0] * max(0, 9 - len(fields))
            user, nice, system, idle, iowait, irq, softirq, steal = v[:8]
            busy = user + nice + system + irq + softirq
            return busy, steal, busy + idle + iowait + steal
    raise ValueError("no aggregate 'cpu' line in /proc/stat")


def snapshot():
    """Now: /proc/stat's totals (None where it cannot be read), this process's and its
    waited-for children's CPU seconds, and the wall clock."""
    try:
        with open("/proc/stat") as f:
            stat = parse_proc_stat(f.read())
    except (OSError, ValueError):
        stat = None
    t = os.times()
    own = t.user + t.system + t.children_user + t.children_system
    return {"stat": stat, "own_s": own, "wall_s": time.monotonic(),
            "tick_hz": os.sysconf("SC_CLK_TCK"), "cores": os.cpu_count() or 1}


def other_load(before, after):
    """What the rest of the host used between two snapshots: {"other": the share of all
    cores' time that other processes kept busy, "steal": the share stolen, "busy": whether
    either is above BUSY}; None when /proc/stat could not be read."""
    if before["stat"] is None or after["stat"] is None:
        return None
    hz = before["tick_hz"]
    busy = (after["stat"][0] - before["stat"][0]) / hz
    steal = (after["stat"][1] - before["stat"][1]) / hz
    total = (after["stat"][2] - before["stat"][2]) / hz
    wall = after["wall_s"] - before["wall_s"]
    own = after["own_s"] - before["own_s"]
    # The CPUs /proc/stat counts (in a container it may count fewer than os.cpu_count());
    # the wall clock times the cores only if its ticks did not move.
    capacity = total if total > 0 else max(wall * before["cores"], 1e-9)
    other = max(0.0, busy - own) / capacity
    stolen = max(0.0, steal) / capacity
    return {"other": round(other, 4), "steal": round(stolen, 4),
            "busy": other > BUSY or stolen > BUSY}


def describe(load):
    """One line for the table's header."""
    if load is None:
        return "host load: unknown (no /proc/stat)"
    line = (f"host load: other processes kept {100 * load['other']:.1f} % of the cores busy "
            f"during the run, {100 * load['steal']:.1f} % stolen")
    if load["busy"]:
        line += (f"; BUSY HOST (above {100 * BUSY:.0f} %): the ratios are less reliable, "
                 "rerun when it is quieter")
    return line
