"""Sphinx directive ``cli-reference``: the command reference from the CLI's own parser.

It walks :func:`aeroelastic_jsbsim.cli.build_parser` and writes, for the program and for each
of its commands, the ``--help`` text argparse prints, so the reference cannot drift from the
code. ``tests/test_docs.py`` checks that :func:`command_helps` equals ``aeroelastic-jsbsim
COMMAND --help`` for every command.
"""

from __future__ import annotations

import argparse
import os
from contextlib import contextmanager

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

#: Terminal width the help texts are formatted for (argparse reads ``COLUMNS``).
WIDTH = 100


@contextmanager
def _columns(width: int):
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(width)
    try:
        yield
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


def _subparsers(parser: argparse.ArgumentParser) -> argparse._SubParsersAction:
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return action


def command_helps(width: int = WIDTH) -> dict[str, tuple[str, str]]:
    """The program's and each command's ``--help`` text, in the parser's order.

    Parameters
    ----------
    width : int
        Terminal width in characters the texts are formatted for.

    Returns
    -------
    dict of str to (str, str)
        Command name (``""`` for the program itself) -> (one-line summary, ``--help`` text).
    """
    from aeroelastic_jsbsim.cli import build_parser

    with _columns(width):
        parser = build_parser()
        sub = _subparsers(parser)
        summaries = {a.dest: a.help or "" for a in sub._choices_actions}
        out = {"": (parser.description or "", parser.format_help())}
        for name, cmd in sub.choices.items():
            out[name] = (summaries.get(name, ""), cmd.format_help())
    return out


def _rst(helps: dict[str, tuple[str, str]]) -> list[str]:
    lines: list[str] = []

    def block(text: str) -> None:
        lines.extend(["::", ""])
        lines.extend(("    " + t) if t else "" for t in text.rstrip("\n").splitlines())
        lines.append("")

    summary, text = helps[""]
    lines += [summary, "", "The program's own ``--help``:", ""]
    block(text)
    for name, (summary, text) in helps.items():
        if not name:
            continue
        title = f"aeroelastic-jsbsim {name}"
        lines += [f".. _cli-{name}:", "", title, "-" * len(title), ""]
        if summary:
            lines += [summary[0].upper() + summary[1:] + ".", ""]
        block(text)
    return lines


class CliReference(SphinxDirective):
    """Insert every command's ``--help`` as a section of the page."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        self.env.note_dependency(
            os.path.join(os.path.dirname(__file__), "..", "..", "aeroelastic_jsbsim", "cli.py")
        )
        container = nodes.section()
        container.document = self.state.document
        nested_parse_with_titles(self.state, StringList(_rst(command_helps()), "cli-reference"), container)
        return container.children


def setup(app):
    app.add_directive("cli-reference", CliReference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
