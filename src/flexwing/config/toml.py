"""A small TOML writer: tables and arrays of tables two levels deep, inline below."""

from __future__ import annotations


def _toml_string(v: str) -> str:
    out = []
    for ch in v:
        if ch in "\\\"":
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    return _toml_string(str(v))


def _is_table_array(v) -> bool:
    return isinstance(v, (list, tuple)) and bool(v) and all(isinstance(x, dict) for x in v)


def _toml_table(out: list[str], path: list[str], table: dict) -> None:
    """Key/values first, then sub-tables: ``[a]``, ``[a.b]``, ``[[a]]``, ``[[a.b]]``; values
    nested deeper are written inline (``factors = [{ kind = "ramp", ... }, ...]``)."""
    nested = len(path) < 2
    out.extend(f"{k} = {_toml_value(v)}" for k, v in table.items()
               if not (nested and (isinstance(v, dict) or _is_table_array(v))))
    if not nested:
        return
    for k, v in table.items():
        name = ".".join([*path, k])
        if isinstance(v, dict):
            out.append(f"\n[{name}]")
            _toml_table(out, [*path, k], v)
        elif _is_table_array(v):
            for item in v:
                out.append(f"\n[[{name}]]")
                _toml_table(out, [*path, k], item)


def dumps_toml(data: dict) -> str:
    out: list[str] = []
    _toml_table(out, [], data)
    return "\n".join(out) + "\n"
