"""Sphinx directive ``cli-reference``: the command reference from the CLI's own parser.

It inserts, for the program and for each of its commands, the ``--help`` text argparse prints
(:mod:`cli_help`), so the reference cannot drift from the code; ``tests/test_docs.py`` checks
that it equals ``aeroelastic-jsbsim COMMAND --help`` for every command.
"""

from __future__ import annotations

from pathlib import Path

from cli_help import command_helps, reference_rst
from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

CLI = Path(__file__).resolve().parents[2] / "aeroelastic_jsbsim" / "cli.py"


class CliReference(SphinxDirective):
    """Insert every command's ``--help`` as a section of the page."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        """The sections, parsed from :func:`cli_help.reference_rst`."""
        self.env.note_dependency(str(CLI))
        container = nodes.section()
        container.document = self.state.document
        lines = StringList(reference_rst(command_helps()), "cli-reference")
        nested_parse_with_titles(self.state, lines, container)
        return container.children


def setup(app):
    """Register the directive."""
    app.add_directive("cli-reference", CliReference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
