"""``flexwing reproduce``, ``plot`` and ``animate``: files of the right type, a report that parses
and references every figure, and the headline numbers against the paper's printed values."""

from __future__ import annotations

import html
import json
import math
import re
import shutil
import xml.etree.ElementTree as ET
from html.parser import HTMLParser

import pytest
from click.testing import CliRunner

import flexwing as fw
from flexwing.cli import main
from flexwing.reproduce import PAPER, comparison_rows, frequencies, parse_models, run_models

PNG = b"\x89PNG\r\n\x1a\n"
VOID = {"meta", "img", "br", "hr", "link", "input", "wbr", "col", "source"}


class TagChecker(HTMLParser):
    """Collects the tags and checks that every non-void element is closed in order."""

    def __init__(self):
        super().__init__()
        self.stack, self.errors, self.imgs, self.links, self.text = [], [], [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.imgs.append(a)
        if tag == "a":
            self.links.append(a.get("href"))
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        if tag == "img":
            self.imgs.append(dict(attrs))

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"unexpected </{tag}> (open: {self.stack[-3:]})")
        else:
            self.stack.pop()

    def handle_data(self, data):
        self.text.append(data)


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    """A reduced reproduction: Models 1 and R, published stiffness, t_end = 1.6 s."""
    out = tmp_path_factory.mktemp("repro")
    result = CliRunner().invoke(main, ["reproduce", "--out", str(out), "--models", "1,R",
                                       "--variant", "published", "--t-end", "1.6", "--no-runs",
                                       "--docs", str(out / "docs")])
    assert result.exit_code == 0, result.output
    return out, result.output


@pytest.mark.slow
def test_reduced_reproduce_writes_figures_summary_and_report(reduced):
    out, _ = reduced
    summary = json.loads((out / "summary.json").read_text())
    assert summary["models"] == ["1", "R"] and summary["variants"] == ["published"]
    assert summary["common_overrides"] == ["simulation.t_end=1.6"]
    names = {f["name"] for f in summary["figures"]}
    assert names == {"fig3_published", "fig4_published", "fig5_published", "fig6_published"}
    for fig in summary["figures"]:
        files = fig["files"]
        assert any(f.endswith(".png") for f in files) and any(f.endswith(".svg") for f in files)
        for f in files:
            data = (out / f).read_bytes()
            if f.endswith(".png"):
                assert data.startswith(PNG), f
            else:
                root = ET.fromstring(data)
                assert root.tag.endswith("svg"), f
    quantities = [r["quantity"] for r in summary["rows"]]
    for needle in ("f1", "f2", "f3", "Model 1: maximum tip height", "Rigid wing", "Model R"):
        assert any(q.startswith(needle) for q in quantities), needle
    assert (out / "comparison.md").read_text().startswith("| quantity | paper |")
    # --docs: the generated page references every published figure it copied
    page = (out / "docs" / "reproduction.md").read_text()
    for name in names:
        assert f"(figures/{name}.png)" in page
        assert (out / "docs" / "figures" / f"{name}.png").read_bytes().startswith(PNG)
    assert "| quantity | paper |" in page and "## Verdict" in page
    assert "(findings.md)" in page
    findings = (out / "docs" / "findings.md").read_text()
    for heading in ("## The stiffness of Table 1", "## Model R with the paper's force model",
                    "## Errata followed"):
        assert heading in findings
    assert "5.12e-10" in findings and "8.0e-10" in findings
    assert summary["command"] == ("flexwing reproduce --out " + str(out) + " --models 1,R "
                                  "--variant published --no-runs --t-end 1.6 --docs "
                                  + str(out / "docs"))


def test_user_facing_text_stands_on_its_own(reduced):
    """No reference to notes the reader does not have; facts such as the integrator are the
    code's and the run's, not typed into the prose."""
    import flexwing as fw

    out, _ = reduced
    summary = json.loads((out / "summary.json").read_text())
    texts = {name: (out / name).read_text(encoding="utf-8") for name in
             ("report.html", "reproduction.md", "findings.md", "comparison.md")}
    default = fw.Config().simulation.integrator
    for name, text in texts.items():
        assert "PAPER_NOTES" not in text and "finding 7" not in text, name
    used = {r["metrics"]["integrator"].split()[0] for r in summary["runs"] if r["status"] == "ok"}
    body = html.unescape(texts["report.html"])
    assert f"flexwing's default is {default}" in body
    for name in used:
        assert name in body
    if "sdirk4" not in used and default != "sdirk4":
        assert "adaptive SDIRK4" not in body


def test_report_opens_with_the_verdict_and_folds_the_details(reduced):
    out, _ = reduced
    text = (out / "report.html").read_text(encoding="utf-8")
    verdict, figures, details = (text.index('<section id="verdict">'),
                                 text.index('<section id="figures">'),
                                 text.index('<section id="details">'))
    assert verdict < figures < details
    head = text[verdict:figures]
    assert 'class="headline"' in head and "✓ agrees" in head
    for printed in ("5.222 Hz", "0.804 m", "0.760 m", "5.69 %"):
        assert printed in head, printed
    assert text[details:].count("<details>") >= 5  # runs, statistics, explanations: folded
    summary = json.loads((out / "summary.json").read_text())
    assert summary["report_bytes"] == (out / "report.html").stat().st_size < 2_000_000
    assert summary["verdict"]["published"]["passed"] == summary["verdict"]["published"]["checked"]


def test_every_published_number_has_unit_source_and_tolerance():
    from flexwing.reproduce.paper import PUBLISHED, TABLE1

    for key, pub in PUBLISHED.items():
        assert pub.key == key and pub.source and pub.text, key
        if pub.headline:
            assert pub.tolerance is not None, key
            assert pub.tolerance.passes(pub.value, pub.value) is True, key
        if isinstance(pub.value, float):
            assert pub.unit, key
    assert TABLE1["inertia"].value == 5.12e-10 and TABLE1["inertia"].unit == "m^4"
    tip = PUBLISHED["tip1"].tolerance
    assert tip.passes(0.804 * 1.004, 0.804) and not tip.passes(0.804 * 1.006, 0.804)
    assert PUBLISHED["inc1"].tolerance.difference(6.19, 5.69) == "+0.50 pp"


@pytest.mark.parametrize("variant", ["published", "printed"])
def test_presets_are_tables_1_and_2(variant):
    """The presets carry what the data module says the paper prints (only I differs)."""
    from flexwing.reproduce.paper import PUBLISHED_STIFFNESS_INERTIA, TABLE1, TABLE2
    from flexwing.reproduce.runs import preset_name

    for model, row in TABLE2.items():
        cfg = fw.load_config(preset_name(model, variant))
        fl = cfg.flapping
        assert fl.strategy == row["strategy"] and cfg.mesh.elements == row["elements"], model
        assert fl.amplitude_deg == row["amplitude_deg"], model
        assert fl.frequency_ratio == row["frequency_ratio"], model
        if row["strategy"] == "SHF":
            assert (fl.ramp_start, fl.ramp_end) == (row["a"], row["b"]), model
        if row["strategy"] == "RF":
            assert (fl.ramp_start, fl.stop_start) == row["a"], model
            assert (fl.ramp_end, fl.stop_end) == row["b"], model
        assert cfg.wing.inner_length == TABLE1["inner_length"].value
        assert cfg.wing.outer_length == TABLE1["outer_length"].value
        assert cfg.section.area == TABLE1["area"].value
        assert cfg.material.density == TABLE1["density"].value
        assert cfg.material.youngs_modulus == TABLE1["youngs_modulus"].value
        inertia = TABLE1["inertia"].value if variant == "printed" else PUBLISHED_STIFFNESS_INERTIA
        assert cfg.section.inertia == inertia


def test_templates_are_package_data():
    from flexwing.reproduce.report import template

    for name in ("report.html", "reproduction.md", "findings.md"):
        assert "$" in template(name).template, name


def test_report_parses_and_references_every_figure(reduced):
    out, _ = reduced
    text = (out / "report.html").read_text(encoding="utf-8")
    checker = TagChecker()
    checker.feed(text)
    checker.close()
    assert not checker.errors, checker.errors[:5]
    assert checker.stack == [], checker.stack
    summary = json.loads((out / "summary.json").read_text())
    embedded = [i for i in checker.imgs if i.get("src", "").startswith("data:image/png;base64,")]
    assert len(embedded) == len(summary["figures"])  # self-contained: every figure embedded
    on_disk = sorted(p.name for p in out.iterdir() if p.suffix in (".png", ".svg"))
    assert on_disk
    for name in on_disk:
        assert name in checker.links, f"report.html does not reference {name}"
    body = " ".join(checker.text)
    assert "stiffness" in body and "5.12e-10" in body and "8.0e-10" in body
    # a run that stopped is reported as such, never silently replaced
    for run in summary["runs"]:
        if run["status"] != "ok":
            assert f"diverged at t = {run['divergence']['time_s']:.3f} s" in body
            bounded = [r for r in summary["runs"] if r["model"] == run["model"]
                       and r["variant"] == run["variant"] and r["status"] == "ok"]
            if bounded:  # the figures then use a labelled alternative
                assert sum(r["used_for_figures"] for r in bounded) == 1
                assert "the figures use the alternative" in body


def test_headline_numbers_agree_with_the_paper():
    """Full-length published-stiffness Models 1 and 2: tip maxima within 0.5 % of the paper."""
    runs = run_models(["1", "2"], ["published"], log=lambda s: None)
    freqs = frequencies(["published"])
    rows = {r["quantity"]: r for r in comparison_rows(runs, freqs, ["published"])}
    tip1 = rows["Model 1: maximum tip height (after the ramp)"]["published"]
    tip2 = rows["Model 2: maximum tip height (after the ramp)"]["published"]
    assert tip1 == pytest.approx(PAPER["tip1"], rel=5e-3)
    assert tip2 == pytest.approx(PAPER["tip2"], rel=5e-3)
    assert PAPER["tip1"] == 0.804 and PAPER["tip2"] == 1.163  # the printed values, not ours
    rigid = rows["Rigid wing: maximum tip height, (L_i+L_o) sin a_F"]["published"]
    assert rigid == pytest.approx(1.8 * math.sin(math.radians(25)), rel=1e-4)
    f1 = rows["f1, bending mode 1 (Eq. 31, n_e = 12)"]["published"]
    assert f1 == pytest.approx(5.222, rel=2e-4)
    for row in rows.values():  # every headline number agrees within its tolerance
        if row["headline"]:
            assert row["pass_published"] is True, row["quantity"]


def test_printed_stiffness_frequencies_are_euler_bernoulli():
    """The stiffness finding: I = 5.12e-10 gives the analytical cantilever values, 20 % below
    the paper's."""
    fr = frequencies(["printed", "published"])
    for got, eb in zip(fr["printed"]["ancf_hz"], fr["printed"]["euler_bernoulli_hz"]):
        assert got == pytest.approx(eb, rel=2e-3)
    ratio = fr["published"]["ancf_hz"][0] / fr["printed"]["ancf_hz"][0]
    assert ratio == pytest.approx(math.sqrt(8.0 / 5.12), rel=1e-6)


def test_parse_models():
    assert parse_models("R,0, 3") == ["0", "R", "3"]
    assert parse_models("model-1,r") == ["1", "R"]
    with pytest.raises(ValueError):
        parse_models("4")


def test_bad_models_exit_2(tmp_path):
    result = CliRunner().invoke(main, ["reproduce", "--out", str(tmp_path), "--models", "7"])
    assert result.exit_code == 2
    assert "--models" in result.output


@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "m1.nc"
    fw.save(fw.simulate("model-1", overrides=["simulation.t_end=1.6"]), path)
    return path


@pytest.mark.parametrize("kind", ["timeseries", "phase", "xy", "energy"])
def test_plot_kinds_write_images(result_file, tmp_path, kind):
    out = tmp_path / f"{kind}.png"
    result = CliRunner().invoke(main, ["plot", str(result_file), "--kind", kind, "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes().startswith(PNG)


def test_plot_svg(result_file, tmp_path):
    out = tmp_path / "xy.svg"
    result = CliRunner().invoke(main, ["plot", str(result_file), "--kind", "xy", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert ET.parse(out).getroot().tag.endswith("svg")


@pytest.mark.slow
def test_animate_gif(result_file, tmp_path):
    from PIL import Image

    out = tmp_path / "wing.gif"
    result = CliRunner().invoke(main, ["animate", str(result_file), "--out", str(out),
                                       "--max-frames", "6", "--fps", "10"])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    with Image.open(out) as im:
        assert im.n_frames >= 2


def test_animate_mp4_or_a_clear_error(result_file, tmp_path):
    out = tmp_path / "wing.mp4"
    result = CliRunner().invoke(main, ["animate", str(result_file), "--out", str(out),
                                       "--max-frames", "4"])
    if shutil.which("ffmpeg"):
        assert result.exit_code == 0, result.output
        assert out.read_bytes()[4:8] == b"ftyp"
    else:
        assert result.exit_code == 2
        assert re.search("ffmpeg", result.output)


def test_tip_height_depends_on_stiffness_only_through_the_ramp():
    """At a fixed f_F/f_1 the response in normalised time is independent of EI once the smooth
    start is scaled with 1/f_1 too: printed-stiffness Models 1 and 2 with a 1.25x longer ramp
    reach the published-stiffness tip heights (why tip heights cannot decide the stiffness)."""
    from flexwing.reproduce import scaled_ramp_check

    runs = run_models(["1", "2"], ["published", "printed"], log=lambda s: None)
    checked = scaled_ramp_check(runs)
    assert set(checked) == {"1", "2"}
    for scaled, published in checked.values():
        assert scaled == pytest.approx(published, rel=1e-3)
