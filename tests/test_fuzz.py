"""Bad input, fuzzed (hypothesis): the configuration schema, ``--set`` values, sweep SPECs, TOML
documents and result files. None may produce a traceback; every invalid one is refused with a
:class:`~flexwing.ConfigError` (``flexwing.ResultFileError`` for files), and on the command line
with exit code 2, one message that names the field or the value, and no file written. Random
*valid* configurations either run without a NaN in the result or fail with exit code 1 and a
reason, and extreme values that the schema allows end the same way (or with exit code 2).

The schema's keys, types and bounds are read from the pydantic models of flexwing.config, not
listed here. Everything runs in this process (the library functions and click's CliRunner).
"""

from __future__ import annotations

import atexit
import contextlib
import datetime
import gc
import io
import json
import math
import re
import shutil
import tempfile
import types
import typing
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

import flexwing as fw
from flexwing.cli import main
from flexwing.config import Config, ConfigError, load_config, parse_override
from flexwing.io import ResultFileError
from flexwing.sweep import parse_vary

BASE = "model-1"
FAST = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                       HealthCheck.data_too_large])
WORK = Path(tempfile.mkdtemp(prefix="flexwing-fuzz-"))
atexit.register(shutil.rmtree, WORK, True)


# --- the schema, read from the models ----------------------------------------------------


def _unwrap(annotation):
    """(base type, constraints dict) of a field annotation (Optional, Annotated, Literal)."""
    cons = {}
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        annotation = next(a for a in args if a is not type(None))
        return _unwrap(annotation)
    if typing.get_origin(annotation) is typing.Annotated:
        base, *meta = args
        for m in meta:
            for c in getattr(m, "metadata", [m]):
                cons.update({k: getattr(c, k) for k in ("gt", "ge", "le", "lt", "allow_inf_nan")
                             if getattr(c, k, None) is not None})
        inner, more = _unwrap(base)
        return inner, {**more, **cons}
    return annotation, cons


class Key(typing.NamedTuple):
    path: tuple  # ("mesh", "elements"), ("name",), ("point_masses", 0, "mass")
    kind: str  # float, int, str, free-str, literal, pair, section, sections
    cons: dict
    model: type | None = None

    @property
    def dotted(self) -> str:
        return ".".join(map(str, self.path))


def _key(path, info) -> Key:
    base, cons = _unwrap(info.annotation)
    for c in info.metadata:
        cons.update({k: getattr(c, k) for k in ("gt", "ge", "le", "lt", "allow_inf_nan")
                     if getattr(c, k, None) is not None})
    if isinstance(base, type) and issubclass(base, BaseModel):
        return Key(path, "section", cons, base)
    origin = typing.get_origin(base)
    if origin is typing.Literal:
        return Key(path, "literal", {"choices": typing.get_args(base)})
    if origin is tuple:
        targs = typing.get_args(base)
        if len(targs) == 2 and targs[1] is Ellipsis:
            return Key(path, "sections", {}, targs[0])
        return Key(path, "pair", {})
    if base is bool:
        return Key(path, "bool", cons)
    if base is int:
        return Key(path, "int", cons)
    if base is float:
        return Key(path, "float", cons)
    return Key(path, "str", cons)


def _valid_base() -> dict:
    data = load_config(BASE).model_dump(exclude_none=True)
    data["point_masses"] = [{"position": 0.5, "mass": 0.01}]
    return data


def schema_keys() -> list[Key]:
    """Every key of the configuration, from Config's fields (and its sections')."""
    keys = []
    for name, info in Config.model_fields.items():
        key = _key((name,), info)
        keys.append(key)
        if key.kind == "section":
            keys.extend(_key((name, sub), si) for sub, si in key.model.model_fields.items())
        elif key.kind == "sections":
            keys.extend(_key((name, 0, sub), si) for sub, si in key.model.model_fields.items())
    # a str field that takes any text (name, description) only has wrong types
    base = _valid_base()
    out = []
    for k in keys:
        if k.kind == "str":
            probe = set_value(base, k.path, "zz-not-a-name-zz")
            try:
                Config.model_validate(probe)
                k = k._replace(kind="free-str")
            except Exception:  # noqa: BLE001
                pass
        out.append(k)
    return out


def set_value(data: dict, path: tuple, value) -> dict:
    data = json.loads(json.dumps(data))  # a deep copy (the base holds JSON types only)
    node = data
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    return data


KEYS = schema_keys()
SECTIONS = [k for k in KEYS if k.kind == "section"]
FIELDS = [k for k in KEYS if k.kind not in ("section", "sections")]


def test_the_schema_is_read_from_the_models():
    dotted = {k.dotted for k in KEYS}
    assert {"mesh.elements", "flapping.amplitude_deg", "simulation.integrator", "name",
            "point_masses.0.mass", "gravity.direction"} <= dotted
    kinds = {k.dotted: k.kind for k in KEYS}
    assert kinds["mesh.elements"] == "int" and kinds["flapping.strategy"] == "literal"
    assert kinds["simulation.integrator"] == "str" and kinds["name"] == "free-str"
    assert {k.dotted: k.cons for k in KEYS}["wing.inner_center"] == {
        "ge": 0, "le": 1.0, "allow_inf_nan": False}


# --- values ------------------------------------------------------------------------------

_NUMBERLIKE = re.compile(r"\s*[-+]?(\d[\d_]*\.?\d*|\.\d+)([eE][-+]?\d+)?\s*|\s*[-+]?"
                         r"(inf|nan|infinity)\s*", re.I)
TEXT = st.text(st.characters(exclude_categories=("Cs",)), max_size=12)
WORDS = TEXT.filter(lambda s: not _NUMBERLIKE.fullmatch(s))
SCALARS = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=False, width=64), TEXT,
                    st.booleans())
TABLE = st.dictionaries(st.from_regex(r"[a-z_]{1,8}", fullmatch=True), SCALARS, max_size=3)
DATES = st.dates(datetime.date(1900, 1, 1), datetime.date(2100, 1, 1))


def wrong_type(kind: str):
    """Values of another type than ``kind`` (as TOML can write them)."""
    lists = st.lists(SCALARS, max_size=3)
    if kind in ("float", "int"):
        return st.one_of(WORDS, st.booleans(), lists, TABLE, DATES)
    if kind in ("str", "free-str", "literal"):
        return st.one_of(st.integers(), st.floats(), st.booleans(), lists, TABLE, DATES)
    if kind == "pair":
        return st.one_of(SCALARS, TABLE, st.lists(SCALARS, max_size=1),
                         st.lists(st.floats(-1, 1), min_size=3, max_size=5),
                         st.tuples(WORDS, st.floats(-1, 1)).map(list))
    if kind == "section":
        return st.one_of(SCALARS, st.lists(SCALARS, max_size=3))
    raise AssertionError(kind)


def wrong_value(key: Key):
    """Values of the right type that the schema refuses."""
    c, kind = key.cons, key.kind
    options = []
    if kind in ("float", "int"):
        if "gt" in c:
            options.append(st.floats(max_value=c["gt"], allow_nan=False, allow_infinity=False))
        if "ge" in c:
            options.append(st.floats(max_value=c["ge"], exclude_max=True, allow_nan=False,
                                     allow_infinity=False))
        if "le" in c:
            options.append(st.floats(min_value=c["le"], exclude_min=True, allow_nan=False,
                                     allow_infinity=False))
        if c.get("allow_inf_nan") is False or kind == "int":
            options.append(st.sampled_from([math.nan, math.inf, -math.inf]))
        if kind == "int":
            options.append(st.floats(allow_nan=False, allow_infinity=False).filter(
                lambda v: v != int(v)))
            options.append(st.integers(min_value=10**20, max_value=10**400))
    elif kind == "literal":
        options.append(TEXT.filter(lambda s: s not in c["choices"]))
    elif kind == "str":
        options.append(TEXT.filter(lambda s: s.strip() and s not in REGISTERED))
    elif kind == "pair":
        # not a unit vector
        options.append(st.tuples(st.floats(-3, 3), st.floats(-3, 3)).filter(
            lambda v: abs(math.hypot(*v) - 1) > 1e-3).map(list))
    return st.one_of(options) if options else st.nothing()


REGISTERED = set(fw.Integrator.registry) | {"paper", "exact", "lagrange", "eliminated"}


def cross_field():
    """Each value valid alone, the combination refused: (overrides, names one must see)."""
    f = st.floats(-1e3, 1e3)
    return st.one_of(
        st.tuples(f, f).filter(lambda ab: ab[1] <= ab[0]).map(
            lambda ab: ({"flapping.ramp_start": ab[0], "flapping.ramp_end": ab[1]}, "ramp_end")),
        st.tuples(f, f).filter(lambda ab: ab[1] <= ab[0]).map(
            lambda ab: ({"flapping.strategy": "RF", "flapping.stop_start": ab[0],
                         "flapping.stop_end": ab[1]}, "stop_end")),
        st.floats(90, 1e6).map(lambda a: ({"flapping.amplitude_deg": a}, "amplitude_deg")),
        st.floats(1e-3, 10).map(lambda h: ({"flapping.frequency_hz": h}, "frequency_hz")),
        st.floats(1e4, 1e8).map(lambda t: ({"simulation.t_end": t,
                                            "simulation.output_interval": 1e-4}, "output_interval")),
    )


def bad_case():
    """(data dict, the dotted key the message must name)."""
    base = _valid_base()

    def field_case(key: Key):
        values = st.one_of(wrong_type(key.kind), wrong_value(key)) if key.kind != "free-str" \
            else wrong_type(key.kind)
        return values.map(lambda v: (set_value(base, key.path, v), key.dotted))

    def unknown_key(key: Key):
        known = set(key.model.model_fields)
        return st.from_regex(r"[a-z][a-z_0-9]{0,10}", fullmatch=True).filter(
            lambda s: s not in known).flatmap(lambda name: SCALARS.map(
                lambda v: (set_value(base, (*key.path, name), v), f"{key.dotted}.{name}")))

    def unknown_top():
        known = set(Config.model_fields)
        return st.from_regex(r"[a-z][a-z_]{0,10}", fullmatch=True).filter(
            lambda s: s not in known).map(lambda name: ({**base, name: 1}, name))

    def combined(case):
        over, name = case
        data = base
        for k, v in over.items():
            data = set_value(data, tuple(k.split(".")), v)
        return data, name

    return st.one_of(
        st.sampled_from(FIELDS).flatmap(field_case),
        st.sampled_from(SECTIONS).flatmap(lambda k: wrong_type("section").map(
            lambda v: (set_value(base, k.path, v), k.dotted))),
        st.sampled_from(SECTIONS).flatmap(unknown_key),
        unknown_top(),
        cross_field().map(combined),
        st.one_of(SCALARS, TABLE).map(lambda v: (set_value(base, ("point_masses",), v),
                                                 "point_masses")),
    )


def toml_literal(v) -> str:
    """A TOML value (inline tables and arrays included)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) \
            else repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(v, datetime.date):
        return v.isoformat()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_literal(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_literal(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def toml_document(data: dict) -> str:
    lines = [f"{json.dumps(k)} = {toml_literal(v)}" for k, v in data.items()
             if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines.append(f"[{json.dumps(k)}]")
            lines.extend(f"{json.dumps(kk)} = {toml_literal(vv)}" for kk, vv in v.items())
    return "\n".join(lines) + "\n"


# --- the command line --------------------------------------------------------------------

RUNNER = CliRunner()


def invoke(args) -> typing.Any:
    result = RUNNER.invoke(main, [str(a) for a in args], catch_exceptions=True)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception  # a traceback: hypothesis reports it with the input
    assert "Traceback" not in result.output, result.output
    return result


def named(message: str, *names) -> bool:
    """Whether the message names one of ``names`` (as given, or as repr escapes it)."""
    return any(n in message or repr(n)[1:-1] in message if n else "''" in message
               for n in names)


def assert_user_error(result, *names):
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("flexwing: error: "), result.stderr
    assert named(lines[0], *names), (names, lines[0])


def refused(data: dict) -> str:
    with pytest.raises(ConfigError) as err:
        load_config(data)
    return str(err.value)


# --- the configuration schema ------------------------------------------------------------


@pytest.mark.slow
@settings(FAST, max_examples=1500)
@given(bad_case())
def test_schema_refuses_wrong_types_and_values(case):
    data, name = case
    message = refused(data)
    leaf = name.split(".")[-1]
    assert name in message or leaf in message, (name, message)


@settings(FAST, max_examples=150)
@given(bad_case())
def test_schema_errors_on_the_command_line(case):
    data, name = case
    try:
        text = toml_document(data)
    except TypeError:
        assume(False)
    path = WORK / "bad.toml"
    path.write_text(text, encoding="utf-8")
    out = WORK / "never.nc"
    result = invoke(["run", path, "--out", out])
    assert_user_error(result, name, name.split(".")[-1], "TOML")
    assert not out.exists()


# --- --set KEY=VALUE ---------------------------------------------------------------------

KEY_TEXT = st.one_of(st.sampled_from([k.dotted for k in FIELDS]), TEXT,
                     st.sampled_from([k.dotted for k in FIELDS]).map(lambda s: s + ".x"),
                     st.sampled_from([k.dotted for k in SECTIONS]))
VALUE_TEXT = st.one_of(TEXT, SCALARS.map(toml_literal), TABLE.map(toml_literal),
                       st.lists(SCALARS, max_size=3).map(toml_literal),
                       st.sampled_from(["", " ", "=", "nan", "inf", "-0", "1e999", "0x1f",
                                        "true", "'", '"', "[", "{", "1\nx = 2", "2000-01-01"]))
SET_ITEM = st.one_of(st.tuples(KEY_TEXT, VALUE_TEXT).map(lambda kv: f"{kv[0]}={kv[1]}"),
                     TEXT, KEY_TEXT)


def set_outcome(item: str):
    """The Config, or the ConfigError's message; anything else escapes (a bug)."""
    try:
        return load_config(BASE, [item])
    except ConfigError as exc:
        return str(exc)


@pytest.mark.slow
@settings(FAST, max_examples=1500)
@given(SET_ITEM)
def test_set_values(item):
    outcome = set_outcome(item)
    if isinstance(outcome, str):
        key = item.split("=", 1)[0].strip()
        assert named(outcome, key, item, *key.split(".")), (item, outcome)


@settings(FAST, max_examples=150)
@given(SET_ITEM)
def test_set_values_on_the_command_line(item):
    outcome = set_outcome(item)
    assume(isinstance(outcome, str))
    out = WORK / "never.nc"
    result = invoke(["run", BASE, f"--set={item}", "--out", out])
    key = item.split("=", 1)[0].strip()
    assert_user_error(result, key, item, *[p for p in key.split(".") if p])
    assert not out.exists()


def test_set_takes_one_value_only():
    # a value is one TOML value: the rest of a multi-line text is not silently dropped
    with pytest.raises(ConfigError, match="mesh.elements"):
        parse_override("mesh.elements=3\nx = 4")
    assert parse_override("simulation.integrator=sdirk4") == (["simulation", "integrator"],
                                                              "sdirk4")
    assert parse_override("flapping.amplitude_deg=15 # degrees")[1] == 15


# --- sweep SPECs -------------------------------------------------------------------------

NUMBER_TEXT = st.one_of(st.integers(-10**6, 10**6).map(str), st.floats(width=64).map(repr),
                        st.sampled_from(["1e999", "-1e999", "nan", "inf", "9" * 400, "0x10",
                                         "1_000", "", " ", "a", "2.5e-3", "true"]), TEXT)
SPEC = st.one_of(
    st.tuples(NUMBER_TEXT, NUMBER_TEXT, NUMBER_TEXT).map(":".join),
    st.tuples(NUMBER_TEXT, NUMBER_TEXT, st.integers(-5, 10**12).map(str)).map(":".join),
    st.lists(st.one_of(NUMBER_TEXT, WORDS), min_size=1, max_size=5).map(",".join),
    TEXT,
    st.lists(NUMBER_TEXT, min_size=2, max_size=5).map(":".join),
)
VARY_KEY = st.one_of(st.sampled_from([k.dotted for k in FIELDS if len(k.path) == 2]), KEY_TEXT)


@settings(FAST, max_examples=1500)
@given(VARY_KEY, SPEC)
def test_sweep_specs(key, spec):
    item = f"{key}={spec}"
    try:
        axis = parse_vary(item)
    except ConfigError as exc:
        message = str(exc)
        assert message.startswith("--vary"), message
        assert named(message, item.split("=", 1)[0].strip(), item), message
        return
    assert 1 <= len(axis.values) <= 100_000
    for v in axis.values:
        assert not (isinstance(v, float) and not math.isfinite(v)), axis


def test_sweep_spec_limits():
    with pytest.raises(ConfigError, match="count"):
        parse_vary("flapping.amplitude_deg=0:1:" + "9" * 30)
    with pytest.raises(ConfigError, match="finite"):
        parse_vary("flapping.amplitude_deg=0:" + "9" * 400 + ":3")
    with pytest.raises(ConfigError, match="finite"):
        parse_vary("flapping.amplitude_deg=1," + "9" * 400)


@settings(FAST, max_examples=100)
@given(VARY_KEY, SPEC)
def test_sweep_specs_on_the_command_line(key, spec):
    item = f"{key}={spec}"
    try:
        parse_vary(item)
        assume(False)  # a valid SPEC would run a sweep
    except ConfigError:
        pass
    out = WORK / "never.zarr"
    result = invoke(["sweep", BASE, "--vary", item, "--out", out, "--workers", "1",
                     "--no-progress"])
    assert_user_error(result, "--vary")
    assert not out.exists()


# --- TOML documents ----------------------------------------------------------------------

TOML_DATA = st.recursive(
    st.one_of(SCALARS, DATES),
    lambda inner: st.one_of(st.lists(inner, max_size=3),
                            st.dictionaries(st.one_of(st.sampled_from(
                                [k.path[-1] for k in KEYS if isinstance(k.path[-1], str)]),
                                TEXT), inner, max_size=4)),
    max_leaves=12,
)
DOCUMENT = st.dictionaries(st.one_of(st.sampled_from(list(Config.model_fields)), TEXT),
                           TOML_DATA, max_size=6)


def mutate(text: str, data) -> str:
    """Delete, insert or replace a few characters of a TOML text."""
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        op = data.draw(st.sampled_from(["del", "ins", "rep"]))
        piece = data.draw(st.sampled_from(list("=[]{}\"'#\n.,") + ["\\u", "0x", "nan"]))
        text = text[:i] + piece + text[i + 1:] if op == "rep" else (
            text[:i] + text[i + 1:] if op == "del" else text[:i] + piece + text[i:])
    return text


def toml_outcome(text: str):
    path = WORK / "doc.toml"
    path.write_text(text, encoding="utf-8")
    try:
        return load_config(path)
    except ConfigError as exc:
        return str(exc)


@settings(FAST, max_examples=600)
@given(st.data())
def test_toml_documents(data):
    kind = data.draw(st.sampled_from(["valid-toml", "preset-mutated", "random-text"]))
    if kind == "valid-toml":
        doc = data.draw(DOCUMENT)
        try:
            text = toml_document(doc)
        except TypeError:
            assume(False)
    elif kind == "preset-mutated":
        text = mutate(toml_document(_valid_base()), data)
    else:
        text = data.draw(TEXT)
    outcome = toml_outcome(text)
    if isinstance(outcome, str):
        assert outcome.startswith(str(WORK / "doc.toml")), outcome
    if data.draw(st.integers(0, 9)) == 0 and isinstance(outcome, str):
        out = WORK / "never.nc"
        result = invoke(["run", WORK / "doc.toml", "--out", out])
        assert_user_error(result, "doc.toml")
        assert not out.exists()


def test_a_file_that_is_not_utf8_or_not_there():
    path = WORK / "latin1.toml"
    path.write_bytes(b'name = "caf\xe9"\n')
    assert "not valid TOML" in toml_outcome("x = [") and "not valid TOML" in str(
        pytest.raises(ConfigError, load_config, path).value)
    assert_user_error(invoke(["run", WORK / "absent.toml"]), "absent.toml")


# --- result files ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def result_bytes():
    ds = fw.simulate(BASE, overrides=["mesh.elements=1", "simulation.t_end=0.01",
                                      "simulation.output_interval=0.002"])
    return fw.save(ds, WORK / "good.nc").read_bytes()


def file_case(data, good: bytes) -> bytes:
    kind = data.draw(st.sampled_from(["random", "hdf5-head", "truncated", "corrupted", "text"]))
    if kind == "random":
        return data.draw(st.binary(max_size=600))
    if kind == "hdf5-head":
        return b"\x89HDF\r\n\x1a\n" + data.draw(st.binary(max_size=600))
    if kind == "truncated":
        return good[: data.draw(st.integers(0, len(good) - 1))]
    if kind == "text":
        return data.draw(TEXT).encode()
    blob = bytearray(good)
    for _ in range(data.draw(st.integers(1, 8))):
        i = data.draw(st.integers(0, len(blob) - 1))
        blob[i] = data.draw(st.integers(0, 255))
    return bytes(blob)


@pytest.mark.slow
@settings(FAST, max_examples=400, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_result_files(result_bytes, data):
    blob = file_case(data, result_bytes)
    path = WORK / "fuzzed.nc"
    path.write_bytes(blob)
    noise = io.StringIO()
    with contextlib.redirect_stderr(noise):  # e.g. "Exception ignored in ... Traceback"
        try:
            ds = fw.load(path)
        except ResultFileError as exc:
            assert str(path) in str(exc) and "signature" not in str(exc), str(exc)
        else:
            assert "x" in ds and ds.sizes["time"] >= 1  # a corruption that did not matter
        gc.collect(0)
    assert noise.getvalue() == ""


@settings(FAST, max_examples=60, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_result_files_on_the_command_line(result_bytes, data):
    blob = data.draw(st.one_of(st.binary(max_size=300), st.integers(0, len(result_bytes) - 1)
                               .map(lambda n: result_bytes[:n])))
    path = WORK / "fuzzed.nc"
    path.write_bytes(blob)
    png = WORK / "never.png"
    result = invoke(["plot", path, "--kind", data.draw(st.sampled_from(["timeseries", "xy"])),
                     "--out", png])
    assert_user_error(result, "fuzzed.nc")
    assert not png.exists()


# --- valid configurations, and extreme values the schema allows --------------------------


def assert_ran_or_failed(result, out: Path) -> str:
    """Exit 0 with a result free of NaN, or 1 or 2 with one error line (a progress bar may
    precede it) and no file; returns the error line."""
    assert result.exit_code in (0, 1, 2), result.output
    if result.exit_code == 0:
        ds = fw.load(out)
        bad = [v for v in ds.data_vars if np.isnan(ds[v].values).any()]
        assert not bad, f"NaN in {bad}"
        out.unlink()
        return ""
    errors = [ln for ln in result.stderr.splitlines() if ln.startswith("flexwing: error: ")]
    assert len(errors) == 1, result.stderr
    assert "Warning" not in result.stderr, result.stderr
    assert len(errors[0]) > 40, errors[0]  # says why
    assert not out.exists()
    return errors[0]


VALID = st.fixed_dictionaries({
    "mesh": st.fixed_dictionaries({"elements": st.integers(1, 4)}),
    "flapping": st.fixed_dictionaries({
        "strategy": st.sampled_from(["HF", "SHF", "RF"]),
        "amplitude_deg": st.floats(1, 30),
        "frequency_ratio": st.floats(0.1, 2.0),
        "ramp_start": st.just(0.0), "ramp_end": st.floats(0.02, 0.2),
        "stop_start": st.floats(0.05, 0.1), "stop_end": st.floats(0.12, 0.3)}),
    "simulation": st.fixed_dictionaries({
        "t_end": st.floats(0.05, 0.12),
        "integrator": st.sampled_from(["radau5", "radau5", "sdirk4", "rk65"]),
        "formulation": st.sampled_from(["lagrange", "eliminated"]),
        "elastic": st.sampled_from(["paper", "exact"]),
        "initial_state": st.sampled_from(["straight", "static"]),
        "output_interval": st.sampled_from([1e-3, 5e-3]),
        "max_steps": st.just(200_000)}),
    "gravity": st.fixed_dictionaries({"acceleration": st.sampled_from([0.0, 9.81])}),
    "section": st.one_of(st.just({}), st.fixed_dictionaries({
        "area_tip": st.floats(2e-5, 9.6e-5), "inertia_tip": st.floats(1e-10, 8e-10)})),
    "point_masses": st.lists(st.fixed_dictionaries({"position": st.floats(0.0, 1.0),
                                                    "mass": st.floats(0.0, 0.05)}),
                             max_size=2),
})


@pytest.mark.slow
@settings(FAST, max_examples=20, suppress_health_check=list(HealthCheck))
@given(VALID)
def test_valid_configurations_run_or_fail_with_a_reason(values):
    data = _valid_base()
    for section, entries in values.items():
        data[section] = entries if section == "point_masses" else {**data[section], **entries}
    path = WORK / "valid.toml"
    path.write_text(toml_document(data), encoding="utf-8")
    load_config(path)  # valid
    out = WORK / "valid.nc"
    assert_ran_or_failed(invoke(["run", path, "--out", out]), out)


PHYSICAL = [k for k in FIELDS if k.kind == "float" and k.path[0] in (
    "wing", "section", "material", "gravity", "point_masses")]


@pytest.mark.slow
@settings(FAST, max_examples=30, suppress_health_check=list(HealthCheck))
@given(st.sampled_from(PHYSICAL), st.sampled_from([1e-300, 1e-30, 1e-12, 1e12, 1e30, 1e300]))
def test_extreme_values_the_schema_allows(key, value):
    data = set_value(_valid_base(), key.path, value)
    data["mesh"]["elements"] = 2
    data["simulation"].update(t_end=0.01, max_steps=5_000)
    path = WORK / "extreme.toml"
    path.write_text(toml_document(data), encoding="utf-8")
    out = WORK / "extreme.nc"
    result = invoke(["run", path, "--out", out])
    error = assert_ran_or_failed(result, out)
    if result.exit_code == 2:
        assert key.path[-1] in error, (key.dotted, error)
