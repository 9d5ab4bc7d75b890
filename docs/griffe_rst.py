"""Griffe extension for the API pages: read helidyn's reStructuredText-flavoured docstrings as Markdown.

The source docstrings use a few reST habits that Markdown renders badly, and some numpy-style
"Parameters" sections run on into prose paragraphs.  This extension rewrites each docstring's
text before mkdocstrings parses it (the source files are not touched):

* ``:class:`X``` and the other Sphinx roles become inline code;
* a paragraph ending in ``::`` ends in ``:`` (the indented block after it is code in Markdown too);
* reST simple tables (``====  ====`` borders) are indented into preformatted blocks;
* underlined headings that are not numpy section names become bold paragraphs;
* prose after the entries of a Parameters/Attributes section goes under a "Notes" heading, so that
  it is not read as more parameters.
"""

from __future__ import annotations

import re

import griffe

_ROLE = re.compile(r":(?:py:)?(?:class|func|meth|attr|mod|data|exc|obj|const):`~?([^`]+)`")
_UNDERLINE = re.compile(r"^\s*([-=~^])\1{2,}\s*$")
_TABLE_BORDER = re.compile(r"^\s*=+( +=+)+\s*$")
_ENTRY = re.compile(r"^\*{0,2}[A-Za-z_]\w*(\s*,\s*\*{0,2}[A-Za-z_]\w*)*\s*(:.*)?$")
_NUMPY_SECTIONS = {
    "parameters",
    "other parameters",
    "returns",
    "yields",
    "receives",
    "raises",
    "warns",
    "warnings",
    "see also",
    "notes",
    "references",
    "examples",
    "attributes",
    "methods",
    "functions",
    "classes",
    "modules",
    "deprecated",
}
_ENTRY_SECTIONS = {"parameters", "other parameters", "attributes"}


def _tables(lines):
    out, i = [], 0
    while i < len(lines):
        if _TABLE_BORDER.match(lines[i]):
            j, borders = i, 0
            while j < len(lines) and lines[j].strip() and (borders < 3):
                if _TABLE_BORDER.match(lines[j]):
                    borders += 1
                j += 1
            if out and out[-1].strip():
                out.append("")
            out += ["    " + ln for ln in lines[i:j]]
            out.append("")
            i = j
            continue
        out.append(lines[i])
        i += 1
    return out


def _headings(lines):
    out, i = [], 0
    while i < len(lines):
        ln = lines[i]
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if (
            ln.strip()
            and not ln.startswith(" ")
            and _UNDERLINE.match(nxt)
            and abs(len(nxt.strip()) - len(ln.strip())) <= 3
        ):
            if ln.strip().lower() in _NUMPY_SECTIONS:
                out += [ln, nxt]
            else:
                out.append(f"**{ln.strip()}**")
            i += 2
            continue
        out.append(ln)
        i += 1
    return out


def _section_prose(lines):
    out, section, i = [], None, 0
    while i < len(lines):
        ln = lines[i]
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if ln.strip() and _UNDERLINE.match(nxt) and ln.strip().lower() in _NUMPY_SECTIONS:
            section = ln.strip().lower()
            out += [ln, nxt]
            i += 2
            continue
        if section in _ENTRY_SECTIONS and ln.strip() and not ln.startswith(" ") and not _ENTRY.match(ln.strip()):
            if out and out[-1].strip():
                out.append("")
            out += ["Notes", "-----"]
            section = "notes"
        out.append(ln)
        i += 1
    return out


def rewrite(text: str) -> str:
    """The Markdown-friendly form of one docstring."""
    text = _ROLE.sub(r"`\1`", text)
    text = re.sub(r"(?<=\S)::[ \t]*$", ":", text, flags=re.M)
    text = re.sub(r"^::[ \t]*$", "", text, flags=re.M)
    lines = _section_prose(_headings(_tables(text.split("\n"))))
    return "\n".join(lines)


class RstToMarkdown(griffe.Extension):
    """Rewrite every docstring with :func:`rewrite` when griffe loads an object."""

    def on_instance(self, *, obj, **kwargs):  # noqa: D102 - griffe hook
        if obj.docstring is not None:
            obj.docstring.value = rewrite(obj.docstring.value)
