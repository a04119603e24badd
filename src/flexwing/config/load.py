"""Loading: a preset, a TOML file or a dict, with overrides, validated into a :class:`Config`."""

from __future__ import annotations

from pathlib import Path

from pydantic import ValidationError

from .errors import ConfigError, message
from .model import Config
from .overrides import apply_overrides
from .presets import read_source, preset_names


def validate(data: dict, label: str = "config", base_dir: str | Path | None = None) -> Config:
    """``data`` as a :class:`Config`; files it names (flapping tables) are relative to
    ``base_dir`` (default: the current directory)."""
    try:
        return Config.model_validate(data, context={"base_dir": base_dir})
    except ValidationError as exc:
        raise ConfigError(message(exc, label, Config)) from None


def load_config(source: str | Path | dict, overrides: list[str] | dict | None = None) -> Config:
    """A preset name, a TOML path or a dict, with optional overrides, validated."""
    base_dir = None  # files named in a TOML file are relative to its folder
    if isinstance(source, dict):
        data, label = source, "config"
    else:
        data, label = read_source(source)
        if str(source) not in preset_names():
            base_dir = Path(label).absolute().parent
    if overrides:
        data = apply_overrides(data, overrides)
    return validate(data, label, base_dir)

