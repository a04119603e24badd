"""The preset models (``flexwing/presets/*.toml``) and the reading of a model's source."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from .errors import ConfigError


def preset_names() -> list[str]:
    files = resources.files("flexwing.presets").iterdir()
    return sorted(p.name[:-5] for p in files if p.name.endswith(".toml"))


def read_source(source: str | Path) -> tuple[dict, str]:
    """(dict, label) from a preset name or a TOML path."""
    src = str(source)
    if src in preset_names():
        text = resources.files("flexwing.presets").joinpath(src + ".toml").read_text()
        return tomllib.loads(text), src
    path = Path(src)
    if not path.exists():
        raise ConfigError(
            f"model {src!r} is neither a preset ({', '.join(preset_names())}) nor an existing "
            "TOML file"
        )
    try:
        return tomllib.loads(path.read_text()), str(path)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read: {exc.strerror}") from None

