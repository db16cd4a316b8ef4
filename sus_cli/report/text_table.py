"""Tables that draw themselves as rich would, without importing rich when the output is plain.

A command's table (modes, tf, noise, shape, equilibrium) is a :class:`TextTable`, built like a
``rich.table.Table`` from the few features sus uses: a title, a caption, columns with a header,
a justification and a style, rows of strings. Printed to a terminal it becomes that rich Table
(colours and styles). Printed anywhere else (a pipe, a file, a test) rich would write plain
text; :meth:`TextTable.plain` writes the same characters itself, ~1 ms instead of rich's ~15 ms
import and ~25 ms of layout for a 24-mode table. It follows rich 13–15's rules for a table with
the default box (HEAVY_HEAD), padding (0, 1) and column options: each column as wide as its
widest line, the widest wrappable columns narrowed first when the table is wider than the
console, word wrapping, the title and caption centred over the table. Anything outside those
rules (markup or emoji codes, control characters or wide characters, a column narrower than one
character, a word wider than its column) returns None and the caller lets rich draw it;
``tests/test_text_table.py`` compares the two on every command's tables at many widths and on
random tables.
"""

from __future__ import annotations

import os
import sys

# Characters one cell wide in every terminal (rich's cell_len gives 1 for each: the test checks);
# a table with any other character is drawn by rich.
_NARROW = frozenset(chr(c) for c in range(0x20, 0x7F)) | frozenset("≥≤–—→←°√·×±µμπΩλθφ…’″′∂ΔΣ²³")


class TextTable:
    """The subset of ``rich.table.Table`` that sus's command tables use."""

    def __init__(self, title: str | None = None, caption: str | None = None):
        self.title = title
        self.caption = caption
        self.columns: list[tuple[str, str, str | None]] = []   # (header, justify, style)
        self.rows: list[tuple[str, ...]] = []

    def add_column(self, header: str = "", justify: str = "left", style: str | None = None) -> None:
        self.columns.append((header, justify, style))

    def add_row(self, *cells: str) -> None:
        if len(cells) != len(self.columns):
            raise ValueError(f"a row of {len(cells)} cells in a table of {len(self.columns)} columns")
        self.rows.append(tuple(cells))

    def __rich__(self):   # rich prints a TextTable as the rich Table it stands for
        return self.to_rich()

    def to_rich(self):
        """The same table as a ``rich.table.Table``."""
        from rich.table import Table

        table = Table(title=self.title, caption=self.caption)
        for header, justify, style in self.columns:
            table.add_column(header, justify=justify, style=style)
        for row in self.rows:
            table.add_row(*row)
        return table

    def plain(self, width: int) -> str | None:
        """The text rich prints for this table on a plain (not a terminal) console ``width``
        characters wide, or None where the table needs rich's own drawing."""
        headers = [h for h, _, _ in self.columns]   # (a column's style shows only on a terminal)
        texts = [t for t in (self.title, self.caption) if t] + headers + [c for row in self.rows for c in row]
        if not self.columns or not all(_plain_text(t) for t in texts):
            return None
        columns = [[header, *(row[i] for row in self.rows)] for i, header in enumerate(headers)]
        widths = _column_widths(columns, width - len(headers) - 1)   # the borders: one more than the columns
        if widths is None:
            return None
        cells = []   # per row, per column: the cell's lines (padding included)
        for r, row in enumerate([headers, *self.rows]):
            rendered = []
            for text, w, (_, justify, _) in zip(row, widths, self.columns):
                lines = _wrap(text, w - 2, justify)
                if lines is None:
                    return None
                rendered.append([" " + line + " " for line in lines])
            height = max(len(c) for c in rendered)
            blank = [[" " * w] * (height - len(c)) for c, w in zip(rendered, widths)]
            # the header's cells sit at the bottom of their row, the others at the top
            cells.append([b + c if r == 0 else c + b for c, b in zip(rendered, blank)])
        table_width = sum(widths) + len(widths) + 1
        out = []
        if self.title:
            title = _wrap(self.title, table_width, "center")
            if title is None:
                return None
            out += title
        out.append("┏" + "┳".join("━" * w for w in widths) + "┓")
        for r, row in enumerate(cells):
            bar = "┃" if r == 0 else "│"
            out += [bar + bar.join(c[i] for c in row) + bar for i in range(len(row[0]))]
            if r == 0:
                out.append("┡" + "╇".join("━" * w for w in widths) + "┩")
        out.append("└" + "┴".join("─" * w for w in widths) + "┘")
        if self.caption:
            caption = _wrap(self.caption, table_width, "center")
            if caption is None:
                return None
            out += caption
        return "".join(line + "\n" for line in out)


def _plain_text(text: str) -> bool:
    """True for text rich shows as it is: no markup, no emoji codes, one cell per character."""
    return "[" not in text and _NARROW.issuperset(text) and not _emoji_code(text)


def _emoji_code(text: str) -> bool:
    """Whether rich's emoji pattern ``(:(\\S*?)(?:(?:\\-)(emoji|text))?:)`` matches: two colons
    with no space between them (the only space in plain text is " ")."""
    between = text.split(":")[1:-1]
    return any(" " not in part for part in between)


def _words(text: str):
    """rich's words for wrapping (its pattern ``\\s*\\S+\\s*``, the only space being " "):
    (start, word with the spaces around it)."""
    start, end = 0, len(text)
    while True:
        i = start
        while i < end and text[i] == " ":
            i += 1
        if i == end:
            return
        i = text.find(" ", i)
        i = end if i < 0 else i
        while i < end and text[i] == " ":
            i += 1
        yield start, text[start:i]
        start = i


def _measure(text: str, limit: int) -> tuple[int, int]:
    """rich's Measurement.get of a padded cell (padding 1 each side) within ``limit`` cells:
    (the widest word, the widest line), both with the padding."""
    if limit < 1:
        return 0, 0
    if limit - 2 < 1:
        return limit, limit
    widest_line = len(text)
    words = text.split()
    low, high = (max(len(w) for w in words) if words else widest_line), widest_line
    high = min(high, limit)
    low = min(max(0, min(low, limit)), high)
    if high < 1:
        low = high = 0
    low, high = min(low + 2, limit), min(high + 2, limit)
    return (0, 0) if high < 1 else (min(low, high), high)


def _column_widths(columns: list[list[str]], limit: int) -> list[int] | None:
    """rich's Table._calculate_column_widths for flexible, wrappable columns (padding included),
    or None where a column would be narrower than one character plus its padding."""
    if limit < 1:
        return None
    widths = [max(_measure(t, limit)[1] for t in col) or 1 for col in columns]
    if sum(widths) > limit:
        widths = _collapse(widths, limit)
        if sum(widths) > limit:
            widths = _ratio_reduce(sum(widths) - limit, [1] * len(widths), widths, widths)
        widths = [max(_measure(t, w)[1] for t in col) if w >= 1 else 0 for col, w in zip(columns, widths)]
    return widths if all(w >= 3 for w in widths) else None


def _collapse(widths: list[int], limit: int) -> list[int]:
    """rich's Table._collapse_widths, every column wrappable: narrow the widest columns first."""
    total = sum(widths)
    excess = total - limit
    while total and excess > 0:
        widest = max(widths)
        second = max((w for w in widths if w != widest), default=0)
        ratios = [1 if w == widest else 0 for w in widths]
        if not widest - second:
            break
        widths = _ratio_reduce(excess, ratios, [min(excess, widest - second)] * len(widths), widths)
        total = sum(widths)
        excess = total - limit
    return widths


def _ratio_reduce(total: int, ratios: list[int], maximums: list[int], values: list[int]) -> list[int]:
    """rich's _ratio.ratio_reduce: take ``total`` off ``values`` in proportion to ``ratios``."""
    ratios = [r if m else 0 for r, m in zip(ratios, maximums)]
    total_ratio = sum(ratios)
    if not total_ratio:
        return values[:]
    remaining = total
    result = []
    for ratio, maximum, value in zip(ratios, maximums, values):
        if ratio and total_ratio > 0:
            distributed = min(maximum, round(ratio * remaining / total_ratio))
            result.append(value - distributed)
            remaining -= distributed
            total_ratio -= ratio
        else:
            result.append(value)
    return result


def _wrap(text: str, width: int, justify: str) -> list[str] | None:
    """rich's Text.wrap (then the cell's padding to ``width``) for text whose every word fits:
    the lines, each ``width`` characters; None if a word is wider than ``width``."""
    if width < 1:
        return None
    breaks, offset = [], 0
    for start, word in _words(text):
        length = len(word.rstrip())
        if length > width:
            return None   # rich would cut it with an ellipsis or fold it
        if width - offset >= length:
            offset += len(word)
        elif offset and start:
            breaks.append(start)
            offset = len(word)
    bounds = [0, *breaks, len(text)]
    lines = [text[a:b] for a, b in zip(bounds, bounds[1:])] if breaks else [text]
    out = []
    for line in lines:
        if len(line) > width:   # rich's rstrip_end: spaces beyond the width go
            spaces = len(line) - len(line.rstrip(" "))
            line = line[:len(line) - min(spaces, len(line) - width)]
        if justify in ("right", "center"):
            line = line.rstrip()
        if len(line) > width or justify not in ("left", "right", "center"):
            return None   # rich would cut it with an ellipsis
        if justify == "right":
            line = line.rjust(width)
        elif justify == "center":
            line = (" " * ((width - len(line)) // 2) + line).ljust(width)
        else:
            line = line.ljust(width)
        out.append(line)
    return out


def plain_console_width(stream=None) -> int | None:
    """The width rich's Console would use for ``stream`` (default stdout) if it would write
    plain text there (not a terminal, UTF-8), else None: then rich must draw (colours, or an
    environment that asks for them)."""
    stream = sys.stdout if stream is None else stream
    env = os.environ
    if any(k in env for k in ("TTY_COMPATIBLE", "FORCE_COLOR", "TTY_INTERACTIVE", "JUPYTER_COLUMNS",
                              "JUPYTER_LINES", "DATABRICKS_RUNTIME_VERSION")) or "IPython" in sys.modules \
            or sys.platform == "win32":   # Windows: rich's legacy console rules (a column less, other boxes)
        return None
    try:
        if stream.isatty():
            return None
    except (AttributeError, ValueError):
        return None
    if not (getattr(stream, "encoding", None) or "utf-8").lower().startswith("utf"):
        return None   # rich would draw the box in ASCII
    columns = env.get("COLUMNS")
    if columns is not None and columns.isdigit():
        return int(columns)
    width = None
    for fd in (0, 1, 2):   # rich asks stdin, stdout and stderr in turn
        try:
            width = os.get_terminal_size(fd)[0]
        except (AttributeError, ValueError, OSError):
            continue
        break
    return width or 80
