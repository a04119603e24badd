"""Command reference pages generated from click's own description of ``flexwing.cli.main``.

The usage line, the description, every argument and option (type, default, whether it is
required or repeatable, its help) and the verbatim ``--help`` text come from the command
objects at build time: a changed option shows up at the next build.
"""

from __future__ import annotations

import json
import os
import shlex

import click
from click.testing import CliRunner

from mdutil import cell, code, fence, table


def _main() -> click.Group:
    from flexwing.cli import main

    return main


def commands() -> dict[str, click.Command]:
    return dict(sorted(_main().commands.items()))


def _context(name: str, cmd: click.Command) -> click.Context:
    parent = click.Context(_main(), info_name="flexwing")
    return click.Context(cmd, info_name=name, parent=parent)


def _unset(value) -> bool:
    """No default: None, empty, or click's own "unset" sentinel (click >= 8.3)."""
    return value is None or value == () or value == [] or type(value).__name__ == "Sentinel"


def _default(param: click.Parameter, ctx: click.Context) -> str:
    value = param.get_default(ctx, call=True)
    if isinstance(param, click.Option) and param.is_flag:
        if param.secondary_opts:
            return code(param.opts[0] if value is True else param.secondary_opts[0])
        return "on" if value is True else "off"
    if _unset(value):
        return ""
    return code(value)


def _kind(param: click.Parameter, ctx: click.Context) -> str:
    if isinstance(param, click.Option) and param.is_flag:
        return "flag"
    metavar = param.make_metavar(ctx)
    if param.multiple and metavar.endswith("..."):
        metavar = metavar[:-3]
    return code(metavar)


def options_table(name: str) -> str:
    cmd = commands()[name]
    ctx = _context(name, cmd)
    body = []
    for param in cmd.params:
        if isinstance(param, click.Argument):
            label = code(param.make_metavar(ctx))
            kind = code(param.type.name.upper())
            notes = ["argument", "required" if param.required else "optional"]
            helptext = ""
        else:
            label = ", ".join(code(o) for o in param.opts)
            if param.secondary_opts:
                label += " / " + ", ".join(code(o) for o in param.secondary_opts)
            notes = (["required"] if param.required else []) + (
                ["repeatable"] if param.multiple else [])
            helptext = param.help or ""
            kind = _kind(param, ctx)
        body.append([label, kind, _default(param, ctx), ", ".join(notes),
                     cell(helptext)])
    body.append([code("-h") + ", " + code("--help"), "flag", "", "", "show the help and exit"])
    return table(["argument / option", "value", "default", "notes", "description"],
                 body)


def help_text(name: str) -> str:
    res = CliRunner().invoke(_main(), [name, "--help"], prog_name="flexwing",
                             terminal_width=100)
    if res.exit_code != 0:
        raise RuntimeError(f"flexwing {name} --help exited with {res.exit_code}: {res.output}")
    return res.output


def reference(name: str) -> str:
    """Usage, description and option table of ``flexwing NAME``, and its ``--help``."""
    if name not in commands():
        raise KeyError(f"no command {name!r}; the commands are {', '.join(commands())}")
    cmd = commands()[name]
    ctx = _context(name, cmd)
    usage = " ".join(cmd.collect_usage_pieces(ctx))
    doc = (cmd.help or "").replace("\b\n", "")
    paras = [cell(p) for p in doc.split("\n\n") if p.strip()]
    parts = [fence(f"flexwing {name} {usage}", "text", title="usage")]
    parts += paras
    parts.append(options_table(name))
    helped = fence(help_text(name), "text")
    indented = "\n".join("    " + line if line else "" for line in helped.splitlines())
    parts.append(f'??? note "`flexwing {name} --help`"\n\n{indented}')
    return "\n\n".join(parts)


def commands_table() -> str:
    # the first paragraph of the help (click's own short help stops at the first full stop,
    # which cuts "... (Eq. 31)" short)
    body = [[f"[`flexwing {name}`]({name}.md)",
             cell((cmd.help or "").replace("\b\n", "").split("\n\n")[0])]
            for name, cmd in commands().items()]
    return table(["command", "what it does"], body)


def plot_kinds() -> str:
    from flexwing.plots import PLOT_KINDS

    body = []
    for kind, func in sorted(PLOT_KINDS.items()):
        what = "sweep store" if func.__module__.endswith(".sweep") else "run result"
        doc = (func.__doc__ or "").strip().split("\n\n")[0]
        body.append([code(kind), what, cell(doc)])
    return table(["--kind", "input", "what it draws"], body)


JSON_TOOL = ["|", "python", "-m", "json.tool"]  # a --json line, shown indented


def command_line(args: list[str], width: int = 88) -> str:
    """``$ flexwing ARGS`` as one shell command, broken before an option (with `` \\``) where
    it would be wider than ``width``: each option stays with its value, so every line of the
    block can be read and the whole pasted into a shell."""
    pipe = args[-len(JSON_TOOL):] == JSON_TOOL
    if pipe:
        args = args[:-len(JSON_TOOL)]
    words: list[str] = []
    for arg in args:
        quoted = shlex.quote(arg)
        if words and words[-1].split()[-1].startswith("-") and not arg.startswith("-") \
                and "=" not in words[-1].split()[-1]:
            words[-1] += " " + quoted  # an option's value stays with it
        else:
            words.append(quoted)
    if pipe:
        words.append(" ".join(JSON_TOOL))
    lines, line = [], "$ flexwing"
    for word in words:
        if len(line) + 1 + len(word) > width and line.strip() != "$ flexwing":
            lines.append(line + " \\")
            line = "      " + word
        else:
            line += " " + word
    return "\n".join(lines + [line])


class Session:
    """Runs ``flexwing ...`` command lines for one page in one working directory, so that a
    later command can read what an earlier one wrote (and the page's executed Python blocks,
    which run after its command lines, in the same directory).

    A line may start with ``exit=N`` (the exit status it must have; default 0) and may end
    with ``| python -m json.tool``: its ``--json`` object is then shown indented, as that
    pipe prints it."""

    def __init__(self, workdir: str):
        self.workdir = workdir

    def run(self, line: str) -> str:
        args = shlex.split(line)
        expect = 0
        if args and args[0].startswith("exit="):
            expect = int(args.pop(0)[5:])
        pipe = args[-len(JSON_TOOL):] == JSON_TOOL
        if pipe:
            del args[-len(JSON_TOOL):]
        here = os.getcwd()
        os.chdir(self.workdir)
        try:
            res = CliRunner().invoke(_main(), args, prog_name="flexwing", terminal_width=100)
        finally:
            os.chdir(here)
        if res.exit_code != expect:
            detail = res.output
            if res.exception is not None and not isinstance(res.exception, SystemExit):
                import traceback

                detail += "".join(traceback.format_exception(res.exception))
            raise RuntimeError(f"`flexwing {shlex.join(args)}` exited with {res.exit_code}, "
                               f"expected {expect}:\n{detail}")
        # stdout, and the lines flexwing itself writes to stderr (warnings, errors), not the
        # progress bar
        err = [ln for ln in (res.stderr or "").splitlines() if ln.startswith("flexwing:")]
        text = res.stdout.rstrip("\n")
        if pipe:
            text = json.dumps(json.loads(text), indent=4)  # what json.tool prints
        if err:
            text = (text + "\n" if text else "") + "\n".join(err)
        shown = command_line(args + (JSON_TOOL if pipe else []))
        return fence(f"{shown}\n{text}", "console")
