"""Element-by-element reading of an FML document: variables, their terms and the rule bases."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from functools import partial
from typing import Any

from fuzzy.fml_vocabulary import _SIDES, _VARIABLES, _q
from fuzzy.interchange import build_partition, finite_number, format_errors
from fuzzy.sets import Triangle


class FmlFormatError(ValueError):
    """An FML document that this reader cannot turn into a controller (names the element)."""


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _children(element: ET.Element, tag: str) -> list[ET.Element]:
    """Children named ``tag`` in the IEEE 1855 namespace (or in none, as some tools write)."""
    return [c for c in element if c.tag in (_q(tag), tag)]


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, message: str):
        raise FmlFormatError(f"{self.source}: {where}: {message}")

    def one(self, parent: ET.Element, tag: str, where: str) -> ET.Element:
        found = _children(parent, tag)
        if len(found) != 1:
            self.fail(where, f"expected one <{tag}>, found {len(found)}")
        return found[0]

    def attr(self, element: ET.Element, key: str, where: str, default: str | None = None) -> str:
        value = element.get(key, default)
        if value is None:
            self.fail(where, f"missing attribute {key!r}")
        return value

    def number(self, element: ET.Element, key: str, where: str, default: str | None = None):
        raw = self.attr(element, key, where, default)
        return finite_number(raw, lambda m: self.fail(where, f"attribute {key}={raw!r} is not {m}"))

    def text(self, parent: ET.Element, tag: str, where: str) -> str:
        return (self.one(parent, tag, where).text or "").strip()


def _triangle(reader: _Reader, term: ET.Element, where: str) -> Triangle:
    shapes = [c for c in term if _local(c.tag) != "annotation"]
    if len(shapes) != 1:
        reader.fail(where, f"expected one shape element, found {len(shapes)}")
    shape = shapes[0]
    kind = _local(shape.tag)
    at = f"{where}/<{kind}>"
    with format_errors(FmlFormatError, partial(reader.fail, at)):
        if kind == "triangularShape":
            return Triangle(*(reader.number(shape, f"param{i}", at) for i in (1, 2, 3)))
        if kind == "pointSetShape":
            method = shape.get("interpolationMethod", "linear")
            points = _children(shape, "point")
            if method != "linear" or len(points) != 3:
                reader.fail(at, "only a linear pointSetShape of 3 points (a triangle) is supported")
            xs = [reader.number(p, "x", f"{at}/<point>") for p in points]
            ys = [reader.number(p, "y", f"{at}/<point>") for p in points]
            if ys[0] != 0.0 or ys[2] != 0.0:
                reader.fail(at, f"a triangle's end points have y = 0, got {ys[0]!r} and {ys[2]!r}")
            return Triangle(xs[0], xs[1], xs[2], ys[1])
    reader.fail(at, f"shape <{kind}> is not supported (triangularShape or pointSetShape)")


def _variables(reader: _Reader, kb: ET.Element, it2: bool) -> dict[str, Any]:
    found = {v.get("name"): v for v in _children(kb, "fuzzyVariable")}
    parts: dict[str, Any] = {}
    for var, field, io in _VARIABLES:
        where = f"<fuzzyVariable name={var!r}>"
        if var not in found:
            reader.fail("<knowledgeBase>", f"missing element {where}")
        element = found[var]
        if reader.attr(element, "type", where, "input").lower() != io:
            reader.fail(where, f"type must be {io!r}")
        for key, want in (("domainleft", -1.0), ("domainright", 1.0)):
            if reader.number(element, key, where) != want:
                reader.fail(where, f"{key} must be {want} (the normalised universe)")
        terms = {}
        for term in _children(element, "fuzzyTerm"):
            term_name = reader.attr(term, "name", f"{where}/<fuzzyTerm>")
            at = f"{where}/<fuzzyTerm name={term_name!r}>"
            if term.get("complement", "false").lower() != "false":
                reader.fail(at, "complemented terms are not supported")
            if term_name in terms:  # names are xs:ID: the last would silently win
                reader.fail(at, "a second term of this name (term names are unique)")
            terms[term_name] = _triangle(reader, term, at)
        prefix = f"{var}_"
        if not all(t.startswith(prefix) for t in terms):
            reader.fail(where, f"every term name must start with {prefix!r}, got {list(terms)}")
        if not it2:
            labels = tuple(t[len(prefix) :] for t in terms)
            sets = (tuple(terms.values()), None)
        else:
            labels = tuple(t[len(prefix) : -len("_upper")] for t in terms if t.endswith("_upper"))
            lowers = {f"{prefix}{lab}_lower" for lab in labels}
            if not lowers <= set(terms) or 2 * len(labels) != len(terms):
                reader.fail(where, "an IT2 variable needs one _upper and one _lower term per label")
            sets = tuple(tuple(terms[f"{prefix}{lab}_{s}"] for lab in labels) for s in _SIDES)
        parts[field] = build_partition(labels, *sets, partial(reader.fail, where))
    return parts


def _rule_table(reader: _Reader, base: ET.Element, parts: dict[str, Any], suffix: str, where: str):
    for key in ("activationMethod", "andMethod"):
        if reader.attr(base, key, where, "MIN").upper() != "MIN":
            reader.fail(where, f"{key} must be MIN")
    labels = {var: parts[field].labels for var, field, _ in _VARIABLES}
    table: list[list[str | None]] = [[None] * len(labels["e"]) for _ in labels["de"]]
    rules = _children(base, "rule")
    for rule in rules:
        at = f"{where}/<rule name={rule.get('name')!r}>"
        if reader.attr(rule, "connector", at, "and").lower() != "and":
            reader.fail(at, "only the connector 'and' is supported")
        if reader.attr(rule, "andMethod", at, "MIN").upper() != "MIN":
            reader.fail(at, "andMethod must be MIN")
        if reader.number(rule, "weight", at, "1.0") != 1.0:
            reader.fail(at, "only weight 1.0 is supported")
        then = reader.one(reader.one(rule, "consequent", at), "then", f"{at}/<consequent>")
        antecedent = reader.one(rule, "antecedent", at)
        clauses = _children(antecedent, "clause") + _children(then, "clause")
        picked: dict[str, str] = {}
        for clause in clauses:
            var = reader.text(clause, "variable", f"{at}/<clause>")
            term = reader.text(clause, "term", f"{at}/<clause>")
            label = term[len(var) + 1 : len(term) - len(suffix)] if term.endswith(suffix) else None
            if var not in labels or var in picked or not term.startswith(f"{var}_"):
                reader.fail(f"{at}/<clause>", f"unexpected clause {var} is {term}")
            if label not in labels[var]:
                reader.fail(f"{at}/<clause>", f"unknown term {term!r} of {var}")
            picked[var] = label
        if set(picked) != set(labels):
            reader.fail(at, "a rule needs the clauses e and de (antecedent) and u (consequent)")
        r, c = labels["de"].index(picked["de"]), labels["e"].index(picked["e"])
        if table[r][c] is not None:
            reader.fail(at, f"a second rule for e is {picked['e']}, de is {picked['de']}")
        table[r][c] = picked["u"]
    if any(cell is None for row in table for cell in row):
        shape = f"{len(table)} x {len(table[0])}"
        reader.fail(where, f"{len(rules)} rules do not fill the {shape} table")
    return tuple(tuple(row) for row in table)
