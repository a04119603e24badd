"""The configuration reference, generated from the pydantic schema of :class:`flexwing.Config`.

Every key of every section (and of the flapping programs' terms and factors) with its type,
default, bounds and description, read from the models' fields: a key added to the schema
appears here at the next build, and one removed disappears.
"""

from __future__ import annotations

import math
import types
import typing
from typing import Annotated, Literal, Union

import annotated_types as at
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from mdutil import cell, code, doc, table


def _strip(tp):
    """(base type, constraints) of an annotation: Annotated layers and Optional removed."""
    meta: list = []
    optional = False
    while True:
        origin = typing.get_origin(tp)
        if origin is Annotated:
            args = typing.get_args(tp)
            tp = args[0]
            for m in args[1:]:
                meta.extend(m.metadata if isinstance(m, FieldInfo) else [m])
        elif origin in (Union, types.UnionType):
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            optional = optional or len(args) < len(typing.get_args(tp))
            if len(args) == 1:
                tp = args[0]
            else:
                return tp, meta, optional
        else:
            return tp, meta, optional


def type_name(tp) -> str:
    tp, _, _ = _strip(tp)
    origin = typing.get_origin(tp)
    if origin is Literal:
        return "one of " + ", ".join(code(f'"{v}"') for v in typing.get_args(tp))
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            inner = args[0]
            base, _, _ = _strip(inner)
            if isinstance(base, type) and issubclass(base, BaseModel):
                return "array of tables"
            if typing.get_origin(base) in (Union, types.UnionType):
                return "array of inline tables"
            return f"array of {type_name(inner)}"
        return "[" + ", ".join(type_name(a) for a in args) + "]"
    if origin in (Union, types.UnionType):
        return " or ".join(type_name(a) for a in typing.get_args(tp))
    if tp is float:
        return "number"
    if tp is int:
        return "integer"
    if tp is str:
        return "string"
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return "table"
    return str(tp)


def bounds(field: FieldInfo) -> str:
    """``> 0, finite`` from the field's constraints and those of its annotation."""
    meta = list(field.metadata)
    tp = field.annotation
    _, inner, _ = _strip(tp)
    meta.extend(inner)
    if typing.get_origin(_strip(tp)[0]) is tuple:  # e.g. the direction: its items' bounds
        for a in typing.get_args(_strip(tp)[0]):
            if a is not Ellipsis:
                meta.extend(_strip(a)[1])
    out: list[str] = []
    finite = False
    for m in meta:
        if isinstance(m, at.Gt):
            out.append(f"> {m.gt:g}")
        elif isinstance(m, at.Ge):
            out.append(f">= {m.ge:g}")
        elif isinstance(m, at.Lt):
            out.append(f"< {m.lt:g}")
        elif isinstance(m, at.Le):
            out.append(f"<= {m.le:g}")
        elif type(m).__name__ == "AllowInfNan" and not m.allow_inf_nan:
            finite = True
    out = sorted(dict.fromkeys(out), key=lambda b: b[0] == "<")
    if finite and not out:
        out.append("finite")
    return ", ".join(out)


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float):
        if not math.isfinite(v):
            return str(v)
        text = repr(v)
        mantissa, _, exponent = f"{v:.15e}".partition("e")
        short = f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
        return short if float(short) == v and len(short) + 2 < len(text) else text
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(v)


def default(field: FieldInfo) -> str:
    if field.default is PydanticUndefined and field.default_factory is None:
        return "**required**"
    value = field.get_default(call_default_factory=True)
    if value is None:
        return "not set"
    if isinstance(value, BaseModel):
        return "see below"
    if value == ():
        return "none"
    return code(_toml(value))


def rows(model: type[BaseModel], notes: dict[str, str] | None = None,
         section_default: BaseModel | None = None) -> list[list[str]]:
    out = []
    for name, field in model.model_fields.items():
        if isinstance(field.get_default(call_default_factory=True), BaseModel):
            continue  # a sub-section, documented on its own
        if type_name(field.annotation) == "array of tables" and model.__name__ == "Config":
            continue  # [[point_masses]]: its own section
        desc = doc(field.description or "")
        extra = (notes or {}).get(name)
        if extra:
            desc = f"{desc}{'' if desc.endswith('.') or not desc else '.'} {extra}".strip()
        dflt = default(field)
        if section_default is not None:
            effective = getattr(section_default, name)
            if effective != field.get_default(call_default_factory=True):
                dflt += f" (section omitted: {code(_toml(effective))})"
        out.append([code(name), type_name(field.annotation), dflt, bounds(field), desc])
    return out


HEAD = ["key", "type", "default", "bounds", "description"]


def _registry_notes():
    from flexwing import ElasticModel, Formulation, Integrator

    def allowed(reg):
        return "Allowed: " + ", ".join(code(f'"{k}"') for k in sorted(reg)) + "."

    return {
        "simulation": {
            "integrator": allowed(Integrator.registry) + " (see [the integrators]"
                          "(physics.md#integrators))",
            "formulation": allowed(Formulation.registry),
            "elastic": allowed(ElasticModel.registry),
        }
    }


def _flapping_notes():
    """Per [flapping] key, the strategies that use it (from the configuration's own table)."""
    import typing

    from flexwing.config import FlappingSection, strategy_keys

    strategies = typing.get_args(FlappingSection.model_fields["strategy"].annotation)
    users: dict[str, list[str]] = {}
    for strategy in strategies:
        for k in strategy_keys(strategy):
            users.setdefault(k, []).append(strategy)
    return {k: ("Strategy: " if len(v) == 1 else "Strategies: ") + ", ".join(v) + "."
            for k, v in users.items()}


def _damping_ways() -> str:
    from flexwing.config import DAMPING_WAYS

    body = [[code(f'"{model}"'), way, ", ".join(code(k) for k in keys)]
            for model, ways in DAMPING_WAYS.items() for way, keys in ways.items()]
    return ("Each damping model is set in exactly one way (one row); `frequency_hz` goes "
            "only with `ratio`:\n\n" + table(["model", "way", "keys"], body))


def reference() -> str:
    """The whole reference, one table per section, in the order of :class:`Config`."""
    from flexwing import Config
    from flexwing import programs as pg
    from flexwing.config import FlappingSection

    notes = _registry_notes()
    notes["flapping"] = _flapping_notes()
    parts: list[str] = []
    parts.append("## Top-level keys\n\n" + table(HEAD, rows(Config)))
    for name, field in Config.model_fields.items():
        tp, _, _ = _strip(field.annotation)
        value = field.get_default(call_default_factory=True)
        if isinstance(value, BaseModel):
            model = type(value)
            docstring = (model.__doc__ or "").strip()
            text = f"## `[{name}]`\n\n"
            if docstring and model.__module__.startswith("flexwing.config") and "pydantic" not in docstring:
                text += doc(docstring.split("\n\n")[0]) + "\n\n"
            text += table(HEAD, rows(model, notes.get(name), section_default=value))
            if name == "damping":
                text += "\n\n" + _damping_ways()
            if name == "flapping":
                text += "\n\n" + _flapping_programs(pg, FlappingSection)
            parts.append(text)
        elif typing.get_origin(tp) is tuple:
            (item,) = [a for a in typing.get_args(tp) if a is not Ellipsis]
            model = _strip(item)[0]
            parts.append(f"## `[[{name}]]`\n\nAn array of tables, each with:\n\n"
                         + table(HEAD, rows(model)))
    return "\n\n".join(parts)


def _flapping_programs(pg, section) -> str:
    term_field = section.model_fields["terms"]
    out = ["### `[[flapping.terms]]`",
           doc(term_field.description or "") + " (`strategy = \"composed\"`), each with:",
           table(HEAD, rows(pg.Term)),
           "### Factors",
           "A factor is an inline table whose `kind` selects one of the tables below "
           f"(allowed kinds: {', '.join(code(k) for k in pg.FACTOR_KINDS)})."]
    factor_union = typing.get_args(pg.Factor)[0]
    for model in typing.get_args(factor_union):
        kind = typing.get_args(model.model_fields["kind"].annotation)[0]
        text = (model.__doc__ or "").strip().split("\n\n")[0]
        body = [r for r in rows(model) if r[0] != code("kind")]
        out.append(f"#### `kind = \"{kind}\"`\n\n" + (doc(text) + "\n\n" if text else "")
                   + table(HEAD, body))
    return "\n\n".join(out)


def defaults_toml() -> str:
    """The default configuration as TOML (what an empty file means)."""
    from flexwing import Config

    return "```toml\n" + Config().to_toml().rstrip() + "\n```"


def presets_table() -> str:
    from flexwing import load_config, preset_names

    body = []
    for name in preset_names():
        cfg = load_config(name)
        body.append([code(name), cell(cfg.description), str(cfg.mesh.elements),
                     code(cfg.flapping.strategy), code(cfg.simulation.integrator),
                     code(cfg.simulation.elastic)])
    return table(["preset", "description", "n_e", "strategy", "integrator", "elastic"], body)


def preset_toml(name: str) -> str:
    from importlib import resources

    text = resources.files("flexwing.presets").joinpath(name + ".toml").read_text()
    return f'```toml title="{name}.toml"\n' + text.rstrip() + "\n```"
