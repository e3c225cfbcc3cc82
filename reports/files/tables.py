"""The result-table format of ``results.json`` and of every stage record that holds tables.

A result table is a dict: ``id``, ``title``, ``paper_ref``, ``columns`` (each a ``key``, a
``label`` and its ``unit``), ``rows`` (keyed by column key) and ``notes``; the page renders
any of them the same way.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["col", "table"]


def col(key: str, label: str, unit: str | None) -> dict[str, Any]:
    """Return one column description of a result table.

    Parameters
    ----------
    key : str
        The key of the column's value in each row.
    label : str
        Its heading.
    unit : str or None
        The unit of its values (None: a name, a count or a ratio).
    """
    return {"key": key, "label": label, "unit": unit}


def table(table_id: str, title: str, columns: list[dict[str, Any]], rows: list[dict[str, Any]],
          *, paper_ref: str | None = None, notes: Sequence[str] = (), **extra: Any
          ) -> dict[str, Any]:  # fmt: skip
    """Return a result table: columns with units, rows keyed by column key, notes.

    Parameters
    ----------
    table_id : str
        The table's key in ``results.json``; the page's anchor is ``table-ID``.
    title : str
        Its caption.
    columns : list of dict
        Made by :func:`col`.
    rows : list of dict
        One dict per row, keyed by column key.
    paper_ref : str, optional
        The paper's table it reproduces (``"Table 5"``).
    notes : sequence of str
        Sentences shown under the table.
    **extra
        Further entries of the table (kept as they are).
    """
    return {"id": table_id, "title": title, "paper_ref": paper_ref, "columns": columns,
            "rows": rows, "notes": list(notes), **extra}  # fmt: skip
