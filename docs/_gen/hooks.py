"""MkDocs hooks of the flexwing site (``hooks:`` in mkdocs.yml).

Generated at build time, from the code and files of the repository, so that the site cannot
drift from them:

* ``<!-- flexwing: DIRECTIVE ARGS -->`` lines in the pages are replaced by generated Markdown:
  the command references (click), the configuration reference (pydantic), the registries of
  integrators, formulations and elastic models, the presets, sections of the README and of
  benchmarks/README.md, the outputs of ``flexwing`` command lines, and the convergence
  figures of the validation page (computed here, written into the site as SVG);
* ``<!-- flexwing: version -->`` may also stand inside a sentence; a directive left
  unexpanded (not on a line of its own, misspelt) fails the build rather than leave a gap;
* the ```python blocks of pages with ``execute: true`` run, their output shown (execute.py),
  in the working directory of the page's ``cli-output`` command lines;
* every ``tests/FILE.py::test_name`` cited on a page must exist;
* every command of ``flexwing`` must have its page ``cli/NAME.md``.

Any failure raises, and the build stops with the reason.
"""

from __future__ import annotations

import logging
import os
import re
import shlex
import sys
import tempfile
import time
from pathlib import Path

# one BLAS thread (the computations are small; threads only contend), and no display
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("MPLBACKEND", "Agg")

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from mkdocs.exceptions import PluginError  # noqa: E402
from mkdocs.structure.files import File  # noqa: E402

import execute  # noqa: E402
import gen_cli  # noqa: E402
import gen_config  # noqa: E402
import gen_figures  # noqa: E402
import gen_physics  # noqa: E402
import includes  # noqa: E402

log = logging.getLogger("mkdocs.hooks.flexwing")
DIRECTIVE = re.compile(r"^<!-- flexwing: (?P<name>[\w-]+)(?P<args>[^\n]*?) -->[ \t]*$", re.M)
# the one directive that may stand inside a sentence ("This is flexwing <!-- ... -->.")
INLINE = re.compile(r"<!-- flexwing: version -->")
LEFTOVER = re.compile(r"<!-- flexwing:[^\n]*?-->")
CODE = re.compile(r"^(`{3,}|~{3,}).*?^\1[ \t]*$|`[^`\n]+`", re.M | re.S)
CITED_TEST = re.compile(r"tests/(?P<file>[\w/]+\.py)::(?P<name>\w+)")

_state: dict = {}


def on_config(config):
    import matplotlib

    matplotlib.use("Agg")
    _state.clear()
    _state["timings"] = {}
    return config


def on_files(files, config):
    commands = gen_cli.commands()
    pages = {f.src_uri for f in files.documentation_pages()}
    missing = [n for n in commands if f"cli/{n}.md" not in pages]
    if missing:
        raise PluginError("flexwing commands without a page: "
                          + ", ".join(f"docs/cli/{n}.md" for n in missing))
    alien = [p for p in pages if p.startswith("cli/") and p != "cli/index.md"
             and p[4:-3] not in commands]
    if alien:
        raise PluginError(f"pages of commands that flexwing does not have: {', '.join(alien)}")
    t0 = time.perf_counter()
    try:
        figures = gen_figures.build()
    except Exception as exc:
        raise PluginError(f"the validation figures failed: {exc!r}") from exc
    _state["figures"] = figures
    _state["timings"]["figures"] = time.perf_counter() - t0
    for fig in figures.values():
        files.append(File.generated(config, fig.path, content=fig.svg))
    return files


def _directive(name: str, args: list[str], page, config, session) -> str:
    page_dir = os.path.dirname(page.file.src_uri)
    if name == "cli":
        return gen_cli.reference(*args)
    if name == "cli-commands":
        return gen_cli.commands_table()
    if name == "cli-output":
        return session().run(shlex.join(args))
    if name == "plot-kinds":
        return gen_cli.plot_kinds()
    if name == "config-reference":
        return gen_config.reference()
    if name == "config-defaults":
        return gen_config.defaults_toml()
    if name == "presets":
        return gen_config.presets_table()
    if name == "preset-toml":
        return gen_config.preset_toml(*args)
    if name == "integrators":
        return gen_physics.integrators_table()
    if name == "formulations":
        return gen_physics.formulations_table()
    if name == "elastic-models":
        return gen_physics.elastic_models_table()
    if name == "include":
        path, _, heading = " ".join(args).partition("#")
        return includes.section(path, heading, page_dir, Path(config["docs_dir"]))
    if name == "figure":
        (fig,) = args
        figure = _state["figures"][fig]
        text = gen_figures.markdown(figure)
        rel = os.path.relpath(figure.path, page_dir or ".")
        return text.replace(f"]({figure.path})", f"]({rel})")
    if name == "version":
        return _version()
    raise KeyError(f"unknown directive {name!r}")


def _version() -> str:
    import flexwing

    return flexwing.__version__


def on_page_markdown(markdown, page, config, files):
    where = f"docs/{page.file.src_uri}"
    workdir: list = []

    def session():
        if not workdir:
            workdir.append(tempfile.TemporaryDirectory(prefix="flexwing-docs-cli-"))
        return gen_cli.Session(workdir[0].name)

    def replace(m):
        args = shlex.split(m.group("args"))
        try:
            return _directive(m.group("name"), args, page, config, session)
        except Exception as exc:
            raise PluginError(f"{where}: <!-- flexwing: {m.group('name')}"
                              f"{m.group('args')} --> failed: {exc}") from exc

    t0 = time.perf_counter()
    try:
        markdown = DIRECTIVE.sub(replace, markdown)
        markdown = INLINE.sub(lambda m: _version(), markdown)
        # a directive that is not a line of its own (or is misspelt) would stay an invisible
        # HTML comment, leaving a gap in the sentence: that fails the build instead
        left = LEFTOVER.findall(CODE.sub("", markdown))
        if left:
            raise PluginError(f"{where}: directives left unexpanded (a directive other than "
                              f"`version` must be a line of its own): {', '.join(left)}")
        for m in CITED_TEST.finditer(markdown):
            path = ROOT / "tests" / m.group("file")
            if not path.exists() or not re.search(rf"^\s*def {m.group('name')}\(",
                                                  path.read_text(encoding="utf-8"), re.M):
                raise PluginError(f"{where} cites {m.group(0)}, which does not exist")
        # in a table the file is in the heading: the test's name is enough
        markdown = re.sub(r"^\|.*$", lambda row: re.sub(
            r"`tests/[\w/]+\.py::(\w+)`", r"`\1`", row.group(0)), markdown, flags=re.M)
        if page.meta.get("execute"):
            try:
                markdown, seconds = execute.run_page(
                    markdown, where, workdir=session().workdir if workdir else None)
            except execute.ExampleError as exc:
                raise PluginError(str(exc)) from None
            _state["timings"][f"examples {page.file.src_uri}"] = seconds
    finally:
        for w in workdir:
            w.cleanup()
    _state["timings"][page.file.src_uri] = time.perf_counter() - t0
    return markdown


def on_post_build(config):
    slow = sorted(_state.get("timings", {}).items(), key=lambda kv: -kv[1])[:6]
    log.info("flexwing docs, slowest generated parts: "
             + ", ".join(f"{k} {v:.1f} s" for k, v in slow))
