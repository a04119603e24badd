"""Parameter sweeps (issue 5): engine, store, resume, dask.distributed, CLI errors, plots;
steady-state resonance curves against the linear frequency response (issue 9 item 6); warm
pool workers (issue 11 item 7).

Kept short (t_end of 1-3 s, 2-8 points, 4 elements for the steady sweeps) so that the whole
file runs in about a minute and a half on two busy cores.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import zarr
from click.testing import CliRunner

import flexwing as fw
from flexwing import analysis
from flexwing.cli import main
from flexwing.resonance import linear_tip_response
from flexwing.sweep import (METRICS, STEADY, SteadyState, Sweep, open_sweep, parse_spec,
                            run_point, run_sweep, transient_left)

pytest.importorskip("distributed")

MODEL = "model-1"
AXES = ["flapping.frequency_ratio=0.3,0.6", "flapping.amplitude_deg=5,15"]
T_END = 1.3
NUMBERS = [*METRICS, "f1_hz", "f2_hz", "flapping_frequency_hz", "t_end", "failed_at"]


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """A 2 x 2 sweep on the local process pool (2 spawned workers)."""
    out = tmp_path_factory.mktemp("sweep") / "local.zarr"
    sw = Sweep(MODEL, AXES, t_end=T_END)
    seen = []
    summary = run_sweep(sw, out, workers=2, on_result=lambda i, r, s: seen.append(r))
    assert summary.computed == 4 and summary.ok == 4 and not summary.errors
    assert summary.executor == "process pool (2 workers)"
    # each worker warmed up once, in its initializer, not once per point
    assert [r["warmups"] for r in seen] == [1, 1, 1, 1]
    return sw, out, open_sweep(out)


# --- SPEC parsing ---------------------------------------------------------------------------


def test_spec_range_and_lists():
    assert parse_spec("k", "0.1:0.3:3") == pytest.approx((0.1, 0.2, 0.3))
    assert parse_spec("k", "4:12:5") == (4, 6, 8, 10, 12)  # integer ranges stay integers
    assert all(isinstance(v, int) for v in parse_spec("k", "4:12:5"))
    assert parse_spec("k", "5, 15 ,25") == (5, 15, 25)
    assert parse_spec("k", "5,15.5") == (5.0, 15.5)
    assert parse_spec("k", "paper,exact") == ("paper", "exact")
    assert len(parse_spec("k", "0.1:2.0:40")) == 40


def test_sweep_validates_and_names_dims():
    sw = Sweep(MODEL, AXES)
    assert sw.dims == ["frequency_ratio", "amplitude_deg"] and sw.shape == (2, 2)
    # without --t-end each point runs ramp + 5 of its own cycles (the preset's t_end dropped)
    cfg = sw.configs[(0, 0)]
    assert cfg.simulation.t_end is None
    f1 = fw.first_bending_frequency(cfg.wing_model())
    assert cfg.end_time(f1) == pytest.approx(1.0 + 5.0 / (0.3 * f1))
    assert Sweep(MODEL, AXES, t_end=2.0).configs[(1, 1)].simulation.t_end == 2.0
    # frequency_hz replaces the preset's frequency_ratio
    hz = Sweep(MODEL, ["flapping.frequency_hz=1,2"])
    point = hz.configs[(1,)].flapping
    assert point.frequency_hz == 2 and point.frequency_ratio is None


# --- same numbers as single runs; dask gives the same numbers as the local pool ---------------


def test_sweep_matches_single_runs(local):
    sw, _, ds = local
    assert (ds.status.values == "ok").all()
    assert ds.frequency_ratio.attrs["config_key"] == "flapping.frequency_ratio"
    for i, ratio in enumerate(ds.frequency_ratio.values):
        for j, amp in enumerate(ds.amplitude_deg.values):
            single = fw.simulate(fw.load_config(MODEL, [
                f"flapping.frequency_ratio={float(ratio)!r}", f"flapping.amplitude_deg={int(amp)}",
                f"simulation.t_end={T_END}"]))
            for name in METRICS:
                expected = getattr(analysis, name)(single)
                got = float(ds[name].isel(frequency_ratio=i, amplitude_deg=j))
                assert got == pytest.approx(expected, rel=1e-12, abs=1e-12, nan_ok=True), name
            assert float(ds.f1_hz[i, j]) == pytest.approx(single.attrs["f1_hz"], rel=1e-12)
    # the pool really ran in other processes
    pids = {w.split(":")[-1] for w in ds.worker.values.ravel()}
    assert str(os.getpid()) not in pids


@pytest.fixture()
def dask_cluster(tmp_path):
    """A real dask scheduler and two worker processes on 127.0.0.1, torn down afterwards."""
    from distributed import Client

    info = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    procs = []

    def spawn(*args):
        p = subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=tmp_path,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        procs.append(p)
        return p

    try:
        spawn("scheduler", "--host", "127.0.0.1", "--port", "0", "--scheduler-file", str(info),
              *common)
        deadline = time.monotonic() + 60
        while not info.exists() or not info.read_text().strip():
            assert time.monotonic() < deadline, "the dask scheduler did not start"
            assert procs[0].poll() is None, "the dask scheduler exited"
            time.sleep(0.1)
        time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        workers = [spawn("worker", address, "--nthreads", "1", "--no-nanny", "--host",
                         "127.0.0.1", "--local-directory", str(tmp_path / f"w{i}"), *common)
                   for i in range(2)]
        with Client(address, timeout="30s", set_as_default=False) as client:
            client.wait_for_workers(2, timeout=90)
            assert len(client.scheduler_info()["workers"]) == 2
        yield address, {p.pid for p in workers}
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


@pytest.mark.slow
def test_dask_cluster_matches_local_pool(local, dask_cluster, tmp_path):
    _, _, ref = local
    address, worker_pids = dask_cluster
    out = tmp_path / "dask.zarr"
    summary = run_sweep(Sweep(MODEL, AXES, t_end=T_END), out, scheduler=address)
    assert summary.executor == f"dask {address}"
    assert summary.computed == 4 and summary.ok == 4 and not summary.errors
    ds = open_sweep(out)
    for name in NUMBERS:
        np.testing.assert_array_equal(ds[name].values, ref[name].values, err_msg=name)
    assert (ds.status.values == ref.status.values).all()
    # the worker plugin warmed each worker once (a second sweep of the same kind adds none)
    seen = []
    run_sweep(Sweep(MODEL, AXES, t_end=0.2), tmp_path / "again.zarr", scheduler=address,
              on_result=lambda i, r, s: seen.append(r["warmups"]))
    assert seen == [1, 1, 1, 1]
    # every point ran in one of the two worker processes started above
    used = {int(w.split(":")[-1]) for w in ds.worker.values.ravel()}
    assert used <= worker_pids, (used, worker_pids)


# --- interrupted sweeps resume; failing points are recorded ------------------------------------


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-c", "from flexwing.cli import main; main()", *args]


@pytest.mark.slow
def test_killed_sweep_resumes_with_the_missing_points_only(tmp_path):
    out = tmp_path / "resume.zarr"
    args = ["sweep", MODEL, "--vary", "flapping.frequency_ratio=0.2,0.25,0.3,0.35,0.4",
            "--t-end", "3.5", "--workers", "1", "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(_cli(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        done = 0
        while done < 1:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no point finished in time"
            time.sleep(0.02)
            if (out / ".zmetadata").exists():
                done = int((np.asarray(zarr.open_group(str(out), mode="r")["status"][...])
                            == "ok").sum())
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    before = open_sweep(out)
    done_before = before.status.values == "ok"
    k = int(done_before.sum())
    assert 1 <= k < 5, "the sweep should have been killed midway"
    assert (before.status.values[~done_before] == "pending").all()

    rerun = subprocess.run(_cli(*args, "--json"), capture_output=True, text=True, timeout=180)
    assert rerun.returncode == 0, rerun.stderr
    summary = json.loads(rerun.stdout)
    assert summary["skipped"] == k and summary["computed"] == 5 - k and summary["ok"] == 5
    after = open_sweep(out)
    assert (after.status.values == "ok").all()
    # the points done before the kill were not recomputed
    np.testing.assert_array_equal(after.completed_at.values[done_before],
                                  before.completed_at.values[done_before])
    np.testing.assert_array_equal(after.tip_peak_to_peak.values[done_before],
                                  before.tip_peak_to_peak.values[done_before])
    last_before = before.completed_at.values[done_before].max()
    assert (after.completed_at.values[~done_before] > last_before).all()


def test_failing_point_is_recorded_and_the_others_run(tmp_path):
    out = tmp_path / "fail.zarr"
    sw = Sweep(MODEL, ["simulation.strain_limit=1e-7,0.05"], t_end=1.1)
    seen = []
    summary = run_sweep(sw, out, workers=1, on_result=lambda i, r, s: seen.append(i))
    assert summary.failed == 1 and summary.ok == 1 and summary.computed == 2
    assert sorted(seen) == [(0,), (1,)]
    ds = open_sweep(out)
    assert list(ds.status.values) == ["failed", "ok"]
    assert "strain" in str(ds.message.values[0]) and np.isfinite(ds.failed_at.values[0])
    assert np.isnan(ds.tip_peak_to_peak.values[0]) and np.isfinite(ds.tip_peak_to_peak.values[1])
    assert str(ds.message.values[1]) == ""
    # a rerun does not recompute a recorded failure (unless asked to)
    again = run_sweep(sw, out, workers=1)
    assert again.computed == 0 and again.skipped == 2 and again.failed == 1
    retry = run_sweep(sw, out, workers=1, retry_failed=True)
    assert retry.computed == 1 and retry.skipped == 1 and retry.failed == 1 and retry.ok == 1


# --- user errors: exit 2, one message, no traceback --------------------------------------------


@pytest.mark.parametrize(
    "vary, message",
    [
        ("flapping.amplitude_deg=1:2", "start:stop:count"),
        ("flapping.amplitude_deg=a:b:3", "not a number"),
        ("flapping.amplitude_deg=1:5:1.5", "integer >= 2"),
        ("flapping.amplitude_deg=5,,6", "empty item"),
        ("flapping.amplitude_deg=5,5", "repeated"),
        ("flapping.amplitude_deg=", "no values"),
        ("flapping.amplitude_deg", "expected KEY=SPEC"),
        ("flapping.wobble=1,2", "unknown key 'wobble'"),
        ("wings.inner_length=1,2", "unknown section 'wings'"),
        ("amplitude_deg=1,2", "expected section.field"),
        ("flapping.amplitude_deg=10,100", "between -90 and 90"),
        ("mesh.elements=2.5,3", "mesh.elements"),
    ],
)
def test_bad_specs_and_keys_exit_2(vary, message, tmp_path):
    out = tmp_path / "never.zarr"
    result = CliRunner().invoke(main, ["sweep", MODEL, "--vary", vary, "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit)
    assert message in result.output and "Traceback" not in result.output
    assert not out.exists()  # validated before anything is created or run


@pytest.mark.parametrize(
    "extra, message",
    [
        ([], "at least one --vary"),
        (["--vary", "flapping.amplitude_deg=1,2", "--workers", "0"], "--workers"),
        (["--vary", "flapping.amplitude_deg=1,2", "--vary", "flapping.amplitude_deg=3,4"],
         "given twice"),
        (["--vary", "flapping.amplitude_deg=1,2", "--set", "flapping.amplitude_deg=3"],
         "both give"),
        (["--vary", "flapping.amplitude_deg=1,2", "--steady-tolerance", "0.01"],
         "--steady-tolerance = 0.01: only with --steady-state"),
        (["--vary", "flapping.amplitude_deg=1,2", "--steady-state", "--t-end", "3"],
         "give no --t-end"),
        (["--vary", "flapping.amplitude_deg=1,2", "--steady-state", "--steady-cycles", "1"],
         "--steady-cycles = 1"),
        (["--vary", "flapping.amplitude_deg=1,2", "--steady-state", "--steady-tolerance", "2"],
         "--steady-tolerance = 2.0"),
        (["--vary", "flapping.amplitude_deg=1,2", "--steady-state", "--set",
          "flapping.strategy=RF"], "flapping.strategy = 'RF' is not one (allowed: HF, SHF)"),
    ],
)
def test_bad_sweep_options_exit_2(extra, message, tmp_path):
    result = CliRunner().invoke(main, ["sweep", MODEL, *extra, "--out", str(tmp_path / "s")])
    assert result.exit_code == 2 and message in result.output, result.output
    assert "Traceback" not in result.output


def test_a_different_sweep_is_refused(local, tmp_path):
    _, out, _ = local
    result = CliRunner().invoke(main, [
        "sweep", MODEL, "--vary", "flapping.frequency_ratio=0.3,0.7",
        "--vary", "flapping.amplitude_deg=5,15", "--t-end", str(T_END), "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert "holds a different sweep" in result.output
    assert "flapping.frequency_ratio" in result.output and "Traceback" not in result.output
    (tmp_path / "file").write_text("x")
    result = CliRunner().invoke(main, ["sweep", MODEL, "--vary", "flapping.amplitude_deg=1,2",
                                       "--out", str(tmp_path / "file")])
    assert result.exit_code == 2 and "not a directory" in result.output


def test_cli_resume_of_a_done_sweep_computes_nothing(local):
    _, out, ref = local
    result = CliRunner().invoke(main, [
        "sweep", MODEL, *sum((["--vary", a] for a in AXES), []), "--t-end", str(T_END),
        "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["computed"] == 0 and summary["skipped"] == 4 and summary["ok"] == 4


# --- plots ---------------------------------------------------------------------------------


def test_resonance_and_map_plots(local, tmp_path):
    _, out, _ = local
    for kind in ("resonance", "map"):
        png = tmp_path / f"{kind}.png"
        result = CliRunner().invoke(main, ["plot", str(out), "--kind", kind, "--out", str(png)])
        assert result.exit_code == 0, result.output
        assert png.stat().st_size > 10_000


def test_map_needs_two_keys(tmp_path):
    from flexwing.plots import PLOT_KINDS

    out = tmp_path / "one.zarr"
    sw = Sweep(MODEL, ["simulation.strain_limit=1e-7,2e-7"], t_end=0.2)
    run_sweep(sw, out, workers=1)
    result = CliRunner().invoke(main, ["plot", str(out), "--kind", "map"])
    assert result.exit_code == 2 and "two keys" in result.output
    with pytest.raises(fw.ConfigError, match="frequency"):
        PLOT_KINDS["resonance"](open_sweep(out), tmp_path / "r.png")


def test_a_store_being_written_is_refused_and_a_stale_lock_taken_over(local):
    import socket

    sw, out, _ = local
    lock = out / ".flexwing-sweep.lock"
    lock.write_text(f"{socket.gethostname()} {os.getpid()}")  # a live writer: this process
    try:
        with pytest.raises(fw.ConfigError, match="another flexwing sweep"):
            run_sweep(sw, out, workers=1)
        dead = subprocess.Popen([sys.executable, "-c", "pass"])
        dead.wait()
        lock.write_text(f"{socket.gethostname()} {dead.pid}")  # its process is gone
        assert run_sweep(sw, out, workers=1).skipped == 4
        assert not lock.exists()
    finally:
        lock.unlink(missing_ok=True)


# --- steady state: damped resonance curves against the linear frequency response -------------

#: 0.05 deg: the small-amplitude limit (at 1 deg and zeta = 2 % the tip of this wing swings by
#: 0.73 m at f1, 27 % below the linear 1.0 m: far from linear). Four elements.
STEADY_SETS = ("mesh.elements=4", "damping.model=rayleigh", "flapping.amplitude_deg=0.05")
STEADY_AXES = ["flapping.frequency_ratio=0.97,0.99,1.01,1.03", "damping.ratio=0.02,0.05"]


@pytest.fixture(scope="module")
def steady(tmp_path_factory):
    """One steady-state sweep, serial and on 2 pool workers (8 points each)."""
    root = tmp_path_factory.mktemp("steady")
    sw = Sweep(MODEL, STEADY_AXES, sets=STEADY_SETS, steady=SteadyState())
    assert run_sweep(sw, root / "serial.zarr", workers=1).ok == 8
    seen = []
    summary = run_sweep(sw, root / "pool.zarr", workers=2,
                        on_result=lambda i, r, s: seen.append(r))
    assert summary.ok == 8 and summary.executor == "process pool (2 workers)"
    return sw, open_sweep(root / "serial.zarr"), open_sweep(root / "pool.zarr"), seen


def _lorentzian_peak(f: np.ndarray, a: np.ndarray) -> tuple[float, float]:
    """Peak (frequency, height) of the parabola in f through 1/a^2 at the largest point and
    its two neighbours: the shape of |H|^-2 near a lightly damped resonance."""
    k = int(np.clip(np.argmax(a), 1, a.size - 2))
    c2, c1, c0 = np.polyfit(f[k - 1:k + 2], 1.0 / a[k - 1:k + 2] ** 2, 2)
    return -c1 / (2 * c2), 1.0 / math.sqrt(c0 - c1 * c1 / (4 * c2))


@pytest.mark.slow
def test_steady_resonance_peak_matches_the_linear_response(steady):
    """zeta = 2 %: the sweep's peak frequency and height within 1 % of the linear frequency
    response of the modal model (its maximum found by a bounded search), the peak taken from
    the sweep by a Lorentzian fit; every point within 1 % of |H(f)| a_F, for both ratios."""
    from scipy.optimize import minimize_scalar

    sw, ds, _, _ = steady
    assert (ds.status.values == "ok").all() and ds.steady.values.all()
    amp = math.radians(0.05)
    for j, zeta in enumerate(ds.ratio.values):
        cfg = sw.configs[(0, j)]
        wing, damping = cfg.wing_model(), cfg.damping_model()
        f = ds.flapping_frequency_hz.values[:, j]
        linear = np.abs(linear_tip_response(wing, damping, f)) * amp
        got = ds.steady_tip_amplitude.values[:, j]
        np.testing.assert_allclose(got, linear, rtol=0.01, err_msg=f"zeta = {zeta}")
        if zeta != 0.02:
            continue
        f1 = float(ds.f1_hz.values[0, j])
        best = minimize_scalar(lambda x: -abs(linear_tip_response(wing, damping, [x])[0]),
                               bounds=(0.95 * f1, 1.05 * f1), method="bounded",
                               options={"xatol": 1e-9})
        f_lin, h_lin = best.x, abs(linear_tip_response(wing, damping, [best.x])[0]) * amp
        # the fit itself, on the linear curve at the sweep's frequencies: far below 1 %
        f_fit, h_fit = _lorentzian_peak(f, linear)
        assert f_fit == pytest.approx(f_lin, rel=1e-3) and h_fit == pytest.approx(h_lin, rel=2e-3)
        f_peak, h_peak = _lorentzian_peak(f, got)
        assert f_peak == pytest.approx(f_lin, rel=0.01)
        assert h_peak == pytest.approx(h_lin, rel=0.01)


def test_steady_outputs_are_consistent(steady):
    _, ds, _, _ = steady
    for name in STEADY:
        assert ds[name].attrs["units"]
    f = ds.flapping_frequency_hz.values
    cycles = ds.steady_cycles.values
    # the run ended at ramp (1 s) + the cycles after it; the window is the last 5 of them
    np.testing.assert_allclose(ds.t_end.values, 1.0 + cycles / f, rtol=1e-12)
    np.testing.assert_allclose(ds.settling_time.values, 1.0 + (cycles - 5) / f, rtol=1e-12)
    # the transient decays as exp(-zeta omega_1 t): 5 % settles in about 2.5 times fewer
    # seconds than 2 %
    t2, t5 = (np.median(ds.settling_time.values[:, j] - 1.0) for j in (0, 1))
    assert 1.8 < t2 / t5 < 3.2
    # the metrics are those of the steady window: peak-to-peak = 2 x the steady amplitude
    np.testing.assert_allclose(ds.tip_peak_to_peak.values, 2 * ds.steady_tip_amplitude.values,
                               rtol=2e-3)


def test_pool_sweep_equals_serial_sweep_and_warms_once_per_worker(steady):
    _, serial, pool, seen = steady
    for name in serial.data_vars:
        if name in ("wall_seconds", "completed_at", "worker"):
            continue
        np.testing.assert_array_equal(pool[name].values, serial[name].values, err_msg=name)
    workers = {r["worker"] for r in seen}
    assert len(workers) == 2 and str(os.getpid()) not in {w.split(":")[-1] for w in workers}
    assert all(r["warmups"] == 1 for r in seen)  # once per worker, not per point


def test_a_driver_with_threads_starts_its_workers_by_forkserver(local, tmp_path):
    """A process with a second thread is never forked: its pool's workers come from a
    forkserver with the package preloaded, warm up once each, and give the same numbers."""
    import threading

    from flexwing.sweep import start_method

    _, _, ref = local
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait, daemon=True)
    thread.start()
    try:
        assert start_method() == "forkserver"
        seen = []
        summary = run_sweep(Sweep(MODEL, AXES, t_end=T_END), tmp_path / "fs.zarr", workers=2,
                            on_result=lambda i, r, s: seen.append(r["warmups"]))
    finally:
        stop.set()
    assert summary.ok == 4 and seen == [1, 1, 1, 1]
    ds = open_sweep(tmp_path / "fs.zarr")
    for name in NUMBERS:
        np.testing.assert_array_equal(ds[name].values, ref[name].values, err_msg=name)


def test_steady_plot(steady, local, tmp_path):
    from flexwing.plots import PLOT_KINDS

    _, ds, _, _ = steady
    png = PLOT_KINDS["steady"](ds, tmp_path / "steady.png")
    assert png.stat().st_size > 10_000
    with pytest.raises(fw.ConfigError, match="--steady-state"):
        PLOT_KINDS["steady"](local[2], tmp_path / "no.png")


def test_transient_estimate_of_a_geometric_sequence():
    """c_k = c + e z^k: the estimate is |c_k - c| exactly, decay and turn alike."""
    c, e = 0.3 - 0.1j, 0.05 + 0.02j
    for z in (0.88, 0.88 * np.exp(0.3j), 0.5 * np.exp(2.5j)):
        seq = [c + e * z**k for k in range(12)]
        assert transient_left(seq) == pytest.approx(abs(seq[-1] - c), rel=1e-9)
    assert transient_left(seq[:2]) == math.inf
    growing = [c + e * 1.1**k for k in range(6)]
    assert transient_left(growing) == math.inf
    # integrator noise (no transient): an estimate of the noise's size, not "never settled"
    rng = np.random.default_rng(1)
    noise = 1e-5 * (rng.standard_normal((200, 6)) + 1j * rng.standard_normal((200, 6)))
    estimates = np.array([transient_left(list(c + n)) for n in noise])
    assert np.median(estimates) < 3e-5 and np.mean(np.isfinite(estimates)) > 0.9


def test_a_point_that_never_settles_is_flagged():
    """Undamped: the free vibration of the start never decays."""
    cfg = fw.load_config(MODEL, ["mesh.elements=4", "flapping.amplitude_deg=0.05",
                                 "flapping.frequency_ratio=0.7"]).model_dump(exclude_none=True)
    cfg["simulation"].pop("t_end")
    out = run_point(cfg, SteadyState(max_cycles=12).as_dict())
    assert out["status"] == "ok" and out["steady"] is False
    assert out["steady_cycles"] == 12 and math.isnan(out["settling_time"])
    assert out["steady_tip_amplitude"] > 0


def test_aero_sweep_records_the_aerodynamic_means(tmp_path):
    """A sweep over the forward speed of a model with [aero] records mean_lift, mean_thrust,
    mean_actuator_power and propulsive_efficiency, equal to the single runs' (issue 10, item 5);
    a sweep without air has none of them."""
    from flexwing.sweep import AERO

    sets = ["aero.model=strip", "aero.strips=8", "aero.twist_root_deg=4", "mesh.elements=4"]
    sw = Sweep(MODEL, ["aero.forward_speed=4,8"], sets=sets, t_end=1.6)
    out = tmp_path / "aero.zarr"
    run_sweep(sw, out, workers=1)
    ds = open_sweep(out)
    assert (ds.status.values == "ok").all()
    for i, speed in enumerate(ds.forward_speed.values):
        single = fw.simulate(MODEL, overrides=[*sets, f"aero.forward_speed={float(speed)!r}",
                                               "simulation.t_end=1.6"])
        for name in AERO:
            assert float(ds[name][i]) == pytest.approx(single.attrs[f"aero_{name}"], rel=1e-12)
    assert float(ds.mean_lift[1]) > float(ds.mean_lift[0]) > 0  # incidence: lift grows with U
    assert not any(name in open_sweep(local_store(tmp_path)) for name in AERO)


def local_store(tmp_path):
    """A one-point sweep without air."""
    out = tmp_path / "plain.zarr"
    run_sweep(Sweep(MODEL, ["flapping.amplitude_deg=5"], t_end=0.3), out, workers=1)
    return out


def test_controlled_resonant_points_run_their_servo(tmp_path):
    """A sweep of controlled resonant flapping (CRF) runs each point's servo and records the
    keys of ``flexwing run --json`` (every point used to fail: CRF has no program to
    prepare). At resonance the holding input grows in proportion to the damping, the tip stays
    on its target, and a point is the single run of its configuration."""
    sets = ["flapping.strategy=CRF", "flapping.frequency_ratio=1",
            "flapping.target_tip_amplitude=0.02", "flapping.cycles=10",
            "damping.model=rayleigh"]
    sw = Sweep(MODEL, ["damping.ratio=0.02,0.04"], sets=sets)
    assert run_sweep(sw, tmp_path / "crf.zarr", workers=1).ok == 2
    ds = open_sweep(tmp_path / "crf.zarr")
    single = fw.simulate(MODEL, overrides=[*sets, "damping.ratio=0.02"])
    for name in ("final_tip_amplitude", "final_input_amplitude_deg", "mean_actuator_power"):
        assert float(ds[name].values[0]) == pytest.approx(single.attrs[name], rel=1e-9)
    assert np.abs(ds.final_tip_amplitude.values / 0.02 - 1).max() < 0.02
    inputs = ds.final_input_amplitude_deg.values
    assert inputs[1] / inputs[0] == pytest.approx(2.0, rel=0.05)
