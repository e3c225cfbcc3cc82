"""Typed build records: what ``tune`` and ``simulate`` write, and a build folder read back.

May import :mod:`reports.files`, :mod:`reports.config`, :mod:`reports.control` and
:mod:`reports.optimizers`.

- :mod:`reports.records.typed`: ``TuneRecord``, ``SimRecord`` and ``Made`` (what a record
  was made with), versioned;
- :mod:`reports.records.build_inputs`: every record of a build folder as one ``BuildInputs``.
"""
