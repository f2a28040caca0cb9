"""A griffe extension for the API reference: fastgym's docstrings are Google style with a few
reStructuredText habits (``:func:`name``` roles, a paragraph ending in ``::`` before an
indented example). Markdown would print those literally, so each docstring is rewritten as
it is loaded: a role becomes inline code and ``::`` a single colon. The source is untouched.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|attr|mod|data|exc|obj|const):`~?([^`]+)`")
_LITERAL_BLOCK = re.compile(r"(\S)::[ \t]*$", re.M)
_BARE_LITERAL_BLOCK = re.compile(r"^[ \t]*::[ \t]*$", re.M)


def markdown_of(text: str) -> str:
    """The docstring's text with reStructuredText roles and ``::`` turned into Markdown."""
    text = _ROLE.sub(lambda m: f"`{m.group(1)}`", text)
    text = _BARE_LITERAL_BLOCK.sub("", text)
    return _LITERAL_BLOCK.sub(r"\1:", text)


class RstToMarkdown(griffe.Extension):
    """Rewrites every loaded object's docstring with :func:`markdown_of`."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown_of(obj.docstring.value)
