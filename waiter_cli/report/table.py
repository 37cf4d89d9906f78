"""The document model of waiter's tables and reports: a document is a list of blocks.

Blocks are plain dataclasses (``Heading``, ``Paragraph``, ``Bullets``, ``Image``, ``Video``,
``Table``, ``Html``: raw HTML with a text form for the other formats);
text in them may hold inline ```code```, ``**bold**`` and ``[text](href)`` spans. Table
cells are strings, numbers or None; numbers keep their value (``tables.json`` is data)
and are formatted when rendered (``Table.digits``). Renderers: :mod:`waiter_cli.report.render`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Union

Cell = Union[str, float, int, None]
MISSING = "—"  # how a missing or non-finite number is shown


@dataclass
class Heading:
    text: str
    level: int = 1


@dataclass
class Paragraph:
    text: str


@dataclass
class Bullets:
    items: list[str]


@dataclass
class Image:
    """A picture; ``caption`` (a sentence) is shown under it, else ``alt``."""

    src: str
    alt: str = ""
    caption: str = ""


@dataclass
class Video:
    """A clip (an MP4 file, ``src`` relative to the document), shown with ``caption`` under it:
    a ``<video>`` in HTML, a link elsewhere."""

    src: str
    caption: str = ""


@dataclass
class Table:
    """``align``: "l"/"r"/"c" per column (default: a column with any text left, else right;
    None is a missing number); ``digits``: decimal places per column for float cells (None:
    as is); ``notes`` follow the table; ``fold``: a long table (e.g. one row per trial) shown
    folded where the format can (``<details>`` in HTML; as is in Markdown and LaTeX)."""

    columns: list[str]
    rows: list[list[Cell]]
    caption: str = ""
    align: list[str] | None = None
    notes: list[str] = field(default_factory=list)
    digits: list[int | None] | None = None
    fold: bool = False

    def alignment(self) -> list[str]:
        if self.align is not None:
            return list(self.align) + ["l"] * (len(self.columns) - len(self.align))
        return ["l" if any(isinstance(r[i], str) for r in self.rows if i < len(r)) else "r"
                for i in range(len(self.columns))]

    def text_rows(self) -> list[list[str]]:
        """The cells as shown, every row as wide as the header."""
        n = len(self.columns)
        digits = list(self.digits or []) + [None] * n
        return [[cell_text(r[i] if i < len(r) else "", digits[i]) for i in range(n)] for r in self.rows]


@dataclass
class Html:
    """Raw HTML (e.g. py_trees' tree), written verbatim into the HTML page; elsewhere ``text``
    (if any) as a preformatted block."""

    html: str
    text: str = ""


Block = Union[Heading, Paragraph, Bullets, Image, Video, Table, Html]
TYPES: dict[str, type] = {"heading": Heading, "paragraph": Paragraph, "bullets": Bullets, "image": Image,
                          "video": Video, "table": Table, "html": Html}


def num(v) -> float | None:
    """``v`` as a finite float, or None (missing, empty, not a number, NaN/inf)."""
    if v is None or v == "" or isinstance(v, bool):
        return None
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def cell_text(v: Cell, digits: int | None = None) -> str:
    """One cell as text: floats with ``digits`` decimals, missing numbers as ``MISSING``."""
    if v is None:
        return MISSING
    if isinstance(v, float):
        if not math.isfinite(v):
            return MISSING
        return f"{v:.{digits}f}" if digits is not None else f"{v:.6g}"
    return str(v)


def _json_cell(v: Cell) -> Cell:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item"):  # numpy scalars
        return _json_cell(v.item())
    return v


def to_dict(blocks: list[Block]) -> dict:
    """The document as JSON-able data (non-finite numbers become null)."""
    out = []
    for b in blocks:
        name = next(k for k, t in TYPES.items() if isinstance(b, t))
        d = asdict(b)
        if name == "table":
            d["rows"] = [[_json_cell(v) for v in r] for r in d["rows"]]
        out.append({"type": name, **d})
    return {"blocks": out}


def from_dict(data: dict) -> list[Block]:
    """The inverse of :func:`to_dict`."""
    blocks = []
    for d in data["blocks"]:
        d = dict(d)
        blocks.append(TYPES[d.pop("type")](**d))
    return blocks
