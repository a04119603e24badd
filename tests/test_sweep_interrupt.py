"""Issue 22, item 15: a Ctrl-C (or a kill) that arrives once a sweep's store is complete, while
or after it prints its summary, does not turn the finished sweep into a failure: exit 0."""

from __future__ import annotations

import subprocess
import sys

import pytest

#: A sweep run in a fresh interpreter whose stdout sends it SIGNAL when the summary is
#: printed, and again as the interpreter exits.
PROBE = """
import atexit, os, signal, sys, time
import click
from flexwing.cli import main

SIG = signal.{signal}
real_echo = click.echo

def echo(message=None, *args, **kwargs):
    real_echo(message, *args, **kwargs)
    if not kwargs.get("err") and message and "points:" in str(message):
        os.kill(os.getpid(), SIG)
        time.sleep(0.2)  # the signal is handled here, in the middle of the output

click.echo = echo
atexit.register(lambda: (os.kill(os.getpid(), SIG), time.sleep(0.2)))
sys.argv = ["flexwing", "sweep", "model-1", "--vary", "flapping.amplitude_deg=1,2",
            "--t-end", "0.02", "--set", "mesh.elements=2", "--workers", "1", "--no-progress",
            "--out", {out!r}]
main()
"""


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
def test_a_signal_after_the_summary_exits_0(name, tmp_path):
    out = tmp_path / "s.zarr"
    p = subprocess.run([sys.executable, "-c", PROBE.format(signal=name, out=str(out))],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, (p.returncode, p.stderr)
    assert "2 points: 2 ok" in p.stdout and "Traceback" not in p.stderr, p.stderr
    assert "interrupted" not in p.stderr and "Aborted" not in p.stderr, p.stderr
    assert (out / ".zmetadata").is_file()
