"""Griffe extension for the docs build: Sphinx markup in docstrings shown as Markdown.

The docstrings cross-reference with Sphinx roles (``:class:`~ompl_exact.PathChecker```) and open
literal blocks with ``::``, which Markdown would print as they are. This turns a role into inline
code of its target (the last component with ``~``, as Sphinx shows it) and ``::`` at the end of a
line into ``:``. It changes what the site shows, not the docstrings.
"""

from __future__ import annotations

import re

import griffe

_ROLE = re.compile(r":(?:py:)?(?:mod|class|func|meth|attr|data|exc|obj|const):`(~?)([^`<]*?)(?:\s*<([^`>]+)>)?`")
_LITERAL = re.compile(r"(?<=\S)::$", re.MULTILINE)


def _role(m: re.Match) -> str:
    tilde, text, target = m.group(1), m.group(2).strip(), m.group(3)
    if target:                                   # :class:`shown text <target>`
        return f"`{text}`"
    return f"`{text.rsplit('.', 1)[-1] if tilde else text}`"


def markdown(text: str) -> str:
    """``text`` with Sphinx roles as inline code and ``::`` literal-block markers as ``:``."""
    return _LITERAL.sub(":", _ROLE.sub(_role, text))


class SphinxRoles(griffe.Extension):
    """Rewrites every object's docstring with :func:`markdown` once the package is loaded."""

    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        stack = [pkg]
        while stack:
            obj = stack.pop()
            if obj.is_alias:
                continue
            if obj.docstring is not None:
                obj.docstring.value = markdown(obj.docstring.value)
            stack.extend(m for m in obj.members.values() if not m.is_alias)
