"""Where the points of a sweep run: in this process, on a warm local process pool, or on a
dask.distributed cluster (:func:`flexwing.sweep.run_sweep` picks one).

Workers load the package and the compiled kernels once: :func:`warm` runs a tiny point of the
sweep's kind (:func:`warm_config`); the local :class:`WarmPool` warms the driver and forks its
workers from it before it starts any thread (:func:`start_method`), and on dask,
:class:`WarmWorkers`, a worker plugin (:func:`register_warm_plugin`), warms each worker once.
Every executor runs :func:`flexwing.sweep.run_point`, imported where it is used (it pickles by
that path; :mod:`flexwing.sweep` imports this module and re-exports its public names).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from typing import Iterator

from .config import ConfigError

#: Warm-ups run in this process (:func:`warm`) and the process they ran in: a forked worker
#: inherits its parent's numbers, which are not its own.
_WARM = {"pid": 0, "count": 0, "seconds": 0.0}


def warm_config(config: dict) -> dict:
    """A tiny run of the same kind as ``config`` (integrator, formulation, elastic model,
    damping, flapping program): it loads the compiled kernels a point of it needs."""
    data = json.loads(json.dumps(config))  # a deep copy of plain data
    sim = data.setdefault("simulation", {})
    sim["t_end"] = 2.0 * float(sim.get("output_interval", 1e-3))
    sim.pop("max_steps", None)
    return data


def warm(config: dict) -> float:
    """Load the package and the compiled kernels of a point of ``config`` in this process, by
    running :func:`warm_config` of it once; returns the seconds it took. Safe to call again
    (the second call is cheap). A warm-up that fails is ignored (the points report their own
    errors)."""
    from .sweep import run_point

    start = time.perf_counter()
    try:
        run_point(warm_config(config))
    except Exception:  # noqa: BLE001 - best effort: the points say what is wrong
        pass
    seconds = time.perf_counter() - start
    if _WARM["pid"] != os.getpid():
        _WARM.update(pid=os.getpid(), count=0, seconds=0.0)
    _WARM["count"] += 1
    _WARM["seconds"] += seconds
    return seconds


def warmups() -> int:
    """How many times :func:`warm` ran in this process."""
    return _WARM["count"] if _WARM["pid"] == os.getpid() else 0


def _serial(tasks, steady: dict | None) -> Iterator[tuple[tuple, dict | BaseException]]:
    from .sweep import run_point

    for index, config in tasks:
        yield index, run_point(config, steady)


def _init_worker(config: dict | None) -> None:
    """Pool initializer: Ctrl-C is the driver's to handle (it terminates the workers), SIGTERM
    ends the worker quietly (a forked worker inherits the CLI's handler), then :func:`warm`."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if config is not None:
        warm(config)


def start_method() -> str:
    """How the local pool starts its workers: ``fork`` on Linux from a process with one
    thread (the workers inherit the imported package: nothing to import again), else
    ``forkserver`` (POSIX, the package preloaded in the server), else ``spawn``."""
    import multiprocessing
    import sys
    import threading

    methods = multiprocessing.get_all_start_methods()
    if sys.platform.startswith("linux") and "fork" in methods and threading.active_count() == 1:
        return "fork"
    return "forkserver" if "forkserver" in methods else "spawn"


class WarmPool:
    """A local process pool whose workers are started at once and warmed (:func:`warm`) in
    their initializer, once each, while the driver opens the store (forked workers inherit
    the driver's own warm-up, so theirs is cheap).

    Start it before anything starts threads in the driver (zarr does, on its first use): a
    worker is forked only from a process with one thread (:func:`start_method`).
    """

    def __init__(self, workers: int, config: dict | None):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        self.method = start_method()
        ctx = multiprocessing.get_context(self.method)
        if self.method == "fork" and config is not None:
            # what a point needs (imports, kernels, xarray's first Dataset, which imports dask),
            # loaded once, here, for every worker: the same wall time as each worker loading
            # it at once on its own core, and that much less CPU time
            warm(config)
        if self.method == "forkserver":
            ctx.set_forkserver_preload(["flexwing.sweep", "flexwing.simulation"])
        self.workers = workers
        self.executor = ProcessPoolExecutor(max_workers=workers, initializer=_init_worker,
                                            initargs=(config,), mp_context=ctx)
        # a first task starts every worker now (all of them at once under fork)
        self.executor.submit(os.getpid)

    def run(self, tasks, steady: dict | None = None
            ) -> Iterator[tuple[tuple, dict | BaseException]]:
        """Run ``tasks`` (index, config) by :func:`run_point`, yielding (index, result or
        exception) as they finish; the pool is shut down at the end (terminated if the loop
        is left early)."""
        from concurrent.futures import as_completed

        from .sweep import run_point

        finished = False
        try:
            futures = {self.executor.submit(run_point, config, steady): index
                       for index, config in tasks}
            for fut in as_completed(futures):
                exc = fut.exception()
                yield futures[fut], (exc if exc is not None else fut.result())
            finished = True
        finally:
            self.close(wait=finished)

    def close(self, wait: bool = False) -> None:
        """Shut the pool down; without ``wait`` the running points are lost (they stay
        pending) and the workers are terminated."""
        ex, self.executor = self.executor, None
        if ex is None:
            return
        if wait:
            ex.shutdown(wait=True)
            return
        procs = list((getattr(ex, "_processes", None) or {}).values())
        ex.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            proc.terminate()


def connect(address: str, timeout: float = 10.0):
    """A dask.distributed Client on the scheduler at ``address`` (a clear error otherwise)."""
    try:
        from distributed import Client
    except ModuleNotFoundError:  # pragma: no cover
        raise ConfigError("--scheduler needs dask.distributed: pip install 'flexwing[sweep]'") \
            from None
    try:
        return Client(address, timeout=f"{timeout}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ConfigError(f"--scheduler {address}: cannot connect to a dask scheduler there "
                          f"({type(exc).__name__}: {exc}); start one with `dask scheduler` "
                          "and workers with `dask worker ADDRESS`") from None


def _warm_plugin_class():
    """The dask worker plugin :class:`WarmWorkers` (built on first use, so that importing this
    module does not import distributed; found by pickle through the module's ``__getattr__``)."""
    cls = globals().get("_WarmWorkers")
    if cls is not None:
        return cls
    from distributed import WorkerPlugin

    class WarmWorkers(WorkerPlugin):
        """Warms each dask worker once (:func:`warm`) when it is registered or when the
        worker joins later; registered once per kind of point (``idempotent``)."""

        idempotent = True

        def __init__(self, config: dict):
            self.config = config

        async def setup(self, worker) -> None:
            import asyncio

            await asyncio.to_thread(warm, self.config)  # the worker stays responsive

    # pickled (by reference) as flexwing.sweep.WarmWorkers, its documented path, as before the
    # executors moved here: both modules' __getattr__ give this class
    WarmWorkers.__module__ = "flexwing.sweep"
    WarmWorkers.__qualname__ = "WarmWorkers"
    globals()["_WarmWorkers"] = WarmWorkers
    return WarmWorkers


def __getattr__(name: str):
    if name == "WarmWorkers":
        return _warm_plugin_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def register_warm_plugin(client, config: dict) -> str:
    """Register :class:`WarmWorkers` for points like ``config`` on the cluster of ``client``
    (its workers, and those that join later, warm up once); returns the plugin's name."""
    sim = config.get("simulation", {})
    kind = {"integrator": sim.get("integrator"), "formulation": sim.get("formulation"),
            "elastic": sim.get("elastic"), "damping": config.get("damping", {}).get("model"),
            "strategy": config.get("flapping", {}).get("strategy")}  # what the kernels differ by
    digest = hashlib.sha256(json.dumps(kind, sort_keys=True).encode()).hexdigest()
    name = f"flexwing-warm-{digest[:12]}"
    client.register_plugin(_warm_plugin_class()(config), name=name)
    return name


def _dask(tasks, client, sweep_id: str, steady: dict | None
          ) -> Iterator[tuple[tuple, dict | BaseException]]:
    from distributed import as_completed

    from .sweep import run_point

    futures = {}
    try:
        if tasks:
            register_warm_plugin(client, tasks[0][1])
        for index, config in tasks:
            key = f"flexwing-point-{sweep_id}-" + "-".join(map(str, index))
            futures[client.submit(run_point, config, steady, key=key, pure=False)] = index
        for fut in as_completed(list(futures), loop=client.loop):
            if fut.status == "finished":
                yield futures[fut], fut.result()
            else:
                try:
                    exc = fut.exception()
                except Exception as e:  # noqa: BLE001 - cancelled etc.
                    exc = e
                yield futures[fut], exc if isinstance(exc, BaseException) else \
                    RuntimeError(f"task {fut.status}")
    finally:
        for fut in futures:
            fut.release()
