"""The rule base: the paper's Table 1 as data, and its validation.

``RULE_TABLE[r][c]`` is the consequent (output label) of the rule
"if error rate is ``LABELS[r]`` and error is ``LABELS[c]``": rows are the error rate
(Delta e), columns the error (e), exactly as printed in the paper's Table 1.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["RULE_TABLE", "validate_rule_table", "rules_by_consequent"]

#: Table 1 of the paper: rows = error rate (NB..PB), columns = error (NB..PB).
RULE_TABLE: tuple[tuple[str, ...], ...] = (
    ("PB", "PB", "PB", "PB", "PM", "PS", "Z"),
    ("PB", "PB", "PB", "PM", "PS", "Z", "NS"),
    ("PB", "PM", "PM", "PS", "Z", "NS", "NS"),
    ("PM", "PM", "PS", "Z", "NS", "NM", "NM"),
    ("PS", "PS", "Z", "NS", "NM", "NM", "NB"),
    ("PS", "Z", "NS", "NM", "NB", "NB", "NB"),
    ("Z", "NS", "NM", "NB", "NB", "NB", "NB"),
)


def validate_rule_table(
    table: Sequence[Sequence[str]],
    error_labels: Sequence[str],
    rate_labels: Sequence[str],
    output_labels: Sequence[str],
) -> tuple[tuple[str, ...], ...]:
    """Check a rule table's shape and labels and return it as a tuple of tuples.

    Parameters
    ----------
    table : sequence of sequence of str, shape (n_rate, n_error)
        Consequent labels; rows follow ``rate_labels``, columns ``error_labels``.
    error_labels, rate_labels, output_labels : sequence of str
        Labels of the error, error-rate and output partitions.

    Returns
    -------
    tuple of tuple of str, shape (n_rate, n_error)

    Raises
    ------
    ValueError
        If the table is not ``len(rate_labels)`` rows of ``len(error_labels)`` entries,
        or names an output label that the output partition does not have.
    """
    if hasattr(table, "tolist") and not isinstance(table, str):
        table = table.tolist()  # numpy array of labels
    if isinstance(table, str) or not isinstance(table, Sequence):
        raise ValueError("rule table must be a sequence of rows of labels")
    rows = tuple(tuple(row) if not isinstance(row, str) else (row,) for row in table)
    if len(rows) != len(rate_labels):
        raise ValueError(
            f"rule table has {len(rows)} rows but the error rate has {len(rate_labels)} labels "
            "(rows = error rate, columns = error)"
        )
    for r, row in enumerate(rows):
        if len(row) != len(error_labels):
            raise ValueError(
                f"rule table row {r} ({rate_labels[r]}) has {len(row)} entries but the error has "
                f"{len(error_labels)} labels (rows = error rate, columns = error)"
            )
        for c, label in enumerate(row):
            if label not in output_labels:
                raise ValueError(
                    f"rule table entry [{r}][{c}] (error rate {rate_labels[r]}, error "
                    f"{error_labels[c]}) is the unknown output label {label!r}; "
                    f"known labels are {tuple(output_labels)}"
                )
    return rows


def rules_by_consequent(
    table: Sequence[Sequence[str]], output_labels: Sequence[str]
) -> tuple[tuple[tuple[int, int], ...], ...]:
    """Group the rules by their consequent.

    Parameters
    ----------
    table : sequence of sequence of str, shape (n_rate, n_error)
        A validated rule table.
    output_labels : sequence of str, length n_out
        Output labels.

    Returns
    -------
    tuple, length n_out
        Entry ``l`` lists the ``(rate_index, error_index)`` pairs whose consequent is
        ``output_labels[l]`` (possibly empty).
    """
    groups: list[list[tuple[int, int]]] = [[] for _ in output_labels]
    for r, row in enumerate(table):
        for c, label in enumerate(row):
            groups[list(output_labels).index(label)].append((r, c))
    return tuple(tuple(g) for g in groups)
