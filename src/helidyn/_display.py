"""Short text and HTML views of results for the REPL and notebooks (``__repr__``, ``_repr_html_``).

A repr is one line of at most :data:`REPR_LIMIT` characters; the HTML view is a plain ``<table>``
(no style sheet, no script), so it renders the same in Jupyter, VS Code and a static page.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from html import escape

#: the longest repr of a result (characters)
REPR_LIMIT = 300

_CELL = "style='text-align:left'"


def clip(text: str, limit: int = REPR_LIMIT) -> str:
    """``text`` cut to ``limit`` characters (with "..." and the closing bracket kept)."""
    text = " ".join(str(text).split())
    if len(text) <= limit:
        return text
    tail = text[-1] if text[-1] in ">)]" else ""
    return text[: limit - 3 - len(tail)] + "..." + tail


def number(v: object, spec: str = ".4g") -> str:
    """A number for a table: ``spec`` formatting, "-" for None and NaN, "inf" kept."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, complex):
        return f"{v.real:{spec}} {'+' if v.imag >= 0 else '-'} {abs(v.imag):{spec}}i"
    try:
        f = float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(f):
        return "-"
    return f"{f:{spec}}"


def facts_table(caption: str, rows: Iterable[tuple[str, object]]) -> str:
    """A two-column HTML table: label, value."""
    body = "".join(f"<tr><th {_CELL}>{escape(str(k))}</th><td {_CELL}>{escape(str(v))}</td></tr>" for k, v in rows)
    return f"<table><caption>{escape(caption)}</caption>{body}</table>"


def grid_table(caption: str, header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """An HTML table with a header row; the cells as given (strings) or formatted numbers."""
    head = "".join(f"<th>{escape(str(h))}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{escape(c if isinstance(c, str) else number(c))}</td>" for c in row) + "</tr>"
        for row in rows
    )
    return f"<table><caption>{escape(caption)}</caption><tr>{head}</tr>{body}</table>"


def need_pandas(what: str):
    """pandas, or an ImportError naming the extra that installs it."""
    try:
        import pandas
    except ImportError:
        raise ImportError(f"{what} needs pandas: pip install 'helidyn[pandas]'") from None
    return pandas
