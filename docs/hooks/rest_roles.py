"""A griffe extension for the API reference: the docstrings are written with reST roles
(``:class:`~stratotrack.Scenario```, ``:func:`run_batch```), ``::`` before literal blocks and
``>>>`` doctests, which Markdown shows as they are (a doctest as a nested quote). This turns a role whose target is a top-level name of
``stratotrack`` (the names the API reference documents) into a cross-reference, any other role
into inline code, a trailing ``::`` into ``:`` and a doctest into a ``pycon`` code block. Loaded by mkdocs.yml; not part of the site
(``exclude_docs``)."""

from __future__ import annotations

import ast
import pathlib
import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(class|func|meth|mod|data|attr|exc|obj|const):`(~?)([^`<]+?)`")
LITERAL = re.compile(r"(\S)::$", re.MULTILINE)
# a doctest: ">>> " lines with their "... " continuations and output, up to a blank line
DOCTEST = re.compile(r"^(>>> .*(?:\n(?!\s*$).*)*)", re.MULTILINE)


def _public_names() -> frozenset:
    """``stratotrack.__all__`` less its submodules, read from the source (nothing is imported)."""
    init = pathlib.Path(__file__).resolve().parents[2] / "python" / "stratotrack" / "__init__.py"
    names, modules = set(), set()
    for node in ast.parse(init.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            names = set(ast.literal_eval(node.value))
        elif isinstance(node, ast.ImportFrom) and node.level == 1 and node.module is None:
            modules.update(a.asname or a.name for a in node.names)  # from . import errors, ...
    return frozenset(names - modules)


PUBLIC = _public_names()


def convert(text: str) -> str:
    def role(m: "re.Match[str]") -> str:
        kind, short, target = m.group(1), m.group(2) == "~", m.group(3).strip()
        parts = target.split(".")
        shown = parts[-1] if short else target
        # stratotrack.X, stratotrack.<module>.X, X or X.member with X public: a link to stratotrack.X[.member]
        for i, name in enumerate(parts):
            if kind != "mod" and name in PUBLIC and (i == 0 or parts[0] == "stratotrack") and len(parts) - i <= 2:
                return f"[`{shown}`][{'.'.join(['stratotrack', *parts[i:]])}]"
        return f"`{shown}`"

    text = DOCTEST.sub(lambda m: f"```pycon\n{m.group(1)}\n```", text)
    return LITERAL.sub(r"\1:", ROLE.sub(role, text))


class ReSTRoles(griffe.Extension):
    def on_instance(self, *, obj: Any, **kwargs: Any) -> None:
        doc = getattr(obj, "docstring", None)
        if doc is not None and not getattr(obj, "is_alias", False):
            doc.value = convert(doc.value)
