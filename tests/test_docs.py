"""The documentation the code points to exists: docs/method.md sections, the module table of
docs/reference/modules.md, the command reference generated from the parser."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "aeroelastic_jsbsim"
METHOD = REPO / "docs" / "method.md"

# The section list of docs/method.md: the numbers the code cites. Renumbering a section means
# rewriting every citation of it, so the list is pinned here.
SECTIONS = {
    1: "Modal model",
    2: "First-order aerodynamics at one frequency",
    3: "MFP first-order system",
    4: "The p-transform",
    5: "Body axes",
    6: "Physical body coordinates and output rows",
    7: "Quasi-steady part and dynamic increment",
    8: "Coupled equations and the JSBSim frame",
    9: "Axes and units at the JSBSim boundary",
    10: "Static (0 Hz) response and its correction",
    11: "Gusts",
    12: "Section loads",
    13: "RFA baselines",
    14: "Exact frequency-domain and time reference",
    15: "p-k continuation, root identity and crossing kinds",
    16: "The state-space object",
}

# Files that still carry the old citation form ("METHOD.md Section N", "METHOD Sec. N") because
# other work this round rewrites them. The lead empties this list at merge; a file listed here
# that no longer has an old citation fails the test, so the list cannot go stale.
OLD_CITATIONS_PENDING: set[str] = set()

CITATION = re.compile(r"docs/method\.md\s+((?:§\d+(?:\s*(?:-|,|and)\s*)?)+)")
SECTION_SIGN = re.compile(r"§(\d+)")
OLD_CITATION = re.compile(r"METHOD(?:\.md)?\s+(?:Sections?|Sec\.)\s*\d+|METHOD\.md")


def _documented_files() -> list[Path]:
    files = sorted(PACKAGE.rglob("*.py")) + sorted((REPO / "scripts").glob("*.py"))
    files += sorted((REPO / "tests").glob("*.py"))
    files += [REPO / "README.md", REPO / "docs" / "validation.md"]
    files += sorted((REPO / "docs").glob("*/*.md")) + sorted((REPO / "docs" / "examples").glob("*.py"))
    files += sorted((REPO / "aircraft").glob("*/README.md"))
    return [f for f in files if f.is_file()]


def _headings() -> list[tuple[int, str]]:
    return [(int(n), t) for n, t in re.findall(r"^## §(\d+) (.+)$", METHOD.read_text(), flags=re.M)]


def test_method_sections_are_numbered_as_cited():
    heads = _headings()
    assert [n for n, _ in heads] == list(SECTIONS), "docs/method.md sections must be §1..§16 in order"
    for n, title in heads:
        assert title.startswith(SECTIONS[n]), f"docs/method.md §{n} is titled {title!r}"


def test_every_citation_names_an_existing_section():
    sections = {n for n, _ in _headings()}
    checked = 0
    bad = []
    for f in _documented_files():
        text = f.read_text(encoding="utf-8")
        rel = f.relative_to(REPO).as_posix()
        # every section sign in code and docs, inside a citation or not, must exist
        for m in SECTION_SIGN.finditer(text):
            checked += 1
            if int(m.group(1)) not in sections:
                line = text.count("\n", 0, m.start()) + 1
                bad.append(f"{rel}:{line}: §{m.group(1)}")
        for m in CITATION.finditer(text):
            assert SECTION_SIGN.search(m.group(1)), f"{rel}: citation without a section: {m.group(0)!r}"
    assert not bad, "citations of sections that docs/method.md does not have:\n" + "\n".join(bad)
    assert checked > 30  # the core modules cite the method throughout


def _old_citations() -> dict[str, list[int]]:
    out: dict[str, list[int]] = {}
    for f in _documented_files():
        if f.name == "test_docs.py":
            continue
        text = f.read_text(encoding="utf-8")
        lines = [text.count("\n", 0, m.start()) + 1 for m in OLD_CITATION.finditer(text)]
        if lines:
            out[f.relative_to(REPO).as_posix()] = lines
    return out


def test_no_old_citations_outside_the_pending_list():
    found = _old_citations()
    unexpected = {f: lines for f, lines in found.items() if f not in OLD_CITATIONS_PENDING}
    assert not unexpected, "old citations (cite `docs/method.md §N` instead), file: lines: " + "; ".join(
        f"{f}: {lines}" for f, lines in sorted(unexpected.items())
    )


def test_pending_list_is_not_stale():
    found = _old_citations()
    done = sorted(OLD_CITATIONS_PENDING - set(found))
    assert not done, f"no old citations left in {done}: remove them from OLD_CITATIONS_PENDING"


MODULES_PAGE = REPO / "docs" / "reference" / "modules.md"


def _module_table() -> set[str]:
    text = MODULES_PAGE.read_text(encoding="utf-8")
    m = re.search(r"^\| module \|.*\n\|[-| ]+\|\n((?:\|.*\n)+)", text, flags=re.M)
    assert m, "docs/reference/modules.md has no '| module | ...' table"
    names: set[str] = set()
    for row in m.group(1).splitlines():
        first = row.split("|")[1]
        names.update(re.findall(r"`([A-Za-z_][A-Za-z0-9_.]*)`", first))
    return names


def _module_names() -> set[str]:
    """Every module of the package, dotted below it (``method.ptransform``), and each subpackage."""
    names = set()
    for p in PACKAGE.rglob("*.py"):
        rel = p.relative_to(PACKAGE).with_suffix("")
        if rel.name.startswith("_"):
            if rel.name == "__init__" and rel.parent.parts:
                names.add(".".join(rel.parent.parts))  # a subpackage
            continue
        names.add(".".join(rel.parts))
    return names


def test_module_table_lists_exactly_the_package_modules():
    files = _module_names()
    table = _module_table()
    assert table == files, (
        f"docs/reference/modules.md module table: missing {sorted(files - table)}, "
        f"not a module {sorted(table - files)}"
    )


@pytest.mark.parametrize("name", ["method.md", "validation.md"])
def test_docs_exist_and_readme_points_to_them(name):
    assert (REPO / "docs" / name).is_file()
    assert f"docs/{name}" in (REPO / "README.md").read_text(encoding="utf-8")


def test_every_module_imports_without_the_optional_extras():
    """The test command collects doctests from every module, so each must import with the base
    dependencies alone: optional extras (plotting, the DLM generator, python-control, Dask) are
    imported inside the functions that need them."""
    import subprocess
    import sys

    names = sorted(n for n in _module_names() if n != "__main__")
    code = (
        "import importlib, sys\n"
        f"for n in {names!r}: importlib.import_module('aeroelastic_jsbsim.' + n)\n"
        "print(' '.join(m for m in ('matplotlib', 'panelaero', 'control', 'dask', 'distributed') "
        "if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, check=True)
    assert out.stdout.strip() == "", f"imported at module level: {out.stdout.strip()}"


# Modules whose per-file ignore of ruff's docstring rules (D) is still in pyproject.toml (empty:
# every package module passes them). A module listed here that no longer has the entry fails the
# test, so the list can only shrink.
D_IGNORE_PENDING: set[str] = set()


def _docstring_ignores() -> dict[str, list[str]]:
    """Per-file ignores in pyproject.toml that switch off a D rule, pattern: rules."""
    import tomllib

    lint = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["ruff"]["lint"]
    ignores = lint.get("per-file-ignores", {})
    return {pat: rules for pat, rules in ignores.items() if any(r == "D" or r.startswith("D") for r in rules)}


def test_package_modules_keep_ruffs_docstring_rules():
    import fnmatch

    ignores = _docstring_ignores()
    package_patterns = [p for p in ignores if not p.startswith(("tests/", "scripts/"))]
    assert set(ignores) - set(package_patterns) <= {"tests/**", "scripts/**"}
    modules = sorted(p.relative_to(REPO).as_posix() for p in PACKAGE.rglob("*.py"))
    exempt = {m for m in modules if any(fnmatch.fnmatch(m, pat) for pat in package_patterns)}
    unexpected = sorted(exempt - D_IGNORE_PENDING)
    assert not unexpected, f"per-file D ignores in pyproject.toml for modules not pending: {unexpected}"
    # every package pattern must be a pending module (no directory-wide or glob exemptions)
    not_pending = sorted(set(package_patterns) - D_IGNORE_PENDING)
    assert not not_pending, f"per-file D ignores that are not in D_IGNORE_PENDING: {not_pending}"
    # and every entry must name a module that exists (a renamed module leaves no dead entry)
    dead = sorted(p for p in package_patterns if not any(fnmatch.fnmatch(m, p) for m in modules))
    assert not dead, f"per-file D ignores in pyproject.toml that match no module: {dead}"


def test_docstring_pending_list_is_not_stale():
    done = sorted(D_IGNORE_PENDING - set(_docstring_ignores()))
    assert not done, f"no per-file D ignore left for {done}: remove them from D_IGNORE_PENDING"


def _nitpick_ignore() -> list[tuple[str, str]]:
    """The ``nitpick_ignore`` list of docs/conf.py, read without running the configuration."""
    import ast

    tree = ast.parse((REPO / "docs" / "conf.py").read_text(encoding="utf-8"))
    for node in tree.body:
        names = [getattr(t, "id", "") for t in getattr(node, "targets", [])]
        if isinstance(node, ast.Assign) and "nitpick_ignore" in names:
            return [tuple(e) for e in ast.literal_eval(node.value)]
    return []


def test_nitpick_ignore_lists_only_references_still_in_the_package():
    """docs/conf.py's ``nitpick_ignore`` holds the unresolved references still pending in the
    docstrings of modules others were editing: each entry must still be written somewhere in
    the package as ``:role:`target```, so a fixed reference cannot leave a dead entry (which
    would hide the same mistake made again)."""
    entries = _nitpick_ignore()
    assert len(entries) == len(set(entries)), "duplicate nitpick_ignore entries"
    text = "\n".join(p.read_text(encoding="utf-8") for p in sorted(PACKAGE.rglob("*.py")))
    dead = [
        (role, target)
        for role, target in entries
        if not re.search(rf":{re.escape(role.split(':')[-1])}:`~?{re.escape(target)}`", text)
    ]
    assert not dead, f"nitpick_ignore entries no docstring has any more (remove them from conf.py): {dead}"


# Modules whose public functions do not all have numpydoc Parameters/Returns sections yet (empty:
# every package module has them). A listed module that passes fails the test, so the list can
# only shrink.
NUMPYDOC_PENDING: set[str] = set()

_SECTION = re.compile(r"^(\w[\w ]*)\n-{3,}\n", flags=re.M)


def _sections(doc: str) -> dict[str, str]:
    heads = list(_SECTION.finditer(doc))
    return {
        h.group(1): doc[h.end() : heads[i + 1].start() if i + 1 < len(heads) else len(doc)]
        for i, h in enumerate(heads)
    }


def _documented_names(body: str) -> set[str]:
    names: set[str] = set()
    for line in body.splitlines():
        m = re.match(r"^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::|$)", line)
        if m:
            names.update(n.strip().lstrip("*") for n in m.group(1).split(","))
    return names


def _returns_value(fn) -> bool:
    import ast

    if fn.returns is not None:
        return ast.unparse(fn.returns) not in ("None", "NoReturn")

    def gives(n) -> bool:
        if isinstance(n, ast.Yield | ast.YieldFrom):
            return True
        return (
            isinstance(n, ast.Return)
            and n.value is not None
            and not (isinstance(n.value, ast.Constant) and n.value.value is None)
        )

    return any(gives(n) for n in ast.walk(fn))


def _numpydoc_gaps(path: Path) -> list[str]:
    """Public functions and methods whose docstring lacks a parameter or the Returns section."""
    import ast

    gaps: list[str] = []

    def visit(body, prefix: str, method: bool) -> None:
        for node in body:
            if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                visit(node.body, f"{prefix}{node.name}.", True)
            if not isinstance(node, ast.FunctionDef) or node.name.startswith("_"):
                continue
            decorators = [ast.unparse(d) for d in node.decorator_list]
            if "property" in decorators or any(d.endswith(".setter") for d in decorators):
                continue
            doc = ast.get_docstring(node) or ""
            sections = _sections(doc)
            a = node.args
            params = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
            params += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
            if method and params and params[0] in ("self", "cls"):
                params = params[1:]
            missing = [p for p in params if p not in _documented_names(sections.get("Parameters", ""))]
            if missing:
                gaps.append(f"{prefix}{node.name}: Parameters lacks {missing}")
            if _returns_value(node) and not ({"Returns", "Yields"} & set(sections)):
                gaps.append(f"{prefix}{node.name}: no Returns section")

    visit(ast.parse(path.read_text(encoding="utf-8")).body, "", False)
    return gaps


def _package_modules() -> dict[str, Path]:
    return {p.relative_to(REPO).as_posix(): p for p in sorted(PACKAGE.rglob("*.py"))}


def test_public_functions_have_numpydoc_parameters_and_returns():
    modules = _package_modules()
    gaps = {rel: g for rel, p in modules.items() if rel not in NUMPYDOC_PENDING and (g := _numpydoc_gaps(p))}
    assert not gaps, "numpydoc sections missing:\n" + "\n".join(
        f"{rel}: {item}" for rel, items in gaps.items() for item in items
    )


def test_numpydoc_pending_list_is_not_stale():
    modules = _package_modules()
    done = sorted(rel for rel in NUMPYDOC_PENDING if rel not in modules or not _numpydoc_gaps(modules[rel]))
    assert not done, f"{done} pass (or are gone): remove them from NUMPYDOC_PENDING"


def test_command_reference_equals_the_help_of_every_command():
    """The docs' command reference (docs/_ext/cli_help.py, rendered by the ``cli-reference``
    directive) is what ``aeroelastic-jsbsim COMMAND --help`` prints, for the program and every
    command: each help text is run from the command line and compared, and each appears verbatim
    in the reference's source."""
    import importlib.util
    import os
    import subprocess
    import sys

    spec = importlib.util.spec_from_file_location("cli_help", REPO / "docs" / "_ext" / "cli_help.py")
    cli_help = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cli_help)
    helps = cli_help.command_helps()
    from aeroelastic_jsbsim.cli import build_parser

    parser = build_parser()
    (sub,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    assert list(helps) == ["", *sub.choices], "the reference must hold the program and every command"
    assert len(sub.choices) >= 10

    env = {**os.environ, "COLUMNS": str(cli_help.WIDTH), "PYTHONPATH": str(REPO)}
    procs = {
        name: subprocess.Popen(
            [sys.executable, "-m", "aeroelastic_jsbsim", *([name] if name else []), "--help"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
            cwd=REPO,
        )
        for name in helps
    }
    source = "\n".join(cli_help.reference_rst(helps))
    for name, proc in procs.items():
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, f"{name or 'program'} --help: {err}"
        assert out == helps[name][1], f"the reference of {name or 'the program'!r} is not its --help"
        block = "\n".join(("    " + line) if line else "" for line in out.rstrip("\n").splitlines())
        assert block in source, f"{name or 'the program'!r}: --help not verbatim in the reference"
