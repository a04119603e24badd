"""Run the ```python blocks of a page at build time; a block that raises fails the build.

A page opts in with ``execute: true`` in its front matter. Its blocks run in order in one
namespace, in a fresh temporary working directory (files they write go there; on a page with
``flexwing: cli-output`` lines, the directory those command lines ran in, so that a block can
read what a command wrote), each with its printed output shown right below it. A block fenced as ```python {.no-run} is shown only.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import tempfile
import time
import traceback

from mdutil import fence

BLOCK = re.compile(r"^(?P<fence>```+)python(?P<attrs>[^\n]*)\n(?P<code>.*?)^(?P=fence)[ \t]*$",
                   re.M | re.S)


class ExampleError(RuntimeError):
    """An example of the documentation raised: the build fails with its traceback."""


def run_page(markdown: str, where: str, workdir: str | None = None) -> tuple[str, float]:
    """The page with each block's output after it, and the seconds it took; the blocks run in
    ``workdir`` (default: a temporary directory of their own)."""
    namespace: dict = {"__name__": "__docs__"}
    out: list[str] = []
    pos = 0
    start = time.perf_counter()
    here = os.getcwd()
    with contextlib.ExitStack() as stack:
        tmp = workdir or stack.enter_context(tempfile.TemporaryDirectory(prefix="flexwing-docs-"))
        os.chdir(tmp)
        try:
            for number, m in enumerate(BLOCK.finditer(markdown), 1):
                out.append(markdown[pos:m.end()])
                pos = m.end()
                if "no-run" in m.group("attrs"):
                    continue
                buf = io.StringIO()
                try:
                    with contextlib.redirect_stdout(buf):
                        exec(compile(m.group("code"), f"{where} (block {number})", "exec"),
                             namespace)
                except Exception as exc:  # noqa: BLE001 - reported whole, the build stops
                    tb = "".join(traceback.format_exception(exc))
                    raise ExampleError(f"{where}: example block {number} raised:\n{tb}") from None
                text = buf.getvalue()
                if text.strip():
                    out.append("\n\n" + fence(text, "text", title="output"))
        finally:
            os.chdir(here)
    out.append(markdown[pos:])
    return "".join(out), time.perf_counter() - start
