"""The report page: the notebook, its template, HTML, the prose, the sections and the figures.

May import every layer but :mod:`reports.stages` and :mod:`reports.cli`.

- :mod:`reports.page.html`: numbers, tables, figures and badges as HTML;
- :mod:`reports.page.narrative`: the report's sentences;
- :mod:`reports.page.sections`: the sections that read their own stage records;
- :mod:`reports.page.plots`: the report's figures;
- :mod:`reports.page.realtime`: the real-time budget's table and sentence;
- ``report.ipynb`` and ``templates/``: executed and exported by ``it2rrr render``.
"""
