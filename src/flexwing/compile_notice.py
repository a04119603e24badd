"""One line on stderr when numba compiles for more than a moment.

A first run compiles the kernels it uses (tens of seconds on a small machine) and caches them
(:mod:`flexwing._numba_cache`); without a word, that looks like a hang. :func:`install`, called
by the command line, registers a listener of numba's ``numba:compile`` events: when the
compilations of a process (each of a kernel called from Python, with the kernels it calls)
have taken :data:`DELAY` seconds, it says so once, with the reason: an empty cache (the first
run of this version of flexwing's kernels on this machine) or a combination of physics and
integrator not compiled before. Cache loads raise no event and say nothing.
"""

from __future__ import annotations

import sys
import threading
import time

from . import _numba_cache

#: Seconds a compilation runs before the notice is printed.
DELAY = 2.0


class CompileNotice:
    """The listener (numba's ``event.Listener`` protocol): a timer started by each outermost
    compilation for what is left of the delay, cancelled at its end."""

    def __init__(self, stream=None, delay: float = DELAY):
        self.stream = stream
        self.delay = float(delay)
        self.depth = 0
        self.said = False
        self.kernel = ""
        self.spent = 0.0  # seconds of compilation so far
        self._began = 0.0
        self._timer: threading.Timer | None = None
        self._lock = threading.Lock()

    def on_start(self, ev) -> None:
        self.depth += 1
        if self.depth > 1 or self.said:
            return
        func = getattr(ev.data.get("dispatcher"), "py_func", None)
        self.kernel = f"{func.__module__}.{func.__qualname__}" if func is not None else "?"
        self._began = time.perf_counter()
        self._timer = threading.Timer(max(0.0, self.delay - self.spent), self.say)
        self._timer.daemon = True
        self._timer.start()

    def on_end(self, ev) -> None:
        self.depth -= 1
        if self.depth == 0 and self._timer is not None:
            self._timer.cancel()
            self._timer = None
            self.spent += time.perf_counter() - self._began
            if self.spent >= self.delay:  # the timer's thread had no turn: say it now
                self.say()

    def message(self) -> str:
        if _numba_cache.CREATED:
            why = "the first run of this version of flexwing on this machine"
        else:
            why = "a combination of physics and integrator not run before on this machine"
        where = f" in {_numba_cache.CACHE_DIR}" if _numba_cache.CACHE_DIR else ""
        return (f"flexwing: compiling the numerical kernels ({self.kernel}): {why}; "
                f"this takes up to a minute once, later runs load them from the cache{where}")

    def say(self) -> None:
        with self._lock:
            if self.said:
                return
            self.said = True
        stream = self.stream if self.stream is not None else sys.stderr
        try:
            print(self.message(), file=stream, flush=True)
        except (OSError, ValueError):  # a closed stderr: nothing to tell
            pass


_INSTALLED: CompileNotice | None = None


def install(stream=None, delay: float = DELAY) -> CompileNotice:
    """Register the notice for this process (once; later calls return the first)."""
    global _INSTALLED
    if _INSTALLED is None:
        from numba.core import event  # here: the notice itself is no kernel module

        _INSTALLED = type("_Listener", (CompileNotice, event.Listener), {})(stream, delay)
        event.register("numba:compile", _INSTALLED)
    return _INSTALLED
