"""Issue 22, item 8: every size a configuration sets has an upper bound
(:mod:`flexwing.limits`), checked when it is validated, before anything is allocated, with a
message naming the key, the value and the range; a MemoryError anywhere in a command is exit
2 naming the likely key."""

from __future__ import annotations

import math


import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import flexwing as fw
from flexwing.cli import main
from flexwing.config import ConfigError, load_config
from flexwing.forces.aero import AeroModel
from flexwing.limits import (MAX_ELEMENTS, MAX_POINTS, MAX_STRIPS, MEMORY_BUDGET, max_samples,
                             points_problem, sample_bytes)
from flexwing.sweep import Sweep

QUICK = settings(deadline=None, max_examples=20, derandomize=True, database=None)
AIR = ["aero.model=strip", "aero.forward_speed=8"]


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def assert_exit_2(result, *names):
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    for name in names:
        assert name in result.output, (name, result.output)


@QUICK
@given(st.integers(MAX_ELEMENTS + 1, 10**15))
def test_elements_above_the_bound_are_refused(n):
    with pytest.raises(ConfigError) as err:
        load_config("model-1", [f"mesh.elements={n}"])
    assert f"mesh.elements = {n}" in str(err.value)
    assert f"from 1 to {MAX_ELEMENTS}" in str(err.value)


@QUICK
@given(st.integers(1, MAX_ELEMENTS))
def test_elements_within_the_bound_are_accepted(n):
    assert load_config("model-1", [f"mesh.elements={n}"]).mesh.elements == n


@QUICK
@given(st.integers(MAX_STRIPS + 1, 10**15))
def test_strips_above_the_bound_are_refused(n):
    with pytest.raises(ConfigError) as err:
        load_config("model-1", [*AIR, f"aero.strips={n}"])
    assert f"aero.strips = {n}" in str(err.value) and f"from 2 to {MAX_STRIPS}" in str(err.value)
    with pytest.raises(ValueError, match="aero.strips"):
        AeroModel(model="strip", strips=n)


def test_the_fuzzed_cases_on_the_command_line():
    assert_exit_2(invoke("run", "model-1", "--set", "aero.model=strip", "--set",
                         "aero.strips=10000000000"), "aero.strips = 10000000000", "2 to 1000")
    for command in ("run", "modes", "statics"):
        assert_exit_2(invoke(command, "model-1", "--set", "mesh.elements=2000"),
                      "mesh.elements = 2000", f"1 to {MAX_ELEMENTS}", "15 s at 200")
    with pytest.raises(ValueError, match="elements = 2000"):
        fw.WingModel(elements=2000)


@QUICK
@given(st.integers(1, MAX_ELEMENTS), st.sampled_from([0, 20, MAX_STRIPS]),
       st.floats(1.0001, 100.0))
def test_samples_beyond_the_memory_are_refused(elements, strips, excess):
    interval = 1e-3
    most = max_samples(elements, strips)
    t_end = (most * excess) * interval
    air = [*AIR, f"aero.strips={strips}"] if strips else []
    sets = [f"mesh.elements={elements}", f"simulation.t_end={t_end!r}",
            f"simulation.output_interval={interval}", *air]
    with pytest.raises(ConfigError) as err:
        load_config("model-1", sets)
    assert "simulation.t_end / simulation.output_interval" in str(err.value)
    assert f"at most {most:,} samples" in str(err.value)
    fits = [*sets[:1], f"simulation.t_end={(most - 2) * interval!r}", *sets[2:]]
    load_config("model-1", fits)
    assert most * sample_bytes(elements, strips) <= MEMORY_BUDGET


def test_a_default_end_is_checked_before_the_run(tmp_path):
    """ramp + 5 cycles at f_F = 1e-6 f1: about 1e6 s, 1e9 samples; known after the modes."""
    path = tmp_path / "slow.toml"
    path.write_text('name = "slow"\n[flapping]\nstrategy = "SHF"\nfrequency_ratio = 1e-6\n')
    assert load_config(path).simulation.t_end is None
    result = invoke("run", path)
    assert_exit_2(result, "simulation.t_end / simulation.output_interval", "samples")
    assert "t = " not in result.output  # no progress: it never ran


def test_a_memory_error_names_the_likely_key(monkeypatch):
    """An allocation that fails in the strip model: aero.strips; elsewhere in the wing:
    mesh.elements."""
    import flexwing.forces.aero as aero
    import flexwing.modal as modal

    def failing(module: str):
        code = "def f(*args, **kwargs):\n    raise MemoryError('Unable to allocate 74.5 GiB')\n"
        scope = {"__name__": module}
        exec(code, scope)
        return scope["f"]

    with monkeypatch.context() as m:
        m.setattr(aero.AeroModel, "strip_layout", failing("flexwing.forces.aero"))
        result = invoke("run", "model-1", "--set", "aero.model=strip", "--t-end", "0.01")
    assert_exit_2(result, "out of memory (Unable to allocate 74.5 GiB)", "likely key is aero.strips")
    with monkeypatch.context() as m:
        m.setattr(modal, "modal_analysis", failing("flexwing.modal"))
        result = invoke("modes", "model-1")
    assert_exit_2(result, "likely key is mesh.elements")


@QUICK
@given(st.lists(st.integers(2, 100_000), min_size=2, max_size=3).filter(
    lambda counts: math.prod(counts) > MAX_POINTS))
def test_a_sweep_of_too_many_points_is_refused_before_it_validates_them(counts):
    keys = ["flapping.frequency_ratio", "flapping.amplitude_deg", "flapping.ramp_end"]
    varies = [f"{k}=0.1:0.9:{n}" for k, n in zip(keys, counts)]
    with pytest.raises(ConfigError) as err:
        Sweep("model-1", varies)
    grid = " x ".join(map(str, counts))
    assert f"--vary: {math.prod(counts):,} points ({grid})" in str(err.value)
    assert f"{MAX_POINTS:,} allowed" in str(err.value)


def test_a_sweep_at_the_bound_of_points_is_accepted():
    assert points_problem([100, 1000]) is None and points_problem([100, 1001])
