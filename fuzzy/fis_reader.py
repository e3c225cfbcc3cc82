"""Line-numbered parsing of ``.fis`` text: sections, membership functions, rules and notes."""

from __future__ import annotations

import re
from functools import partial
from typing import Any

from fuzzy.interchange import (
    MAX_POINTS,
    build_partition,
    finite_number,
    format_errors,
    lower_triangle,
)
from fuzzy.sets import Triangle


class FisFormatError(ValueError):
    """A ``.fis`` text that this reader cannot turn into a controller (message: file:line)."""


_SECTION = re.compile(r"^\[(\w+)\]$")
_KEY = re.compile(r"^(\w+)\s*=\s*(.*)$")
_NOTE = re.compile(r"^%\s*it2rrr\.(\w+)\s*=\s*(\S+)\s*$")
_STRING = re.compile(r"^'([^']*)'$")
_VECTOR = re.compile(r"^\[([^\]]*)\]$")
_MF = re.compile(r"^'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]\s*(.*)$")
_TYPE2_TAIL = re.compile(r"^,\s*([^,\[\]\s]+)\s*,\s*(\[[^\]]*\]|[^,\[\]\s]+)$")
_RULE = re.compile(r"^([^,]*),([^(]*)\(([^)]*)\)\s*:\s*(\S+)$")
_INTEGER = re.compile(r"[+-]?[0-9]+")  # ASCII only: int() also reads other scripts' digits


class _Reader:
    """Line-numbered access to the parsed sections, with errors naming file and line."""

    def __init__(self, text: str, source: str) -> None:
        self.source = source
        self.sections: dict[str, dict[str, tuple[str, int]]] = {}
        self.rules: list[tuple[str, int]] = []
        self.notes: dict[str, tuple[str, int]] = {}
        current = None
        for number, raw in enumerate(text.splitlines(), 1):
            line = raw.strip()
            if not line:
                continue
            if line.startswith("%"):
                note = _NOTE.match(line)
                if note:
                    self._once(self.notes, note.group(1), "note it2rrr.", number)
                    self.notes[note.group(1)] = (note.group(2), number)
                continue
            header = _SECTION.match(line)
            if header:
                current = header.group(1)
                if current in self.sections:
                    self.fail(number, f"section [{current}] appears twice")
                self.sections[current] = {}
            elif current == "Rules":
                self.rules.append((line, number))
            elif current is None:
                self.fail(number, f"{line!r} comes before any [Section]")
            else:
                entry = _KEY.match(line)
                if not entry:
                    self.fail(number, f"expected Key=Value in [{current}], got {line!r}")
                self._once(self.sections[current], entry.group(1), f"[{current}] ", number)
                self.sections[current][entry.group(1)] = (entry.group(2).strip(), number)

    def _once(self, seen: dict[str, tuple[str, int]], key: str, where: str, number: int) -> None:
        if key in seen:  # which one would win is no reading of the file: refuse both
            self.fail(number, f"{where}{key} is given twice (first on line {seen[key][1]})")

    def fail(self, line: int | None, message: str):
        where = self.source if line is None else f"{self.source}:{line}"
        raise FisFormatError(f"{where}: {message}")

    def section(self, name: str) -> dict[str, tuple[str, int]]:
        if name not in self.sections:
            self.fail(None, f"missing section [{name}]")
        return self.sections[name]

    def value(self, section: str, key: str) -> tuple[str, int]:
        entries = self.section(section)
        if key not in entries:
            self.fail(None, f"[{section}] has no {key}")
        return entries[key]

    def string(self, section: str, key: str) -> tuple[str, int]:
        raw, line = self.value(section, key)
        match = _STRING.match(raw)
        if not match:
            self.fail(line, f"{key} must be a quoted string, got {raw!r}")
        return match.group(1), line

    def integer(self, raw: str, line: int, what: str) -> int:
        if not _INTEGER.fullmatch(raw) or len(raw) > 18:  # 18 digits: far from int's own limit
            self.fail(line, f"{what} must be an integer (ASCII digits), got {raw[:40]!r}")
        return int(raw)

    def points(self, raw: str, line: int, what: str) -> int:
        count = self.integer(raw, line, what)
        if count > MAX_POINTS:
            self.fail(line, f"{what} = {count} is more than the {MAX_POINTS} points read")
        return count

    def number(self, raw: str, line: int, what: str) -> float:
        return finite_number(raw, lambda m: self.fail(line, f"{what} must be {m}, got {raw!r}"))

    def vector(self, raw: str, line: int, what: str) -> list[float]:
        match = _VECTOR.match(raw.strip())
        body = match.group(1) if match else raw
        tokens = body.replace(",", " ").split()
        return [self.number(t, line, what) for t in tokens]


def _read_variable(reader: _Reader, section: str, field: str, it2: bool):
    """Labels, upper and lower triangles of one [InputN]/[OutputN] section."""
    raw, line = reader.value(section, "Range")
    if reader.vector(raw, line, "Range") != [-1.0, 1.0]:
        reader.fail(line, f"Range must be [-1 1] (the normalised universe of {field}), got {raw}")
    raw, line = reader.value(section, "NumMFs")
    n = reader.integer(raw, line, "NumMFs")
    labels, uppers, lowers = [], [], []
    for i in range(1, n + 1):
        raw, line = reader.value(section, f"MF{i}")
        mf = _MF.match(raw)
        if not mf:
            reader.fail(line, f"MF{i} must read 'label':'trimf',[a b c], got {raw!r}")
        label, shape, params, tail = mf.groups()
        if shape != "trimf":
            reader.fail(line, f"MF{i} has MF type {shape!r}; only 'trimf' is supported")
        abc = reader.vector(params, line, f"MF{i} parameter")
        if len(abc) != 3:
            reader.fail(line, f"MF{i}: a trimf has 3 parameters [a b c], got {len(abc)}")
        with format_errors(FisFormatError, partial(reader.fail, line), f"MF{i}: "):
            upper = Triangle(*abc)
            lower = None
            if it2:
                extra = _TYPE2_TAIL.match(tail.strip())
                if not extra:
                    reader.fail(line, f"MF{i} of a type-2 FIS needs ',Scale,[LagL LagR]'")
                scale = reader.number(extra.group(1), line, f"MF{i} scale")
                lags = reader.vector(extra.group(2), line, f"MF{i} lag")
                lower = lower_triangle(abc, scale, lags)
            elif tail.strip():
                reader.fail(line, f"MF{i}: unexpected {tail.strip()!r} after [a b c] (type-1 FIS)")
        labels.append(label)
        uppers.append(upper)
        lowers.append(lower)
    count_line = reader.value(section, "NumMFs")[1]
    n_lines = sum(1 for key in reader.section(section) if re.fullmatch(r"MF\d+", key))
    if n_lines != n:
        reader.fail(count_line, f"NumMFs={n} but [{section}] has {n_lines} MF lines")
    fail = partial(reader.fail, count_line)
    lows = lowers if it2 else None
    return build_partition(labels, uppers, lows, lambda m: fail(f"the sets of [{section}]: {m}"))


def _read_rules(reader: _Reader, parts: dict[str, Any]) -> tuple[tuple[str, ...], ...]:
    n_e, n_de = len(parts["error"].labels), len(parts["error_rate"].labels)
    out = parts["output"].labels
    reader.section("Rules")
    table: list[list[str | None]] = [[None] * n_e for _ in range(n_de)]
    for text, line in reader.rules:
        match = _RULE.match(text)
        if not match:
            reader.fail(line, f"a rule reads 'i j, k (weight) : connection', got {text!r}")
        ante, cons, weight, connection = (g.strip() for g in match.groups())
        indices = [reader.integer(t, line, "a rule index") for t in ante.split()]
        consequent = [reader.integer(t, line, "a rule index") for t in cons.split()]
        if len(indices) != 2 or len(consequent) != 1:
            reader.fail(line, "a rule needs two input indices and one output index")
        sizes = (n_e, n_de, len(out))
        for value, n, what in zip((*indices, *consequent), sizes, ("e", "de", "u"), strict=True):
            if not 1 <= value <= n:
                reader.fail(line, f"unknown rule index {value} of {what} (it has MFs 1..{n})")
        if reader.number(weight, line, "the rule weight") != 1.0:
            reader.fail(line, f"rule weight {weight}: only weight 1 is supported")
        if connection != "1":
            reader.fail(line, f"rule connection {connection}: only 1 (AND) is supported")
        c, r = indices[0] - 1, indices[1] - 1
        if table[r][c] is not None:
            reader.fail(line, f"a second rule for e = MF{c + 1}, de = MF{r + 1}")
        table[r][c] = out[consequent[0] - 1]
    raw, line = reader.value("System", "NumRules")
    if reader.integer(raw, line, "NumRules") != len(reader.rules):
        reader.fail(line, f"NumRules={raw} but [Rules] has {len(reader.rules)} rules")
    for r, row in enumerate(table):
        for c, cell in enumerate(row):
            if cell is None:
                reader.fail(None, f"no rule for e = MF{c + 1}, de = MF{r + 1} (a full table)")
    return tuple(tuple(row) for row in table)  # type: ignore[arg-type]


def _note(reader: _Reader, key: str, convert, default: Any = None):
    if key not in reader.notes:
        return default
    raw, line = reader.notes[key]
    return convert(raw, line, f"it2rrr.{key}")
