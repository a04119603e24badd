"""The command line's notice of a long compilation (flexwing.compile_notice)."""

import io

import numpy as np
from numba import njit
from numba.core import event

from flexwing import _numba_cache
from flexwing.compile_notice import CompileNotice


def _fresh_kernel():
    @njit  # not cached: each call of this helper compiles anew
    def kernel(x):
        s = 0.0
        for i in range(x.shape[0]):
            s += np.sin(x[i]) ** 2
        return s

    return kernel


class _Listener(CompileNotice, event.Listener):
    pass


def test_a_compilation_longer_than_the_delay_is_announced_once_with_its_reason():
    out = io.StringIO()
    notice = _Listener(out, delay=0.0)
    with event.install_listener("numba:compile", notice):
        _fresh_kernel()(np.ones(3))
        _fresh_kernel()(np.ones(3))  # a second compilation says nothing more
    lines = out.getvalue().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("flexwing: compiling the numerical kernels (")
    assert "kernel" in lines[0] and "cache" in lines[0]
    reason = "first run of this version" if _numba_cache.CREATED else "combination"
    assert reason in lines[0]


def test_short_compilations_say_nothing_and_count_towards_the_delay():
    out = io.StringIO()
    notice = _Listener(out, delay=60.0)
    with event.install_listener("numba:compile", notice):
        _fresh_kernel()(np.ones(3))
    assert out.getvalue() == ""
    assert notice.spent > 0.0 and notice.depth == 0 and notice._timer is None
