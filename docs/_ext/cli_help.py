"""The command line's help texts, as the command reference of the docs shows them.

Walks :func:`aeroelastic_jsbsim.cli.build_parser` (no Sphinx needed: ``tests/test_docs.py``
imports this module to check that the reference equals ``aeroelastic-jsbsim COMMAND --help``).
"""

from __future__ import annotations

import argparse
import os
from contextlib import contextmanager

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


def reference_rst(helps: dict[str, tuple[str, str]]) -> list[str]:
    """The reST lines of the reference: the program's help, then one section per command.

    Parameters
    ----------
    helps : dict of str to (str, str)
        From :func:`command_helps`.

    Returns
    -------
    list of str
        reST source lines (sections titled ``aeroelastic-jsbsim COMMAND``, labels ``cli-COMMAND``).
    """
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
