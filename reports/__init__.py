"""The pipeline: the paper's scenarios, tuning, simulation, figures, tables and the HTML report.

``reports`` is the only package that imports the others (``model``, ``fuzzy``, ``sso``).
"""
