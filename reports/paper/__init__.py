"""The paper: its published numbers, its tables with ours beside them, its claims, its errors.

May import the layers below it: :mod:`reports.files`, :mod:`reports.config`,
:mod:`reports.control`, :mod:`reports.optimizers` and :mod:`reports.records`.

- :mod:`reports.paper.data`: ``paper_data.json`` and the paper's tuned gains;
- :mod:`reports.paper.tables`: the paper's Tables 2-8, ours beside theirs;
- :mod:`reports.paper.claims`: the paper's claims as data, decided on our numbers;
- :mod:`reports.paper.inconsistencies`: what the paper's numbers contradict, and our
  assumptions.
"""
