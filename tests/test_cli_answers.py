"""What a designer asks, answered from the command line (issue 22, items 1-4, 6, 7, 9).

Sweep extremes and ``plot --var`` (item 1), the air and damping numbers of ``run`` (2), where
f_F came from (3), CRF at resonance by default (4), plot kinds in ``--help``, the nearest key,
command summaries, the CRF progress bar, rounded coordinates (6), the paper model's axial
modes (7), strict JSON (9). Simulations are kept tiny (3 elements, short runs).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import flexwing as fw
from flexwing.cli import main

MODEL = "model-1"
TINY = ["mesh.elements=3", "flapping.ramp_end=0.2"]
DAMPED = ["damping.model=rayleigh", "damping.ratio=0.02"]


def parsed(text: str) -> dict:
    """The last line of stdout, parsed as RFC 8259 JSON (NaN and Infinity refused)."""
    return strict_json_parse(text.strip().splitlines()[-1])


def invoke(*args) -> tuple[int, str, str]:
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert "Traceback" not in result.output, result.output
    return result.exit_code, result.stdout, result.stderr


def sets(*items) -> list[str]:
    return [a for item in items for a in ("--set", item)]


# --- item 1: sweep extremes, plot --var, a legible resonance plot -------------------------


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A 2 x 3 sweep (frequency x amplitude, an amplitude of 0.30000000000000004 deg) and
    its --json summary."""
    out = tmp_path_factory.mktemp("answers") / "s.zarr"
    code, stdout, stderr = invoke(
        "sweep", MODEL, *sets(*TINY), "--vary", "flapping.frequency_ratio=0.3,0.6",
        "--vary", "flapping.amplitude_deg=0.1:0.5:3", "--t-end", 1.6, "--workers", 1,
        "--no-progress", "--out", out, "--json")
    assert code == 0, stderr
    return out, parsed(stdout)


def test_sweep_json_gives_each_outputs_largest_and_smallest_point(store):
    from flexwing.sweep import METRICS, open_sweep

    out, summary = store
    ds = open_sweep(out)
    extremes = summary["extremes"]
    assert list(extremes) == list(METRICS)  # no air, no servo: the metrics only
    for name, entry in extremes.items():
        values = ds[name].transpose("frequency_ratio", "amplitude_deg").values
        assert entry["units"] == METRICS[name][0]
        for key, pick in (("max", np.nanmax), ("min", np.nanmin)):
            assert entry[key]["value"] == pytest.approx(pick(values), rel=1e-12), (name, key)
            at = entry[key]["at"]
            assert float(ds[name].sel(at, method="nearest")) == entry[key]["value"]
    # the tip amplitude grows with the flapping amplitude and towards resonance
    assert extremes["tip_peak_to_peak"]["max"]["at"] == {"frequency_ratio": 0.6,
                                                         "amplitude_deg": 0.5}
    assert extremes["tip_peak_to_peak"]["min"]["at"] == {"frequency_ratio": 0.3,
                                                         "amplitude_deg": 0.1}


def test_sweep_table_lists_the_extremes_with_rounded_coordinates(store):
    out, _ = store
    code, stdout, stderr = invoke(
        "sweep", MODEL, *sets(*TINY), "--vary", "flapping.frequency_ratio=0.3,0.6",
        "--vary", "flapping.amplitude_deg=0.1:0.5:3", "--t-end", 1.6, "--workers", 1,
        "--no-progress", "--out", out)
    assert code == 0, stderr
    lines = stdout.splitlines()
    header = next(i for i, ln in enumerate(lines) if ln.startswith("output"))
    assert "largest" in lines[header] and "smallest" in lines[header]
    rows = {ln.split()[0]: ln for ln in lines[header + 1:]}
    assert "tip_peak_to_peak" in rows and "phase_lag" in rows
    assert "frequency_ratio=0.6, amplitude_deg=0.5" in rows["tip_peak_to_peak"]
    assert "0.30000000000000004" not in stdout


def test_extremes_skip_failed_points_and_are_null_where_undefined():
    from flexwing.sweep import Sweep, SweepStore
    from flexwing.sweep_extremes import extremes

    sw = Sweep(MODEL, ["flapping.frequency_ratio=0.1:0.5:3"], sets=tuple(TINY), t_end=1.0)
    ds = SweepStore("unused.zarr", sw).template()
    ds["status"][:] = ["ok", "failed", "ok"]
    ds["peak_torque"][:] = [1.0, 99.0, 3.0]  # the failed point's number is not an answer
    table = extremes(ds)
    assert table["peak_torque"]["max"] == {"value": 3.0, "at": {"frequency_ratio": 0.5}}
    assert table["peak_torque"]["min"] == {"value": 1.0, "at": {"frequency_ratio": 0.1}}
    assert table["mean_power"]["max"] is None and table["mean_power"]["min"] is None
    assert [float(v) for v in ds.frequency_ratio.values][1] == 0.30000000000000004
    ds["status"][:] = "ok"
    assert extremes(ds)["peak_torque"]["max"]["at"] == {"frequency_ratio": 0.3}  # rounded


def test_extremes_answer_which_frequency_maximises_thrust_and_efficiency():
    from flexwing.sweep import Sweep, SweepStore
    from flexwing.sweep_extremes import extremes, outputs

    sw = Sweep(MODEL, ["flapping.frequency_ratio=0.2,0.4,0.6"], t_end=1.0,
               sets=(*TINY, "aero.model=strip", "aero.forward_speed=8"))
    ds = SweepStore("unused.zarr", sw).template()
    assert {"mean_thrust", "propulsive_efficiency", "mean_lift"} <= set(outputs(ds))
    ds["status"][:] = "ok"
    ds["mean_thrust"][:] = [0.1, 0.5, 0.3]
    ds["propulsive_efficiency"][:] = [0.4, 0.2, np.nan]  # undefined at the last point
    table = extremes(ds)
    assert table["mean_thrust"]["max"]["at"] == {"frequency_ratio": 0.4}
    assert table["propulsive_efficiency"]["max"] == {"value": 0.4,
                                                     "at": {"frequency_ratio": 0.2}}
    assert table["propulsive_efficiency"]["units"] == "1"


@pytest.mark.parametrize("kind", ["resonance", "map"])
def test_plot_var_draws_any_stored_output(store, kind, tmp_path):
    out, _ = store
    png = tmp_path / f"{kind}.png"
    code, stdout, stderr = invoke("plot", out, "--kind", kind, "--var", "mean_power",
                                  "--out", png)
    assert code == 0, stderr
    assert png.stat().st_size > 10_000


def test_plot_var_unknown_name_lists_the_outputs(store):
    out, _ = store
    code, _, stderr = invoke("plot", out, "--kind", "resonance", "--var", "thrust")
    assert code == 2
    assert "--var 'thrust'" in stderr and "allowed: tip_peak_to_peak" in stderr
    assert "phase_lag" in stderr
    code, _, stderr = invoke("plot", out, "--kind", "steady", "--var", "mean_power")
    assert code == 2 and "--var" in stderr


def _drawn(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig.set_dpi(150)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def test_resonance_plot_is_legible(tmp_path):
    """The title fits the figure; no mode label covers a data point or the curve; a mode
    beyond the axis is a legend entry, not a note over the curve."""
    from flexwing.plots.sweep import resonance_figure
    from flexwing.sweep import Sweep, SweepStore

    long_sets = (*TINY, "simulation.rtol=1e-5", "simulation.output_interval=0.004",
                 "section.inertia=7.9e-10", "material.density=2800", "simulation.strain_limit=0.02")
    sw = Sweep(MODEL, ["flapping.frequency_ratio=0.2:1.0:9"], sets=long_sets, t_end=1.0)
    ds = SweepStore(tmp_path / "s.zarr", sw).template()
    ds["status"][:] = "ok"
    x = ds.frequency_ratio.values
    ds["tip_peak_to_peak"][:] = 0.3 / np.abs(1 - x**2 + 0.05j)  # a resonance peak at f1
    ds["rigid_tip_peak_to_peak"][:] = 0.3
    ds["f1_hz"][:], ds["f2_hz"][:] = 5.22, 32.7
    fig = resonance_figure(ds)
    renderer = _drawn(fig)
    title = fig._suptitle.get_window_extent(renderer)
    assert title.x0 >= 0 and title.x1 <= fig.bbox.width, (title, fig.bbox.width)
    ax = fig.axes[0]
    labels = [t for t in ax.texts if t.get_text()]
    assert [t.get_text() for t in labels] == ["$f_1$ = 5.22 Hz"]  # f2 is beyond the axis
    (points,) = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
    xy = ax.transData.transform(np.column_stack([points.get_xdata(), points.get_ydata()]))
    t = np.linspace(0, 1, 200)
    dense = np.concatenate([a + np.outer(t, b - a) for a, b in zip(xy[:-1], xy[1:])])
    box = labels[0].get_window_extent(renderer)
    assert not any(box.contains(px, py) for px, py in dense)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any(s.startswith("$f_2$ = 32.70 Hz") and "beyond the axis" in s for s in legend)


# --- items 2 and 3: what run prints --------------------------------------------------------


def test_run_prints_the_air_numbers_and_the_dissipated_energy():
    args = ["run", MODEL, *sets(*TINY, *DAMPED, "aero.model=strip", "aero.strips=6",
                                "aero.forward_speed=8", "aero.twist_root_deg=4"),
            "--t-end", 2.2]
    code, stdout, stderr = invoke(*args)
    assert code == 0, stderr
    code, js, _ = invoke(*args, "--json")
    summary = parsed(js)
    air = next(ln for ln in stdout.splitlines() if ln.strip().startswith("air:"))
    for key, shown in (("mean_lift", "mean lift"), ("mean_thrust", "mean thrust"),
                       ("mean_actuator_power", "mean positive actuator power"),
                       ("propulsive_efficiency", "propulsive efficiency")):
        assert f"{shown} {summary[key]:.4g}" in air, (key, air)
    assert f"dissipated energy {summary['energy_dissipated']:.4g} J" in stdout
    _, plain, _ = invoke("run", MODEL, *sets(*TINY), "--t-end", 0.5)
    assert "air:" not in plain and "dissipated" not in plain


def test_run_prints_f_F_and_the_f1_of_the_wing_being_run(tmp_path):
    from flexwing.modal import first_bending_frequency

    toml = tmp_path / "tip.toml"
    toml.write_text('name = "tip"\n[mesh]\nelements = 3\n[flapping]\nfrequency_ratio = 0.2\n'
                    "[[point_masses]]\nposition = 1.0\nmass = 0.05\n")
    f1 = first_bending_frequency(fw.load_config(str(toml)).wing_model())
    bare = first_bending_frequency(fw.load_config(MODEL, ["mesh.elements=3"]).wing_model())
    assert f1 < 0.9 * bare  # the tip mass lowers f1, and so f_F
    code, stdout, stderr = invoke("run", toml, "--t-end", 0.3)
    assert code == 0, stderr
    first = stdout.splitlines()[0]
    assert first == (f"tip: f_F = {0.2 * f1:.4f} Hz = 0.2 x f1, f1 = {f1:.4f} Hz (this wing "
                     "with its 1 point mass, n_e = 3)")
    code, stdout, _ = invoke("run", MODEL, *sets("mesh.elements=3",
                                                 "flapping.frequency_hz=1.5"), "--t-end", 0.3)
    assert stdout.splitlines()[0].startswith("model-1: f_F = 1.5000 Hz, f1 = ")


# --- item 4: CRF at resonance unless told otherwise ---------------------------------------

CRF = ["flapping.strategy=CRF", "flapping.target_tip_amplitude=0.05", *DAMPED]


def test_crf_defaults_to_f1_with_phase_tracking():
    from flexwing.modal import first_bending_frequency

    cfg = fw.load_config(MODEL, CRF + ["flapping.cycles=4"])
    f1 = first_bending_frequency(cfg.wing_model())
    assert cfg.flapping.frequency_ratio is None  # the preset's 0.2 is dropped
    assert cfg.flapping_frequency() == pytest.approx(f1, rel=1e-12)
    assert cfg.servo().frequency_tracking == "phase"
    given = fw.load_config(MODEL, CRF + ["flapping.cycles=4", "flapping.frequency_ratio=0.9"])
    assert given.flapping_frequency() == pytest.approx(0.9 * f1, rel=1e-12)
    assert given.servo().frequency_tracking == "none"
    fixed = fw.load_config(MODEL, CRF + ["flapping.cycles=4", "flapping.frequency_tracking=none"])
    assert fixed.servo().frequency_tracking == "none" and fixed.flapping_frequency() == \
        pytest.approx(f1, rel=1e-12)
    both = {"flapping": {"strategy": "CRF", "target_tip_amplitude": 0.05, "cycles": 4,
                         "frequency_ratio": 1.0, "frequency_hz": 5.0},
            "damping": {"model": "rayleigh", "ratio": 0.02}}
    with pytest.raises(fw.ConfigError, match="exactly one of flapping.frequency_ratio"):
        fw.load_config(both)
    del both["flapping"]["frequency_ratio"], both["flapping"]["frequency_hz"]
    assert fw.load_config(both).servo().frequency_tracking == "phase"  # a file without one


def test_crf_run_says_where_it_started_and_its_bar_reaches_the_end():
    from flexwing.resonance import controlled_resonance

    calls = []
    cfg = fw.load_config(MODEL, CRF + ["mesh.elements=3", "simulation.t_end=1.9"])
    ds = controlled_resonance(cfg, progress=lambda done, total: calls.append((done, total)))
    assert calls[-1][0] == calls[-1][1] == pytest.approx(float(ds.attrs["t_end"]))
    assert calls[0][1] > calls[-1][1]  # the nominal end was not reached: the bar follows
    code, stdout, stderr = invoke("run", MODEL, *sets(*CRF, "mesh.elements=3"), "--t-end", 1.9)
    assert code == 0, stderr
    assert "CRF's default" in stdout.splitlines()[0]
    assert "frequency tracking phase" in stdout.splitlines()[0]


def test_progress_bar_takes_the_total_of_each_call():
    from flexwing.cli import Progress

    bar = Progress("run", delay=0.0)
    try:
        bar(1.0, 4.0)
        bar(3.8, 3.8)
        task = bar.bar.tasks[0]
        assert task.total == 3.8 and task.completed == 3.8 and task.finished
    finally:
        bar.close()


# --- item 6: plot kinds, nearest key, command summaries ------------------------------------


def test_plot_help_lists_every_kind():
    from flexwing.plots import PLOT_KINDS

    code, stdout, _ = invoke("plot", "--help")
    assert code == 0
    for kind in PLOT_KINDS:
        assert any(ln.split()[:1] == [kind] for ln in stdout.splitlines()), kind
    assert max(map(len, stdout.splitlines())) <= 80


@pytest.mark.parametrize("key,hint", [
    ("aero.speed=8", "did you mean 'aero.forward_speed'?"),
    ("mesh.elemnts=4", "did you mean 'mesh.elements'?"),
    ("aeroo.model=strip", "did you mean 'aero'?"),
    ("aero.zzzz=1", "allowed: aero.model, aero.air_density"),
])
def test_unknown_key_suggests_the_nearest(key, hint):
    code, _, stderr = invoke("run", MODEL, "--set", key)
    assert code == 2
    assert stderr.startswith("flexwing: error:") and hint in stderr, stderr


def _section_keys() -> list[str]:
    from flexwing.config import Config
    from flexwing.config.errors import _section

    return [f"{name}.{key}" for name, info in Config.model_fields.items()
            if name != "point_masses" and _section(info.annotation) is not None
            for key in _section(info.annotation).model_fields]


def test_every_key_with_a_typo_gets_itself_suggested():
    keys = _section_keys()
    assert "aero.forward_speed" in keys and "flapping.frequency_ratio" in keys
    for key in keys:
        with pytest.raises(fw.ConfigError, match=f"did you mean '{key}'\\?"):
            fw.load_config(MODEL, [f"{key}x=1"])


def test_vary_unknown_key_suggests_the_nearest(tmp_path):
    code, _, stderr = invoke("sweep", MODEL, "--vary", "aero.speed=4,8", "--out",
                             tmp_path / "s.zarr")
    assert code == 2 and "did you mean aero.forward_speed?" in stderr


def test_command_summaries_are_whole():
    code, stdout, _ = invoke("--help")
    lines = stdout.split("Commands:")[1].strip().splitlines()
    assert len(lines) == len(main.commands)
    for line in lines:
        name, summary = line.split(None, 1)
        assert summary == main.commands[name].short_help, line
        assert summary.endswith(".") and not summary.endswith(("(Eq.", "Figs.")), line


# --- item 7: the paper model's axial modes -------------------------------------------------


def test_modes_explains_the_paper_models_slope_modes():
    code, stdout, _ = invoke("modes", MODEL)
    assert code == 0
    axial = " ".join(stdout[stdout.index("axial:"):].split())
    assert axial.startswith("axial: 419.3 Hz*, 526.5 Hz* (a clamped bar: 1010, 3031 Hz)")
    assert "98 %, 95 %" in axial and "slopes' axial components x'" in axial
    code, js, _ = invoke("modes", MODEL, "--json")
    shares = parsed(js)["axial_slope_shares"]
    assert shares[0] > 0.95 and shares[1] > 0.9
    code, stdout, _ = invoke("modes", MODEL, "--set", "simulation.elastic=exact")
    assert "axial: 1034.6 Hz, 3103.5 Hz (a clamped bar" in stdout and "*" not in stdout
    code, js, _ = invoke("modes", MODEL, "--set", "simulation.elastic=exact", "--json")
    assert max(parsed(js)["axial_slope_shares"][:2]) < 0.01


def test_bar_axial_frequencies():
    from flexwing.modal import bar_axial_frequencies

    wing = fw.load_config(MODEL).wing_model()
    c = math.sqrt(71.7e9 / 2810.0)
    np.testing.assert_allclose(bar_axial_frequencies(wing, 2), [c / 5.0, 3 * c / 5.0])


# --- item 9: strict JSON -------------------------------------------------------------------


def test_echo_json_prints_null_for_undefined_numbers(capsys):
    from flexwing.cli import echo_json

    echo_json({"a": float("nan"), "b": [np.float64("inf"), 1.5], "c": {"d": np.nan}, "e": "x"})
    assert capsys.readouterr().out.strip() == \
        '{"a": null, "b": [null, 1.5], "c": {"d": null}, "e": "x"}'


_NUMBERS = st.one_of(st.floats(), st.integers(), st.text(max_size=3), st.none(), st.booleans())
_TREES = st.recursive(_NUMBERS, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=3), inner, max_size=4)),
    max_leaves=12)


@settings(max_examples=200, deadline=None)
@given(_TREES)
def test_strict_json_of_any_summary_parses_and_keeps_the_finite_numbers(tree):
    from flexwing.cli import strict_json

    def same(a, b):
        if isinstance(a, float):
            return b is None if not math.isfinite(a) else b == a
        if isinstance(a, (list, tuple)):
            return len(a) == len(b) and all(map(same, a, b))
        if isinstance(a, dict):
            return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
        return a == b

    assert same(tree, strict_json_parse(strict_json(tree)))


def strict_json_parse(text: str):
    def refuse(name):
        raise ValueError(f"not strict JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_run_json_is_strict_when_a_metric_is_undefined():
    """A run with air shorter than one flapping cycle has no air means: null, not NaN."""
    code, stdout, stderr = invoke(
        "run", MODEL, *sets(*TINY, "aero.model=strip", "aero.strips=6", "aero.forward_speed=8"),
        "--t-end", 0.3, "--json")
    assert code == 0, stderr
    assert "NaN" not in stdout
    summary = parsed(stdout)
    for key in ("mean_lift", "mean_thrust", "mean_actuator_power", "propulsive_efficiency"):
        assert key in summary and summary[key] is None, key
    code, text, _ = invoke(
        "run", MODEL, *sets(*TINY, "aero.model=strip", "aero.strips=6", "aero.forward_speed=8"),
        "--t-end", 0.3)
    assert "mean lift undefined" in text
