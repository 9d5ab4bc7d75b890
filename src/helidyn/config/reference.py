"""The configuration reference, rendered from the schema as Markdown.

:func:`render_reference` turns :data:`helidyn.config.schema.SECTIONS` into one
Markdown table per section: key, description, symbol, Table J-1 mnemonic, unit,
allowed values, default, whether the parameter is in Table J-1, and the note on
where its value comes from.  The documentation page ``docs/configuration.md``
holds that text between :data:`BEGIN_MARKER` and :data:`END_MARKER`; the page
is refreshed with::

    python -m helidyn.config.reference docs/configuration.md

and checked (exit code 1 when out of date, nothing written) with ``--check``.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

from helidyn.config.schema import ALIASES, SECTIONS, Param

BEGIN_MARKER = "<!-- BEGIN GENERATED CONFIGURATION REFERENCE (helidyn.config.reference) -->"
END_MARKER = "<!-- END GENERATED CONFIGURATION REFERENCE -->"

SECTION_TITLES = {
    "main_rotor": "Main rotor",
    "tail_rotor": "Tail rotor",
    "mass": "Mass, inertia and centre of gravity",
    "fuselage": "Fuselage aerodynamics",
    "horizontal_stabilizer": "Horizontal stabilizer",
    "vertical_fin": "Vertical fin",
    "controls": "Controls: gearing, rigging, phasing and travel",
    "engine": "Engine, rotor inertia and governor",
    "interference": "Rotor-wake interference",
    "landing_gear": "Landing gear (a helidyn extension, not in the paper)",
}

_MD_SPECIAL = re.compile(r"([\\`*_\[\]|])")


def _text(s: str) -> str:
    """Free text safe inside a Markdown table cell."""
    s = _MD_SPECIAL.sub(r"\\\1", " ".join(str(s).split()))
    return s.replace("<", "&lt;").replace(">", "&gt;")


def _code(s: str) -> str:
    """Inline code (a symbol, key, unit or mnemonic); a dash when empty."""
    s = str(s)
    if not s or s == "-":
        return "–"
    return "`" + s.replace("|", "\\|") + "`"


def _num(v: float) -> str:
    return f"{v:g}"


def allowed_values(prm: Param) -> str:
    """The allowed values of a parameter, in interval notation (Markdown)."""
    if prm.kind == "str":
        return " or ".join(f"`{c}`" for c in prm.choices)
    if prm.kind == "vector4":
        return "4 numbers"
    lo, hi = prm.lo, prm.hi
    if lo == -math.inf and hi == math.inf:
        text = "any"
    elif hi == math.inf:
        text = ("> " if prm.lo_open else "≥ ") + _num(lo)
    elif lo == -math.inf:
        text = ("< " if prm.hi_open else "≤ ") + _num(hi)
    else:
        text = f"{'(' if prm.lo_open else '['}{_num(lo)}, {_num(hi)}{')' if prm.hi_open else ']'}"
    return text + (", integer" if prm.kind == "int" else "")


def default_value(prm: Param) -> str:
    """The default as written in a file, or "required"."""
    if prm.required:
        return "required"
    if isinstance(prm.default, str):
        return f'`"{prm.default}"`'
    if isinstance(prm.default, float):
        return f"`{prm.default:g}`"
    return f"`{prm.default}`"


def _description(prm: Param) -> str:
    text = prm.name
    if prm.description:
        text += ". " + prm.description
    return _text(text)


def render_section(section: str) -> str:
    """Markdown for one schema section: a heading and a table of its parameters."""
    title = SECTION_TITLES.get(section, section.replace("_", " ").capitalize())
    lines = [
        f"### `[{section}]`: {title}",
        "",
        "| key | description | symbol | mnemonic | unit | allowed | default | Table J-1 | notes |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for prm in SECTIONS[section]:
        lines.append(
            "| "
            + " | ".join(
                (
                    f"`{prm.key}`",
                    _description(prm),
                    _code(prm.symbol),
                    _code(prm.mnemonic),
                    _code(prm.unit),
                    allowed_values(prm),
                    default_value(prm),
                    "yes" if prm.table else "no",
                    _text(prm.source) if prm.source else "",
                )
            )
            + " |"
        )
    return "\n".join(lines)


def render_reference() -> str:
    """Markdown reference of every configuration parameter, in schema order."""
    n = sum(len(v) for v in SECTIONS.values())
    n_table = sum(p.table for v in SECTIONS.values() for p in v)
    parts = [
        f"{n} parameters in {len(SECTIONS)} sections; {n_table} are the entries of Table J-1 of "
        f"NASA TM-84281 (mnemonic given), {n - n_table} are parameters the model needs that the "
        'table does not list ("no" in the Table J-1 column; the notes say what the AH-1G value '
        'rest on).  Units are those of the aircraft file.  "required" parameters must be '
        "present in every file; the others take the default shown.",
        "",
    ]
    for section in SECTIONS:
        parts += [render_section(section), ""]
    parts += [
        "### Short names for overrides",
        "",
        "`Aircraft.replace`, `load_aircraft(..., overrides=...)` and `--set NAME=VALUE` accept "
        "`section.key`, a Table J-1 mnemonic (`WAITIC`, case-insensitive) or one of these "
        "aliases:",
        "",
        "| alias | parameter |",
        "|---|---|",
    ]
    parts += [f"| `{a}` | `{t}` |" for a, t in ALIASES.items()]
    return "\n".join(parts).rstrip() + "\n"


def generated_block() -> str:
    """The reference between its markers, as it appears in the page."""
    return f"{BEGIN_MARKER}\n\n{render_reference()}\n{END_MARKER}"


def extract_block(page: str) -> str:
    """The generated block of a page (markers included); ValueError if absent."""
    i, j = page.find(BEGIN_MARKER), page.find(END_MARKER)
    if i < 0 or j < i:
        raise ValueError(f"the page has no generated block between {BEGIN_MARKER!r} and {END_MARKER!r}")
    return page[i : j + len(END_MARKER)]


def update_page(path, check: bool = False) -> bool:
    """Replace the generated block of the page at ``path``; True if it was (or would be) changed."""
    path = Path(path)
    page = path.read_text(encoding="utf-8")
    old = extract_block(page)
    new = generated_block()
    if old == new:
        return False
    if not check:
        path.write_text(page.replace(old, new), encoding="utf-8")
    return True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m helidyn.config.reference",
        description="Refresh the generated configuration reference of a page.",
    )
    ap.add_argument("page", nargs="?", help="Markdown page with the markers; without it, print the reference")
    ap.add_argument("--check", action="store_true", help="only check; exit 1 if the page is out of date")
    args = ap.parse_args(argv)
    if args.page is None:
        sys.stdout.write(render_reference())
        return 0
    changed = update_page(args.page, check=args.check)
    if args.check:
        if changed:
            print(
                f"{args.page}: the configuration reference is out of date; run "
                f"python -m helidyn.config.reference {args.page}",
                file=sys.stderr,
            )
        return 1 if changed else 0
    print(f"{args.page}: {'updated' if changed else 'up to date'}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
