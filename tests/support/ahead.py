"""Robots derived ahead of the tests that need them, in one background process.

The suite runs in one process, and deriving the session's robots (conftest's generated_robots)
is a large part of its time; CI has two cores.  So the robots the collected tests are
parametrised with are derived in a second process, from the last the tests use to the first,
while the tests run; a test asking for a robot the background has not started derives it
itself.  The background writes the same files into the same folder and hands back the same
Generated (pickled), so nothing a test sees changes."""
from __future__ import annotations

import multiprocessing
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path

from support.harness import Generated, generate_file


def robots_in_order(items, known: list[Path]) -> list[Path]:
    """The known robot files the items using generated_robots are parametrised with, in the
    order of their first use."""
    order = {}
    for item in items:
        if "generated_robots" not in getattr(item, "fixturenames", ()):
            continue
        callspec = getattr(item, "callspec", None)
        for value in (callspec.params.values() if callspec else ()):
            if isinstance(value, Path) and value in known:
                order.setdefault(value, None)
    return list(order)


class Ahead:
    """path -> Generated: derived in the background if planned and started, else here."""

    def __init__(self, planned: list[Path], new_folder):
        self.new_folder, self.folders = new_folder, {}
        self.futures: dict[Path, Future] = {}
        self.pool = None
        if len(planned) > 1:    # the first one is derived here, while the background starts on the next
            # spawn: a fresh interpreter, nothing inherited from the test process's state
            self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
            # from the last-needed back: the tests take the first ones themselves meanwhile
            self.futures = {path: self.pool.submit(generate_file, path, self.folder(path))
                            for path in reversed(planned[1:])}

    def folder(self, path: Path) -> Path:
        if path not in self.folders:
            self.folders[path] = self.new_folder(path)
        return self.folders[path]

    def get(self, path: Path) -> Generated:
        future = self.futures.pop(path, None)
        if future is not None and not future.cancel():     # running or done in the background
            return future.result()
        return generate_file(path, self.folder(path))

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
