"""The configuration and the ``flexwing`` command line, through subprocesses.

Every user mistake must exit with code 2 and one message (``flexwing: error: ...``) that names
the field, without a traceback; a divergence exits with code 1 and writes no output file.

The many bad-input cases run in *one* subprocess (a driver that calls the click entry point
with each argument list and reports exit code, stdout and stderr; anything but SystemExit
escaping the entry point is reported as a traceback), to keep the start-up cost of one
interpreter per case off the test budget; a few of them also run as separate processes.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path

import numpy as np
import pytest

import flexwing
from flexwing import ConfigError, load_config, preset_names

PRESETS = sorted(
    [f"model-{m}" for m in "0123R"] + [f"model-{m}-printed" for m in "0123R"]
)
RUN_KEYS = {
    "model", "f1_hz", "flapping_frequency_hz", "tip_y_max", "rigid_tip_y_max",
    "max_constraint_residual", "energy_final", "energy_dissipated", "steps", "wall_seconds",
    "warnings",  # a list, empty when the run has nothing to say (flexwing.checks)
}
# variables documented in flexwing.results (module docstring and build_dataset)
RESULT_VARIABLES = {
    "x", "y", "vx", "vy", "rigid_x", "rigid_y", "rigid_vx", "rigid_vy", "theta", "theta_dot",
    "kinetic_energy", "axial_strain_energy", "bending_strain_energy", "strain_energy", "energy",
    "joint_force_x", "joint_force_y", "joint_moment", "joint_torque", "joint_power",
    "actuator_work", "joint_reaction", "constraint_residual", "e", "e_dot",
}


def command() -> list[str]:
    script = Path(sys.executable).with_name("flexwing")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "from flexwing.cli import main; main()"]


def cli(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run(command() + [str(a) for a in args], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


def assert_user_error(rc, out, err, *names):
    assert rc == 2, (rc, out, err)
    assert "Traceback" not in err and "Traceback" not in out, err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("flexwing: error:"), err
    for name in names:
        assert name in lines[0], (name, lines[0])


# --- the configuration API --------------------------------------------------------------


def test_presets_load_and_carry_the_right_stiffness():
    assert preset_names() == PRESETS
    for name in PRESETS:
        cfg = load_config(name)
        wing = cfg.wing_model()
        assert wing.inertia == (5.12e-10 if name.endswith("printed") else 8.0e-10), name
        # Table 1
        assert (wing.inner_length, wing.outer_length, wing.area) == (0.55, 1.25, 9.6e-5)
        assert (wing.youngs_modulus, wing.density) == (71.7e9, 2810.0)
        # the written TOML reads back as the same configuration
        assert load_config(tomllib.loads(cfg.to_toml())) == cfg


def test_table2_in_the_presets():
    # (strategy, a_F deg, f_F / f_1, n_e, ramp a, b) of Table 2
    table2 = {
        "model-0": ("HF", 25.0, 0.2, 5), "model-1": ("SHF", 25.0, 0.2, 5),
        "model-2": ("SHF", 25.0, 0.6, 5), "model-R": ("RF", 5.0, 1.0, 5),
        "model-3": ("SHF", 15.0, 1.8, 12),
    }
    ramps = {"model-1": (0.0, 1.0), "model-2": (0.0, 2.0), "model-3": (0.0, 3.0), "model-R": (0.0, 1.0)}
    for name, (strategy, amp, ratio, n_e) in table2.items():
        for variant in (name, name + "-printed"):
            f = load_config(variant).flapping
            assert (f.strategy, f.amplitude_deg, f.frequency_ratio) == (strategy, amp, ratio)
            assert load_config(variant).mesh.elements == n_e
            if name in ramps:
                assert (f.ramp_start, f.ramp_end) == ramps[name]
    r = load_config("model-R").flapping
    assert (r.stop_start, r.stop_end) == (0.4, 1.4)


@pytest.mark.parametrize(
    "override,field",
    [("mesh.elements=0", "mesh.elements"), ("wing.outer_length=-1", "wing.outer_length"),
     ("material.density=nan", "material.density"), ("flapping.ramp_end=-1", "ramp_end"),
     ("simulation.t_end=0", "simulation.t_end"), ("simulation.integrator=euler", "euler")],
)
def test_load_config_errors_name_the_field(override, field):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        load_config("model-1", [override])


# --- subprocess: good runs ----------------------------------------------------------------


def test_version():
    p = cli("--version")
    assert p.returncode == 0
    assert flexwing.__version__ in p.stdout and "flexwing" in p.stdout


def test_presets_command():
    p = cli("presets")
    assert p.returncode == 0, p.stderr
    listed = [ln.split()[0] for ln in p.stdout.splitlines() if ln.startswith("model-")]
    assert sorted(listed) == PRESETS
    assert "sdirk4" in p.stdout and "rk6" in p.stdout


def test_modes_json():
    p = cli("modes", "model-1", "--elements", 12, "--json")
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    assert data["elements"] == 12
    # Silva & Bueno 2024, Sec. 4: 5.222, 32.728, 91.650 Hz (see tests/test_modal.py)
    np.testing.assert_allclose(data["frequencies_hz"], [5.222, 32.728, 91.650], atol=1e-3)


def test_run_json_and_netcdf(tmp_path):
    out = tmp_path / "m1.nc"
    p = cli("run", "model-1", "--t-end", 0.5, "--json", "--out", out)
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    data = json.loads(p.stdout)  # the whole of stdout is exactly one JSON object
    assert isinstance(data, dict) and set(data) == RUN_KEYS
    assert data["model"] == "model-1"
    assert data["warnings"] == []
    assert data["flapping_frequency_hz"] == pytest.approx(0.2 * data["f1_hz"], rel=1e-12)
    assert data["f1_hz"] == pytest.approx(5.2224, abs=1e-3)  # n_e = 5 (PAPER_NOTES)
    assert data["steps"] > 0 and data["wall_seconds"] >= 0
    assert data["max_constraint_residual"] < 1e-4  # |Phi| in m; Baumgarte keeps it small
    ds = flexwing.load(out)
    assert RESULT_VARIABLES <= set(ds.data_vars)
    assert list(ds.point.values) == ["A", "Q1", "Q2", "Q3", "Q4", "T"]
    t = ds.time.values
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.5)
    # Eq. 33 with a = 0, b = 1 and Eq. 1, recomputed here: rigid tip height (L_i + L_o) sin theta
    x = np.clip(t, 0, 1)
    theta = (3 * x**2 - 2 * x**3) * math.radians(25.0) * np.sin(2 * math.pi * data["flapping_frequency_hz"] * t)
    np.testing.assert_allclose(ds.theta.values, theta, atol=1e-12)
    np.testing.assert_allclose(ds.rigid_y.sel(point="T").values, 1.8 * np.sin(theta), atol=1e-12)
    assert data["rigid_tip_y_max"] == pytest.approx(float((1.8 * np.sin(theta)).max()), abs=1e-12)
    assert data["tip_y_max"] == pytest.approx(float(ds.y.sel(point="T").max()), abs=1e-12)
    assert data["energy_final"] == pytest.approx(float(ds.energy[-1]), rel=1e-12)
    # node A follows the joint: its position is the rigid wing's point A
    np.testing.assert_allclose(ds.y.sel(point="A"), ds.rigid_y.sel(point="A"), atol=1e-4)
    assert "model-1" in ds.attrs["config_toml"] and ds.attrs["flexwing_version"] == flexwing.__version__


@pytest.mark.slow
def test_divergence_exits_1_and_writes_nothing(tmp_path):
    """Model R with the paper force diverges after the build-up (PAPER_NOTES finding 7).

    The exact ODE solution of Eq. 16 with n_e = 5 is unstable; sdirk4 follows it (radau5, the
    default, damps the stiff modes that carry the instability and stays bounded: that outcome
    is tested in test_physics.py).
    """
    out = tmp_path / "r.nc"
    p = cli("run", "model-R", "--t-end", 2, "--integrator", "sdirk4", "--out", out)
    assert p.returncode == 1, (p.stdout, p.stderr)
    assert "Traceback" not in p.stderr
    # one error message (a progress bar may precede it on stderr when the run is slow)
    errors = [ln for ln in p.stderr.splitlines() if "flexwing: error:" in ln]
    assert len(errors) == 1 and "diverged" in errors[0], p.stderr
    # it says when: after the resonant build-up of the RF program (ramp 0-1 s, stop 0.4-1.4 s)
    t_stop = float(re.search(r"stopped at t = ([0-9.eE+-]+) s", errors[0]).group(1))
    assert 1.2 < t_stop < 1.8, t_stop
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary file left either


# --- subprocess: bad input -----------------------------------------------------------------

DRIVER = textwrap.dedent(
    """
    import contextlib, io, json, sys, traceback
    from flexwing.cli import main
    results = []
    for args in json.loads(sys.stdin.read()):
        out, err = io.StringIO(), io.StringIO()
        code = 0
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(args, prog_name="flexwing", standalone_mode=True)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
            except BaseException:
                code = "traceback"
                err.write("Traceback\\n" + traceback.format_exc())
        results.append([code, out.getvalue(), err.getvalue()])
    print(json.dumps(results))
    """
)


def run_batch(cases: list[list[str]], cwd) -> list:
    p = subprocess.run([sys.executable, "-c", DRIVER], input=json.dumps(cases),
                       capture_output=True, text=True, cwd=cwd, timeout=300)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def bad_input_cases(tmp: Path) -> list[tuple[list[str], tuple[str, ...]]]:
    (tmp / "unknown_key.toml").write_text("[wing]\nspan = 2.0\n")
    (tmp / "invalid.toml").write_text("[wing\nouter_length = \n")
    (tmp / "unreadable.toml").mkdir()  # exists, but cannot be read as a file
    short = ["--t-end", "0.01"]  # should validation let a case through, keep its run short
    run = lambda *a: ["run", "model-1", *short, *a]  # noqa: E731
    return [
        (["run", "no-such-model"], ("no-such-model", "preset")),
        (["run", "unreadable.toml"], ("unreadable.toml", "cannot be read")),
        (["run", "invalid.toml"], ("invalid.toml", "not valid TOML")),
        (["run", "unknown_key.toml"], ("wing.span", "unknown key")),
        (run("--set", "mesh.elements=0"), ("mesh.elements",)),
        (run("--set", "mesh.elements=-3"), ("mesh.elements",)),
        (["modes", "model-1", "--elements", "0"], ("mesh.elements",)),
        (run("--set", "wing.outer_length=0"), ("wing.outer_length",)),
        (run("--set", "wing.inner_length=-0.5"), ("wing.inner_length",)),
        (run("--set", "material.youngs_modulus=-71.7e9"), ("material.youngs_modulus",)),
        (run("--set", "material.density=0"), ("material.density",)),
        (run("--set", "section.area=-9.6e-5"), ("section.area",)),
        (run("--set", "section.inertia=0"), ("section.inertia",)),
        (run("--set", "material.youngs_modulus=nan"), ("material.youngs_modulus",)),
        (run("--set", "section.area=nan"), ("section.area",)),
        (run("--set", "wing.outer_length=inf"), ("wing.outer_length",)),
        (run("--set", "flapping.ramp_end=0"), ("flapping.ramp_end", "b > a")),
        (run("--set", "flapping.ramp_end=-1"), ("flapping.ramp_end", "b > a")),
        (["run", "model-R", *short, "--set", "flapping.stop_end=0.4"], ("flapping.stop_end", "b > a")),
        (["run", "model-1", "--t-end", "0"], ("simulation.t_end",)),
        (["run", "model-1", "--t-end", "-1"], ("simulation.t_end",)),
        (run("--integrator", "euler"), ("euler", "integrator")),
        (run("--set", "foo"), ("--set", "foo", "KEY=VALUE")),
        (run("--set", ".x=1"), ("--set", "malformed")),
        (run("--set", "nosuch.key=1"), ("nosuch",)),
    ]


def test_bad_input_exits_2_naming_the_field(tmp_path):
    cases = bad_input_cases(tmp_path)
    results = run_batch([args for args, _ in cases], tmp_path)
    for (args, names), (code, out, err) in zip(cases, results):
        assert code != "traceback", (args, err)
        assert_user_error(code, out, err, *names)


@pytest.mark.parametrize(
    "args,names",
    [(["run", "no-such-model"], ("no-such-model",)),
     (["run", "invalid.toml"], ("not valid TOML",)),
     (["run", "model-1", "--set", "mesh.elements=0"], ("mesh.elements",))],
)
def test_bad_input_in_a_process_of_its_own(tmp_path, args, names):
    (tmp_path / "invalid.toml").write_text("[wing\nouter_length = \n")
    p = cli(*args, cwd=tmp_path)
    assert_user_error(p.returncode, p.stdout, p.stderr, *names)


def test_boolean_is_not_a_number(tmp_path):
    """TOML ``true`` is not an integer or a length: ``mesh.elements = true`` must not mean 1."""
    cases = [
        (["run", "model-1", "--t-end", "0.01", "--set", "mesh.elements=true"], ("mesh.elements",)),
        (["run", "model-1", "--t-end", "0.01", "--set", "section.area=true"], ("section.area",)),
    ]
    for (args, names), (code, out, err) in zip(cases, run_batch([a for a, _ in cases], tmp_path)):
        assert code != "traceback", (args, err)
        assert_user_error(code, out, err, *names)


def test_impossible_output_interval_is_a_user_error(tmp_path):
    """An output interval that asks for 1e15 samples is bad input, not a MemoryError."""
    cases = [["run", "model-1", "--t-end", "1", "--set", "simulation.output_interval=1e-15"]]
    (code, out, err), = run_batch(cases, tmp_path)
    assert code != "traceback", err
    assert_user_error(code, out, err, "output_interval")
