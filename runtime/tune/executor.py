"""One executor interface for the evaluations: `map(fn, items) -> list` in the items' order.
A local process pool by default (or in-process with one worker); Dask's distributed scheduler
with an address (`distributed` is an optional extra: pip install 'talon-robotics[cluster]')."""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing


class ExecutorError(RuntimeError):
    """The executor cannot start (one line: what and why)."""


class Serial:
    name = "in-process"

    def map(self, fn, items) -> list:
        return [fn(item) for item in items]

    def close(self) -> None:
        pass


class Pool:
    """A process pool of `workers` processes (fork where available: the workers inherit the
    compiled closed loops' cache folder and the environment)."""

    def __init__(self, workers: int):
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self.name = f"process pool ({workers} workers)"
        self._pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=context)

    def map(self, fn, items) -> list:
        return list(self._pool.map(fn, items))

    def close(self) -> None:
        self._pool.shutdown(cancel_futures=True)


class Dask:
    """Dask's distributed scheduler at `address` (tcp://host:port, or a Client/LocalCluster's)."""

    def __init__(self, address: str):
        try:
            from distributed import Client
        except ImportError:
            raise ExecutorError("--scheduler needs the `distributed` package: pip install "
                                "'talon-robotics[cluster]'") from None
        try:
            self._client = Client(address, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise ExecutorError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        self.name = f"Dask scheduler {address}"

    def map(self, fn, items) -> list:
        items = list(items)
        futures = self._client.map(fn, items, pure=False)
        return self._client.gather(futures)

    def close(self) -> None:
        self._client.close()


def executor(workers: int = 1, scheduler: str | None = None):
    if scheduler:
        return Dask(scheduler)
    return Serial() if workers <= 1 else Pool(workers)
