"""The README's Python tour and TOML example run as written (DESIGN_NOTES: examples as tests)."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import pytest

import flexwing as fw

README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


@pytest.mark.slow
def test_python_tour_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (code,) = _blocks("python")
    env = {"my_theta": lambda t: 0.3 * math.sin(2 * math.pi * 1.5 * t) * min(t, 1.0)}
    exec(compile(code, "README.md", "exec"), env)
    assert abs(float(env["ds"].y.sel(point="T").max())) > 0.1
    assert (tmp_path / "run.nc").exists()
    assert env["traj"].t[-1] == 8.0


def test_toml_example_is_a_valid_config(tmp_path):
    (text,) = [b for b in _blocks("toml") if 'name = "my-wing"' in b]
    tomllib.loads(text)
    path = tmp_path / "my_wing.toml"
    path.write_text(text)
    cfg = fw.load_config(path)
    assert cfg.name == "my-wing" and cfg.simulation.integrator == "radau5"
    assert cfg.wing_model().inertia == 8.0e-10


def test_toml_design_example_is_a_valid_config():
    (text,) = [b for b in _blocks("toml") if "[[point_masses]]" in b]
    cfg = fw.load_config(tomllib.loads(text))
    wing = cfg.wing_model()
    assert wing.point_masses == (fw.PointMass(1.0, 0.05, 0.0),) and wing.area_tip == 4.8e-5
    assert cfg.gravity_field().acceleration == 9.81
