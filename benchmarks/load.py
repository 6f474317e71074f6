"""How busy the machine was while the benchmarks ran.

A benchmark's absolute figure is only quotable when nothing else competed for the cores.
The 1-minute load average cannot tell that by itself: the bench's own single-threaded
process holds it near 1, and the sections that run a busy process beside the measured one
(``threads``) or two workers (``commands``) raise it further. :class:`LoadMonitor` samples,
every ``period_s`` in a background thread, both the load average and the CPU time used by
every process *outside* the bench's own process tree (read from ``/proc``), so that the
gate asks the question that matters: how many cores did other work take.
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path

#: Other processes' share of the cores above which the machine counts as busy.
BUSY_PER_CORE = 0.5


def _proc_times() -> dict[int, tuple[int, int]]:
    """``pid -> (parent pid, utime + stime in clock ticks)`` of every readable process."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            text = (entry / "stat").read_text()
        except OSError:  # the process ended between the listing and the read
            continue
        # the command name (field 2) may hold spaces and parentheses: split after its ")"
        fields = text[text.rfind(")") + 2 :].split()
        out[int(entry.name)] = (int(fields[1]), int(fields[11]) + int(fields[12]))
    return out


def _descendants(root: int, procs: dict[int, tuple[int, int]]) -> set[int]:
    children: dict[int, list[int]] = {}
    for pid, (ppid, _) in procs.items():
        children.setdefault(ppid, []).append(pid)
    seen, todo = set(), [root]
    while todo:
        pid = todo.pop()
        if pid not in seen:
            seen.add(pid)
            todo.extend(children.get(pid, ()))
    return seen


@dataclass(frozen=True)
class LoadSample:
    """One sample: seconds since the start, the section running, the 1-min load average
    and the cores used by processes outside the bench since the previous sample."""

    t_s: float
    section: str
    load_1min: float
    other_cores: float


class LoadMonitor:
    """Samples the machine's load in a daemon thread between :meth:`start` and :meth:`stop`.

    State: the samples so far, the section being run, the previous CPU-time reading.
    """

    def __init__(self, period_s: float = 2.0) -> None:
        self.period_s = period_s
        self.samples: list[LoadSample] = []
        self.section = ""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._tick = os.sysconf("SC_CLK_TCK")
        self._t0 = time.monotonic()
        self._last: tuple[float, dict[int, int]] | None = None

    def _other_ticks(self) -> dict[int, int]:
        procs = _proc_times()
        ours = _descendants(os.getpid(), procs)
        return {pid: ticks for pid, (_, ticks) in procs.items() if pid not in ours}

    def sample(self) -> LoadSample | None:
        """Takes one sample now (None for the first: it only sets the starting point)."""
        now, ticks = time.monotonic(), self._other_ticks()
        last, self._last = self._last, (now, ticks)
        if last is None:
            return None
        t_prev, prev = last
        # a process born since the last sample used all of its ticks inside the interval
        used = sum(t - prev.get(pid, 0) for pid, t in ticks.items() if t >= prev.get(pid, 0))
        s = LoadSample(
            now - self._t0,
            self.section,
            os.getloadavg()[0],
            used / self._tick / max(now - t_prev, 1e-9),
        )
        self.samples.append(s)
        return s

    def _loop(self) -> None:
        while not self._stop.wait(self.period_s):
            self.sample()

    def start(self) -> LoadMonitor:
        self.sample()
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()
        self.sample()

    def of(self, section: str) -> list[LoadSample]:
        return [s for s in self.samples if s.section == section]

    def summary(self, section: str) -> str:
        """``load 0.9–1.4, others ≤ 0.03 cores`` over the section's samples."""
        got = self.of(section)
        if not got:
            return "not sampled"
        loads = [s.load_1min for s in got]
        return (
            f"load {min(loads):.1f}–{max(loads):.1f}, others ≤ "
            f"{max(s.other_cores for s in got):.2f} cores"
        )

    def busy(self, cores: int, per_core: float = BUSY_PER_CORE) -> list[LoadSample]:
        """The samples where other processes took more than ``per_core`` of each core."""
        return [s for s in self.samples if s.other_cores > per_core * cores]
