"""``--set KEY=VALUE`` overrides: parsed as TOML values and applied to a configuration dict."""

from __future__ import annotations

import tomllib
from typing import Any

from .errors import ConfigError
from .flapping import ALL_KEYS, strategy_keys

FREQUENCY_KEYS = ("frequency_ratio", "frequency_hz")


def parse_override(item: str) -> tuple[list[str], Any]:
    """``'flapping.amplitude_deg=15'`` -> (['flapping', 'amplitude_deg'], 15.0)."""
    if "=" not in item:
        raise ConfigError(f"--set {item!r}: expected KEY=VALUE, e.g. flapping.amplitude_deg=15")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"--set {item!r}: the key {key!r} is malformed (use section.field)")
    raw = raw.strip()
    try:
        doc = tomllib.loads(f"v = {raw}")
    except tomllib.TOMLDecodeError:
        doc = {"v": raw}  # a bare string such as exact or sdirk4
    if len(doc) != 1:  # "3\nx = 4": more than one value (the rest would be dropped)
        raise ConfigError(f"--set {item!r}: the value of {key} must be one TOML value")
    return key.split("."), doc["v"]


def apply_overrides(data: dict, overrides: list[str] | dict) -> dict:
    items = overrides.items() if isinstance(overrides, dict) else (
        parse_override(o) for o in overrides
    )
    items = [(path.split(".") if isinstance(path, str) else list(path), v) for path, v in items]
    overridden = {tuple(path) for path, _ in items}
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    for path, value in items:
        node = data
        for part in path[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"--set {'.'.join(path)}: {part!r} is not a section")
        if path == ["flapping", "strategy"] and value == "CRF" != node.get("strategy", "SHF"):
            # to CRF: the servo sets the amplitude, so the keys of the file's strategy that CRF
            # does not use go (a switch to another strategy still refuses them), and so does
            # its frequency: CRF then starts at f_1 and tracks the phase (one given by --set
            # stays)
            keep = tuple(k for k in strategy_keys(value) if k not in FREQUENCY_KEYS)
            for k in [k for k in node if k not in keep and k in ALL_KEYS
                      and ("flapping", k) not in overridden]:
                node.pop(k)  # a key of the file's strategy (one given by --set stays)
        node[path[-1]] = value
        if path[-1] in ("frequency_ratio", "frequency_hz") and len(path) == 2:
            other = "frequency_hz" if path[-1] == "frequency_ratio" else "frequency_ratio"
            node.pop(other, None)
    return data

