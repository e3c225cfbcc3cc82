"""Export: the C programs of the tuned controllers, the C closed loop, the real-time budget.

May import :mod:`reports.files`, :mod:`reports.config`, :mod:`reports.control` and
:mod:`reports.records`.

- :mod:`reports.export.c_sources`: the C closed loop and the timing harness, as text (their
  bodies in ``programs/*.c.in``);
- :mod:`reports.export.c_loop`: compiling and running the C closed loop, its check against
  the Python loop;
- :mod:`reports.export.realtime`: the time per control period, code size and stack use;
- :mod:`reports.export.described`: the standalone C of a described robot other than the
  paper's (``it2rrr export --robot NAME``);
- :mod:`reports.export.described_loop`: that robot's C closed loop and its check.
"""
