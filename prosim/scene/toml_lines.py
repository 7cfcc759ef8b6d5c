"""Where things are written in a TOML file: every table header and ``key =`` indexed once,
so that an error can name its line in O(log n) however large the file (the reader used to
rescan the file for each material: 228 s for 20 000 of them).

tomllib, like every TOML parser in the standard library, gives values without their
positions; this index recovers them from the text.
"""
from __future__ import annotations

import re
from bisect import bisect_left, bisect_right
from typing import NamedTuple

# keys as the index finds them: bounded, and only at a line's start or after { or , so that no
# line (a long string, say) costs more than linear time to scan
BARE = r"[A-Za-z0-9_-]{1,200}|\"[^\"\n]{0,200}\"|'[^'\n]{0,200}'"
DOTTED = rf"(?:{BARE})(?:[ \t]{{0,20}}\.[ \t]{{0,20}}(?:{BARE})){{0,20}}"
HEADER = re.compile(rf"\s*(\[\[?)\s*({DOTTED})\s*\]\]?\s*(?:#.*)?$")
KEY = re.compile(rf"(?:^|[{{,])\s*({DOTTED})\s*=")
PART = re.compile(BARE)


def key_parts(dotted: str) -> tuple[str, ...]:
    if not any(c in dotted for c in ".\"'"):
        return (dotted,)
    return tuple(p.strip("\"'") for p in PART.findall(dotted))


class TomlLines:
    """The file's lines, with every table header and every ``key =`` indexed once: finding
    where something is written costs O(log n) rather than a scan of the file.

    Lines are numbered from 1 and split at newlines only, as TOML counts them.
    """

    def __init__(self, text: str):
        self.lines = [line.rstrip("\r") for line in text.split("\n")]
        self.headers: dict[tuple, list[int]] = {}   # (is [[array]], key parts) -> lines
        self.header_at: dict[int, tuple[str, ...]] = {}
        self.keys: dict[str, list[int]] = {}        # key -> lines with "key =", ascending
        for number, line in enumerate(self.lines, 1):
            header = HEADER.match(line) if line.lstrip().startswith("[") else None
            if header:
                parts = key_parts(header.group(2))
                self.headers.setdefault((header.group(1) == "[[", parts), []).append(number)
                self.header_at[number] = parts
                continue
            for match in KEY.finditer(line):
                for part in key_parts(match.group(1)):
                    self.keys.setdefault(part, []).append(number)
        self.starts = sorted(self.header_at)
        self.end = len(self.lines) + 1

    def header(self, parts: tuple, array: bool = False) -> int | None:
        lines = self.headers.get((array, parts))
        return lines[0] if lines else None

    def headers_between(self, parts: tuple, start: int, stop: int, array=True) -> list[int]:
        """Lines of the ``[[parts]]`` (or ``[parts]``) headers in [start, stop)."""
        lines = self.headers.get((array, parts), [])
        return lines[bisect_left(lines, start):bisect_left(lines, stop)]

    def key(self, name: str, start: int, stop: int) -> int | None:
        """The first line in [start, stop) where ``name =`` is written."""
        lines = self.keys.get(name, [])
        i = bisect_left(lines, start)
        return lines[i] if i < len(lines) and lines[i] < stop else None

    def section_end(self, line: int) -> int:
        """Where the table whose header is on ``line`` ends: the next header that is not one
        of its sub-tables (the file's end if none)."""
        parts = self.header_at.get(line, ())
        i = bisect_right(self.starts, line)
        while (parts and i < len(self.starts) and len(self.header_at[self.starts[i]]) > len(parts)
               and self.header_at[self.starts[i]][:len(parts)] == parts):
            i += 1
        return self.starts[i] if i < len(self.starts) else self.end

    def top_end(self) -> int:
        """Where the top-level keys end: the first header."""
        return self.starts[0] if self.starts else self.end

    def elements(self, line: int, key: str, col: int = 0) -> list[tuple[int, int]]:
        """(line, column) where each element of the inline array ``key = [...]`` begins, the
        array written on ``line`` from column ``col`` on ([] if it is not there): brackets
        counted, strings and comments skipped."""
        match = re.compile(rf"(?:^|[\s{{,.\"']){re.escape(key)}[\"']?\s*=\s*\[").search(
            self.lines[line - 1], col)
        if match is None:
            return []
        rows, depth, expect = [], 1, True
        row, col = line - 1, match.end()
        while row < len(self.lines):
            text = self.lines[row]
            if col >= len(text) or text[col] == "#":
                row, col = row + 1, 0
                continue
            char = text[col]
            if char.isspace():
                col += 1
                continue
            if depth == 1 and expect and char != "]":
                rows.append((row + 1, col))
                expect = False
            if char in "\"'":
                row, col = self._after_string(row, col)
                continue
            if char in "[{":
                depth += 1
            elif char in "]}":
                depth -= 1
                if depth == 0:
                    return rows
            elif char == "," and depth == 1:
                expect = True
            col += 1
        return rows

    def _after_string(self, row: int, col: int) -> tuple[int, int]:
        text = self.lines[row]
        quote = text[col:col + 3] if text[col:col + 3] in ('"""', "'''") else text[col]
        col += len(quote)
        while row < len(self.lines):
            text = self.lines[row]
            while col < len(text):
                if text[col] == "\\" and quote[0] == '"':
                    col += 2
                elif text.startswith(quote, col):
                    return row, col + len(quote)
                else:
                    col += 1
            if len(quote) == 1:
                return row, col
            row, col = row + 1, 0
        return row, col


class Span(NamedTuple):
    """Where a table is written: in lines [start, stop), from column ``col`` of line start;
    ``parts`` is its header's key, None when it is written inline."""

    start: int
    stop: int
    parts: tuple | None = None
    col: int = 0
