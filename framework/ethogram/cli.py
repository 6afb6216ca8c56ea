"""The ``ethogram`` command line.

Every user error (:class:`~ethogram.errors.UserError`) ends the command with one line on
stderr, ``error: ...``, and exit status 2 — never a traceback. Anything else is a bug and
keeps its traceback.
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import shutil
import sys
from collections.abc import Callable, Sequence
from typing import NoReturn

from ethogram.errors import Interrupted, UserError

__all__ = ["main", "build_parser", "COMMANDS", "Parser"]

#: subcommand name -> (help, function adding arguments, function running it)
COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None],
                          Callable[[argparse.Namespace], int]]] = {}


def command(name: str, help: str, arguments: Callable[[argparse.ArgumentParser], None]):
    """Register a subcommand (used by the kernel's own command modules)."""

    def decorate(run: Callable[[argparse.Namespace], int]):
        COMMANDS[name] = (help, arguments, run)
        return run

    return decorate


def _plugins_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print plain data instead of a table")


@command("plugins", "list installed plugins and the components they provide", _plugins_args)
def _plugins(args: argparse.Namespace) -> int:
    from ethogram.plugins import get_plugin_manager

    pm = get_plugin_manager()
    infos = pm.plugin_infos()
    if args.json:
        print(json.dumps([i.as_dict() for i in infos], indent=2))
        return 0
    rows = [("plugin", "distribution", "version", "status", "components")]
    for info in infos:
        comps = "; ".join(f"{kind}: {', '.join(names)}" for kind, names in info.components.items())
        status = info.status if info.status != "broken" else f"broken: {info.error}"
        if info.conflicts:
            status += " (conflict)"
        rows.append((info.name, info.distribution or "-", info.version or "-", status,
                     comps or "-"))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    for row in rows:
        print("  ".join(c.ljust(w) for c, w in zip(row[:4], widths)) + "  " + row[4])
    for conflict in pm.conflicts():
        who = " and ".join(f"{p['plugin']} ({p['distribution'] or 'no distribution'})"
                           for p in conflict["providers"])
        names = " or ".join(f"{p['distribution'] or p['plugin']}:{conflict['name']}"
                            for p in conflict["providers"])
        print(f"conflict: {conflict['kind']} {conflict['name']!r} is provided by {who}; "
              f"the bare name is an error: write {names}, or block one plugin with "
              f"ETHOGRAM_BLOCK_PLUGINS")
    print("\nwhat a component takes (parameters, units, allowed values, spec text): "
          "ethogram describe NAME")
    return 0


def _validate_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="SPEC",
                   help="robot or experiment spec: a TOML file or a registered spec's name")


@command("validate", "check robot and experiment specs without running them", _validate_args)
def _validate(args: argparse.Namespace) -> int:
    from ethogram.runner.commands import plugin_manager  # the plugins `run` would use
    from ethogram.runner.experiment import Runner
    from ethogram.spec import ExperimentSpec, load_spec, spec_path

    pm = plugin_manager()
    for path in args.files:
        spec = load_spec(spec_path(path, pm), pm)
        if isinstance(spec, ExperimentSpec):
            Runner(spec, pm, ".").preflight()  # every check of `run` before its first trial
            robots = sum(g.count for g in spec.robots.values())
            print(f"{path}: ok (experiment {spec.name!r}: scene {spec.scene.type!r}, "
                  f"{robots} robots, {spec.trials} trials x {len(spec.seeds)} seeds)")
        else:
            controller = spec.build(pm)
            spec.build_body(pm)
            print(f"{path}: ok (robot {spec.name!r}: {len(controller.behaviors)} behaviors, "
                  f"arbiter {spec.arbiter.type!r}, {len(controller.learners())} learners)")
    return 0


#: shown under ``ethogram --help``: what a first session looks like
EXAMPLES = """\
examples:
  ethogram plugins                                 what is installed
  ethogram validate docs/examples/demo.toml        check a spec without running it
  ethogram run docs/examples/demo.toml --out runs/demo --seeds 0:3
  ethogram plot runs/demo                          learning curves into runs/demo/figures
  ethogram replay runs/demo --trial 19 --out runs/demo/trial-19.gif
  ethogram COMMAND --help                          the options of one command
"""


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` that never guesses and says what was meant.

    Abbreviated options are off (``--seed`` is not silently ``--seeds``), and a mistake ends
    the command with the project's one line, ``error: ...``, exit status 2, naming the nearest
    command or option when there is one.
    """

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        #: subcommand name -> its parser (filled by :func:`build_parser` on the top parser)
        self.subcommands: dict[str, Parser] = {}

    def error(self, message: str) -> NoReturn:
        choice = re.search(r"invalid choice: '([^']*)'", message)
        if choice and self.prog == "ethogram":
            message = (f"unknown command {choice.group(1)!r}"
                       f"{_did_you_mean(choice.group(1), COMMANDS)}; 'ethogram --help' lists "
                       f"the commands")
        else:
            message += f"; '{self.prog} --help' lists what it takes"
        self.exit(2, f"error: {self.prog}: {message}\n")

    def unrecognized(self, extras: Sequence[str]) -> NoReturn:
        """Fail on arguments nobody took, suggesting the nearest option of this command."""
        options = [s for a in self._actions for s in a.option_strings if s.startswith("--")]
        first = next((e.split("=", 1)[0] for e in extras if e.startswith("-")), None)
        hint = _did_you_mean(first, options) if first else ""
        self.error(f"unrecognized arguments: {' '.join(extras)}{hint}")


def _did_you_mean(word: str, names) -> str:
    close = difflib.get_close_matches(word, list(names), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _formatter(prog: str) -> argparse.HelpFormatter:
    """Examples kept as written; one line per command unless the terminal is very narrow."""
    width = max(132, shutil.get_terminal_size().columns)
    return argparse.RawDescriptionHelpFormatter(prog, width=width, max_help_position=14)


def build_parser() -> Parser:
    _load_command_modules()
    parser = Parser(
        prog="ethogram", description="Behavior-based robots: compose, run, learn, compare.",
        epilog=EXAMPLES, formatter_class=_formatter)
    parser.add_argument("--version", action="version", version=f"ethogram {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands",
                                parser_class=Parser)
    for name, (help_text, arguments, _run) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        arguments(p)
        parser.subcommands[name] = p
    return parser


def _load_command_modules() -> None:
    """Import the kernel modules that define further subcommands (if present)."""
    import importlib

    for module in ("ethogram.describe", "ethogram.runner.commands", "ethogram.runner.serve"):
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name is None or not module.startswith(exc.name):
                raise


def _version() -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version("ethogram")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args, extras = parser.parse_known_args(argv)
    if extras:
        chosen = parser.subcommands.get(args.command, parser)
        chosen.unrecognized(extras)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return COMMANDS[args.command][2](args)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"interrupted: {exc}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
