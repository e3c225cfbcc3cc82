"""Configuration: the scenario file and its reader, tuning settings, conditions, costs, units.

May import :mod:`reports.files` only.

- :mod:`reports.config.scenarios`: the paper's Cases I and II, and the reader of
  ``scenarios.toml`` (``read_config``, ``parse_config``, ``load_config``);
- :mod:`reports.config.tuning`: the ``[tuning]`` table (``TuningSettings``);
- :mod:`reports.config.conditions`: the named plant conditions ``[condition.NAME]``;
- :mod:`reports.config.costs`: the registry of tuning costs (``COSTS``, ``evaluate``) and
  their parameters, the ``[cost.NAME]`` tables;
- :mod:`reports.config.strict`: strict readers of TOML values;
- :mod:`reports.config.units`: the display units of tables and figures.
"""
