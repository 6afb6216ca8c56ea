"""Every TOML block and every ``ethogram ...`` command of the docs and READMEs is run.

The pages are read in order, one test per page, because a page's commands build on each other
(``ethogram run ... --out runs/forage`` then ``ethogram plot runs/forage``). The convention the
pages follow — HTML comments that a reader of the rendered page never sees — is documented in
``docs/testing.md`` ("The docs are tested"); in short:

* a TOML block that is a whole robot or experiment spec is validated (``ethogram validate``),
  an ``[arena]`` block is loaded as an arena; any other block needs a marker:
  ``<!-- doctest: into SPEC -->`` (a fragment, merged into SPEC and validated),
  ``<!-- doctest: excerpt SPEC -->`` (its tables must equal SPEC's) or
  ``<!-- doctest: skip REASON -->``; ``<!-- doctest: file NAME -->`` saves a block as NAME for
  the page's later blocks and commands;
* every ``$ ethogram ...`` line of a ``console`` block (every line of an ``sh`` block) runs in
  this process, in a scratch directory where the repository's top-level folders are visible;
  ``run``, ``sweep`` and ``compare`` get :data:`CAP` appended (or the page's
  ``<!-- doctest: cap ARGS -->``) so that they stay short, sweeps and comparisons also
  ``--jobs 1``; the output shown under a command
  must appear in what it prints, and an ``error: ...`` shown means exit status 2.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import attrs
import pytest
import tomli_w

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted(
    [*ROOT.glob("docs/**/*.md"), ROOT / "README.md", *ROOT.glob("plugins/*/README.md")],
    key=lambda p: str(p.relative_to(ROOT)),
)
#: appended to every ``ethogram run / sweep / compare`` unless the page sets its own cap
CAP = "--trials 2 --seeds 0 --set experiment.max_cycles=20"
CAPPED = ("run", "sweep", "compare")
#: appended to sweeps and comparisons after the cap: their runs go one after the other in this
#: process (the process pool and Ray have their own tests)
POOLED = ("sweep", "compare")
IN_PROCESS = "--jobs 1"
SHELLS = ("console", "sh", "shell", "bash")
_VALUE = r"((?:(?!-->).)*?)"
MARKER = re.compile(r"<!--\s*doctest:\s*(\w+)\s*" + _VALUE + r"\s*-->", re.S)
LAST_MARKER = re.compile(r"<!--\s*doctest:\s*(\w+)\s*" + _VALUE + r"\s*-->\s*\Z", re.S)
FENCE = re.compile(r"^(?P<indent>[ ]*)```(?P<lang>[\w-]*)[^\n]*\n(?P<body>.*?)^(?P=indent)```",
                   re.M | re.S)
BLOCK_MARKERS = ("file", "into", "excerpt", "skip", "requires")
PAGE_MARKERS = ("cwd", "install", "cap")


@attrs.frozen
class Block:
    """A fenced block of a page, with the markers in the comments right above it."""

    page: Path
    line: int
    lang: str
    body: str
    markers: tuple[tuple[str, str], ...]

    def marker(self, name: str) -> str | None:
        return next((v for k, v in self.markers if k == name), None)

    @property
    def where(self) -> str:
        page = self.page.relative_to(ROOT) if self.page.is_relative_to(ROOT) else self.page
        return f"{page}:{self.line}"


def read_page(page: Path) -> Iterator[Block | tuple[str, str]]:
    """The page's blocks and page-level markers, in order."""
    text = page.read_text(encoding="utf-8")
    pos = 0
    for fence in FENCE.finditer(text):
        before = text[pos:fence.start()]
        found = [(m.group(1), m.group(2)) for m in MARKER.finditer(before)]
        for name, value in found:
            if name in PAGE_MARKERS:
                yield (name, value)
            elif name not in BLOCK_MARKERS:
                raise AssertionError(f"{page}: unknown doctest marker "
                                     f"{name!r}; markers: {', '.join(BLOCK_MARKERS + PAGE_MARKERS)}")
        # block markers count only when nothing but blank lines and comments separate them
        tail = before.rstrip()
        own: list[tuple[str, str]] = []
        while True:
            m = _last_marker(tail)
            if not m:
                break
            if m.group(1) in BLOCK_MARKERS:
                own.insert(0, (m.group(1), m.group(2)))
            tail = tail[:tail.rfind("<!--")].rstrip()
        line = text.count("\n", 0, fence.start()) + 1
        yield Block(page, line, fence.group("lang"), fence.group("body"), tuple(own))
        pos = fence.end()
    for m in MARKER.finditer(text[pos:]):
        if m.group(1) in PAGE_MARKERS:
            yield (m.group(1), m.group(2))


def _last_marker(text: str) -> re.Match | None:
    """The marker that ends ``text`` (after the last ``<!--`` only: markers do not nest)."""
    start = text.rfind("<!--")
    return LAST_MARKER.match(text, start) if start >= 0 else None


def _has_work(page: Path) -> bool:
    for item in read_page(page):
        if isinstance(item, Block) and (item.lang == "toml" or (
                item.lang in SHELLS and any(_commands(item)))):
            return True
    return False


# --- running commands -------------------------------------------------------------------------


@attrs.frozen
class Command:
    line: int
    text: str
    output: tuple[str, ...]


def _commands(block: Block) -> Iterator[Command]:
    """The ``ethogram`` commands of a shell block, with the output shown under each."""
    lines = block.body.splitlines()
    i = 0
    while i < len(lines):
        raw = lines[i]
        if block.lang == "console":
            if not raw.startswith("$ "):
                i += 1
                continue
            raw = raw[2:]
        elif not raw.strip() or raw.lstrip().startswith("#"):
            i += 1
            continue
        start = i
        while raw.endswith("\\") and i + 1 < len(lines):
            i += 1
            raw = raw[:-1] + " " + lines[i].strip()
        i += 1
        output = []
        while block.lang == "console" and i < len(lines) and not lines[i].startswith("$ "):
            output.append(lines[i])
            i += 1
        words = shlex.split(raw, comments=True)
        env = [w for w in words if re.fullmatch(r"[A-Z_][A-Z0-9_]*=.*", w)]
        program = words[len(env)] if len(words) > len(env) else ""
        if (program == "ethogram" or program.endswith("/ethogram") or program == "cd"
                or words[len(env):len(env) + 3] == ["pip", "install", "-e"]):
            yield Command(block.line + 1 + start, raw, tuple(o for o in output if o.strip()))


@attrs.define
class Page:
    """The scratch directory a page's commands run in, and what the page has set up."""

    block_dir: Path
    work: Path
    cap: str = CAP
    installs: list[Path] = attrs.field(factory=list)

    def run(self, command: Command, where: str) -> None:
        words = shlex.split(command.text, comments=True)
        if words[0] == "cd":
            self.chdir(words[1], where)
            return
        if words[:3] == ["pip", "install", "-e"]:  # what it does for this process
            folder = (self.work / words[3]).resolve()
            assert (folder / "pyproject.toml").is_file(), f"{where}: no plugin in {words[3]}"
            self.installs.append(folder)
            return
        env = {}
        while words and re.fullmatch(r"[A-Z_][A-Z0-9_]*=.*", words[0]):
            name, _, value = words.pop(0).partition("=")
            env[name] = value
        pipe = words.index("|") if "|" in words else len(words)
        argv = words[1:pipe]
        if argv and argv[0] in CAPPED:
            argv += shlex.split(self.cap)
        if argv and argv[0] in POOLED and "--backend" not in argv:
            argv += shlex.split(IN_PROCESS)
        status, out, err = self._ethogram(argv, env)
        shown = [o for o in command.output if o.strip() != "..."]
        expect_error = bool(shown) and shown[0].startswith("error:")
        context = f"{where} (line {command.line}): $ {command.text}\n{out}{err}"
        assert status == (2 if expect_error else 0), context
        if pipe < len(words):
            rest = shlex.join(words[pipe + 1:])
            bin_dir = str(Path(sys.executable).parent)
            done = subprocess.run(rest, shell=True, input=out, capture_output=True, text=True,
                                  cwd=self.work,
                                  env={**os.environ, "PATH": bin_dir + os.pathsep
                                       + os.environ.get("PATH", "")})
            assert done.returncode == 0, f"{context}\n| {rest}: {done.stderr}"
            out = done.stdout
        printed = {_squash(line) for line in (out + err).splitlines()}
        for line in shown:
            assert _squash(line) in printed, f"{context}\nthe page shows: {line}"

    def chdir(self, path: str, where: str) -> None:
        """``cd``: a folder of the repository is copied first, so that runs never write there."""
        target = (self.work / path).resolve()
        assert target.is_dir(), f"{where}: cd {path}: no such folder"
        if target.is_relative_to(ROOT):
            copy = self.block_dir.parent / f"cd-{len(list(self.block_dir.parent.iterdir()))}"
            shutil.copytree(target, copy,
                            ignore=shutil.ignore_patterns("*.egg-info", "__pycache__", "runs"))
            target = copy
        self.work = target

    def _ethogram(self, argv: list[str], env: dict[str, str]) -> tuple[int, str, str]:
        from ethogram import plugins
        from ethogram.cli import main

        original = plugins.get_plugin_manager
        installs = list(self.installs)

        def with_installs(**kwargs):
            pm = original(**kwargs)
            for folder in installs:
                _install(pm, folder)
            return pm

        out, err = io.StringIO(), io.StringIO()
        old_cwd, old_env = Path.cwd(), dict(os.environ)
        if installs:  # (a sweep's worker processes get a picklable original otherwise)
            plugins.get_plugin_manager = with_installs
        try:
            os.chdir(self.work)
            os.environ.update(env)
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    status = main(argv)
                except SystemExit as exc:  # argparse: usage errors, --help
                    status = exc.code if isinstance(exc.code, int) else 2
        finally:
            plugins.get_plugin_manager = original
            os.chdir(old_cwd)
            os.environ.clear()
            os.environ.update(old_env)
        return status, out.getvalue(), err.getvalue()


def _squash(line: str) -> str:
    return " ".join(line.split())


def _install(pm: Any, folder: Path) -> None:
    """What ``pip install -e FOLDER`` does for the plugin manager: its entry points load."""
    import importlib

    project = tomllib.loads((folder / "pyproject.toml").read_text())["project"]
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    for name, target in project["entry-points"]["ethogram.plugins"].items():
        if name not in pm.infos:
            pm.add_plugin(importlib.import_module(target), name,
                          distribution=project["name"], version=project["version"])


# --- checking TOML blocks ---------------------------------------------------------------------


def _kind(data: dict[str, Any]) -> str | None:
    if "experiment" in data:
        return "experiment"
    if "behaviors" in data or "robot" in data:
        return "robot"
    if "arena" in data:
        return "arena"
    return None


def _spec_file(ref: str, page: Page) -> Path:
    """A spec a marker names: a file of the page, a repository path or a registered name."""
    for candidate in (page.work / ref, ROOT / ref):
        if candidate.is_file():
            return candidate
    from ethogram.plugins import get_plugin_manager

    pm = get_plugin_manager()
    for folder in page.installs:
        _install(pm, folder)
    for kind in ("experiment", "robot", "arena"):
        if ref in pm.registry(kind):
            return Path(pm.registry(kind).get(ref))
    raise AssertionError(f"doctest marker names {ref!r}: no file of the page, no repository "
                         f"path and no registered experiment, robot or arena")


def _merge(base: dict[str, Any], fragment: dict[str, Any]) -> dict[str, Any]:
    """``fragment`` over ``base``: a table of named tables (``[behaviors.x]``,
    ``[robots.g]``) merges entry by entry, any other key is replaced whole."""
    out = dict(base)
    for key, value in fragment.items():
        old = out.get(key)
        named = isinstance(value, dict) and value and all(isinstance(v, dict)
                                                           for v in value.values())
        if isinstance(old, dict) and named:
            out[key] = {**old, **value}
        else:
            out[key] = value
    return out


def check_toml(block: Block, page: Page) -> None:
    try:
        data = tomllib.loads(block.body)
    except tomllib.TOMLDecodeError as exc:
        raise AssertionError(f"{block.where}: malformed TOML: {exc}") from None
    name = block.marker("file")
    if name:
        (page.work / name).write_text(block.body, encoding="utf-8")
    excerpt = block.marker("excerpt")
    if excerpt:
        whole = tomllib.loads(_spec_file(excerpt, page).read_text(encoding="utf-8"))
        for key, table in data.items():
            assert whole.get(key) == table, (
                f"{block.where}: [{key}] is not what {excerpt} has:\n  page: {table!r}\n"
                f"  {excerpt}: {whole.get(key)!r}")
        return
    into = block.marker("into")
    if into:
        base = _spec_file(into, page)
        data = _merge(tomllib.loads(base.read_text(encoding="utf-8")), data)
    kind = _kind(data)
    if kind is None:
        raise AssertionError(
            f"{block.where}: this TOML block is not a whole robot, experiment or arena spec; "
            f"say what it is with <!-- doctest: into SPEC --> (a fragment of SPEC), "
            f"<!-- doctest: excerpt SPEC --> or <!-- doctest: skip REASON --> above it "
            f"(docs/testing.md)")
    target = page.work / (name or f"_block-{block.line}.toml")
    if into or not name:
        target = page.block_dir / f"{block.page.stem}-{block.line}.toml"
        target.write_text(tomli_w.dumps(data) if into else block.body, encoding="utf-8")
    if kind == "arena":
        from ethogram_world2d import Arena

        Arena.from_toml(target)
        return
    status, out, err = page._ethogram(["validate", str(target)], {})
    assert status == 0, f"{block.where}: ethogram validate says:\n{out}{err}"


# --- the tests --------------------------------------------------------------------------------


def _run_page(page_file: Path, tmp_path: Path) -> int:
    """Check every block of ``page_file``; returns how many blocks and commands ran."""
    work = tmp_path / "work"
    work.mkdir(parents=True)
    for top in ("docs", "plugins", "framework", "arenas"):
        (work / top).symlink_to(ROOT / top)
    blocks_dir = tmp_path / "blocks"
    blocks_dir.mkdir()
    page = Page(blocks_dir, work)
    ran = 0
    for item in read_page(page_file):
        if not isinstance(item, Block):
            name, value = item
            if name == "cap":
                page.cap = value
            elif name == "install":
                page.installs.append((ROOT / value).resolve())
            elif name == "cwd" and value == ".":
                page.work = work
            elif name == "cwd":
                page.chdir(str(ROOT / value), str(page_file))
            continue
        skip = item.marker("skip")
        if skip is not None:
            assert skip, f"{item.where}: <!-- doctest: skip --> needs a reason"
            continue
        needs = item.marker("requires")
        if needs and not all(_importable(m) for m in needs.split()):
            continue
        if item.lang == "toml":
            check_toml(item, page)
            ran += 1
        elif item.lang in SHELLS:
            for command in _commands(item):
                page.run(command, item.where)
                ran += 1
    return ran


def _importable(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


@pytest.mark.parametrize("page", [p for p in PAGES if _has_work(p)],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_block_of_the_page_works(page, tmp_path):
    assert _run_page(page, tmp_path) > 0


def test_the_harness_fails_a_wrong_spec_and_an_unmarked_fragment(tmp_path):
    page = tmp_path / "page.md"
    page.write_text('Text.\n\n```toml\n[robot]\nname = "x"\n\n[behaviors.nope]\n\n'
                    '[arbiter]\ntype = "subsumption"\nlayers = ["nope"]\n```\n')
    with pytest.raises(AssertionError, match=r"unknown behavior 'nope'"):
        _run_page(page, tmp_path / "a")
    page.write_text('```toml\n[arbiter]\ntype = "subsumption"\n```\n')
    with pytest.raises(AssertionError, match=r"doctest: into SPEC"):
        _run_page(page, tmp_path / "b")
    page.write_text('<!-- doctest: excerpt r1-wanderer -->\n```toml\n[arbiter]\n'
                    'type = "subsumption"\nlayers = ["r1_forward", "r1_escape"]\n```\n')
    with pytest.raises(AssertionError, match=r"is not what r1-wanderer has"):
        _run_page(page, tmp_path / "c")


def test_the_harness_checks_the_output_a_page_shows(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("```console\n$ ethogram validate r1-wanderer\n"
                    "r1-wanderer: ok (robot 'r1-wanderer': 9 behaviors)\n```\n")
    with pytest.raises(AssertionError, match="the page shows"):
        _run_page(page, tmp_path / "a")
    page.write_text("```console\n$ ethogram validate nowhere.toml\n```\n")
    with pytest.raises(AssertionError, match="no such file"):
        _run_page(page, tmp_path / "b")
