"""A one-line progress bar on stderr (a terminal only): evaluations, best cost, time left."""
from __future__ import annotations

import sys
import time


class Bar:
    WIDTH = 24

    def __init__(self, label: str, enabled: bool = True, stream=sys.stderr):
        self.label, self.stream, self.start = label, stream, time.perf_counter()
        self.enabled = enabled and stream.isatty()
        self.total_done = 0

    def update(self, search) -> None:
        if not self.enabled:
            return
        done, total = search.evaluations, search.budget
        filled = int(self.WIDTH * done / max(total, 1))
        rate = done / max(time.perf_counter() - self.start, 1e-9)
        left = (total - done) / rate if rate > 0 else 0.0
        self.stream.write(f"\r{self.label:>12} w={search.weight:.0e} [{'#' * filled}{'.' * (self.WIDTH - filled)}] "
                          f"{done}/{total} best {search.best_cost:.4g}  {rate:.1f} eval/s  ~{left:.0f} s left ")
        self.stream.flush()

    def close(self, search) -> None:
        line = (f"{self.label}: {search.evaluations} evaluations, best cost {search.best_cost:.4g}, "
                f"{time.perf_counter() - self.start:.0f} s")
        if self.enabled:
            self.stream.write("\r" + " " * 100 + "\r")
        print(line, file=self.stream)
