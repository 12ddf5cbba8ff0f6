"""What other processes do to the shared machine while bench/peer times a command.

The same measure as bench_render's LoadProbe (bench/render.cpp): the machine's busy CPU time
(/proc/stat) minus this process's and its finished children's, over the wall time, in cores. A
run with others ≳ 0.3 core was disturbed. wait_for_quiet waits, up to a bound, for others to use
under 0.1 core over half a second, before each timed command. Linux only; no threads.
"""

from __future__ import annotations

import os
import resource
import time


def machine_busy_seconds() -> float:
    """Busy CPU seconds of the whole machine so far: user nice system irq softirq steal."""
    with open("/proc/stat") as f:
        fields = f.readline().split()
    user, nice, system, _idle, _iowait, irq, softirq, steal = (int(x) for x in fields[1:9])
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def own_cpu_seconds() -> float:
    """This process and its children that have been waited for."""
    total = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        u = resource.getrusage(who)
        total += u.ru_utime + u.ru_stime
    return total


class LoadProbe:
    """Started before a stretch of work; others() is the cores other processes used since."""

    def __init__(self):
        self.busy0 = machine_busy_seconds()
        self.cpu0 = own_cpu_seconds()
        self.t0 = time.monotonic()

    def own_cpu(self) -> float:
        return own_cpu_seconds() - self.cpu0

    def others(self) -> float:
        wall = time.monotonic() - self.t0
        if wall <= 0:
            return 0.0
        return max(0.0, (machine_busy_seconds() - self.busy0 - self.own_cpu()) / wall)


def wait_for_quiet(max_seconds: float) -> float:
    """Waits up to max_seconds for others to use under 0.1 core; returns their last load."""
    start = time.monotonic()
    while True:
        probe = LoadProbe()
        time.sleep(0.5)
        load = probe.others()
        if load < 0.1 or time.monotonic() - start >= max_seconds:
            return load
