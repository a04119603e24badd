"""Parameter sweeps (issue 5): engine, store, resume, dask.distributed, CLI errors, plots.

Kept short (t_end of 1-3 s, 2-4 points) so that the whole file runs in about a minute on two
busy cores.
"""

from __future__ import annotations

import json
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
from flexwing.sweep import METRICS, Sweep, open_sweep, parse_spec, run_sweep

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
    summary = run_sweep(sw, out, workers=2)
    assert summary.computed == 4 and summary.ok == 4 and not summary.errors
    assert summary.executor == "process pool (2 workers)"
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
    # every point ran in one of the two worker processes started above
    used = {int(w.split(":")[-1]) for w in ds.worker.values.ravel()}
    assert used <= worker_pids, (used, worker_pids)


# --- interrupted sweeps resume; failing points are recorded ------------------------------------


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-c", "from flexwing.cli import main; main()", *args]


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
