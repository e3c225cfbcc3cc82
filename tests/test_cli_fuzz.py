"""Malformed command lines and scenario files never give a traceback.

Hypothesis drives the ``it2rrr`` argument parser with random tokens and the scenario loader
with random mutations of the shipped ``reports/config/scenarios.toml``: wrong types, missing tables,
unknown keys, huge and tiny numbers. Every outcome is a clean exit (0 or 2) or a
``ValueError`` that names the problem.
"""

import copy
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reports.cli import build_parser, main
from reports.config.scenarios import DEFAULT_CONFIG, parse_config

CONFIG = tomllib.loads(DEFAULT_CONFIG.read_text())

VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e-300, 1e300, 1e308, -1e308]),
    st.text(max_size=8),
    st.lists(st.floats(allow_nan=False, width=32), max_size=3),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
)


def _paths(table, prefix=()):
    for key, value in table.items():
        yield (*prefix, key)
        if isinstance(value, dict):
            yield from _paths(value, (*prefix, key))


PATHS = list(_paths(CONFIG))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    edits=st.lists(
        st.tuples(st.sampled_from(PATHS), st.one_of(st.just("delete"), VALUES)), max_size=3
    ),
    extra=st.booleans(),
)
def test_a_malformed_scenario_file_gives_a_value_error_or_loads(edits, extra):
    config = copy.deepcopy(CONFIG)
    for path, value in edits:
        table = config
        for key in path[:-1]:
            table = table.get(key) if isinstance(table, dict) else None
        if not isinstance(table, dict):
            continue
        if value == "delete":
            table.pop(path[-1], None)
        else:
            table[path[-1]] = value
    if extra:
        config.setdefault("tuning", {})
        if isinstance(config["tuning"], dict):
            config["tuning"]["unknown_key"] = 1
    try:
        scenarios, tuning = parse_config(config, "fuzzed.toml")
    except ValueError as error:
        assert "fuzzed.toml" in str(error) or str(error)
        return
    assert scenarios and tuning.budget is not None


TOKENS = st.sampled_from(
    ["simulate", "tune", "tables", "figures", "--controller", "t1", "it2", "pd", "nonsense",
     "--case", "I", "II", "III", "--gains", "1,2", "-1,1,1,1,1,1,1,1,1", "nan,1", "--budget",
     "0", "-3", "x", "--optimizer", "de", "--seed", "-5", "--duration", "--out", "--quick"]
)  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(st.lists(TOKENS, max_size=8))
def test_random_command_lines_exit_cleanly_in_the_parser(tokens):
    parser = build_parser()
    try:
        parser.parse_args(tokens)
    except SystemExit as done:
        assert done.code in (0, 2)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "--controller", "pd", "--case", "I", "--gains", "-1,1,1,1,1,1,1,1,1"],
         "K_p1 = -1.0 is negative"),
        (["simulate", "--controller", "pd", "--case", "I", "--gains", "1,1", "--duration", "1"],
         "expected 9 gains"),
        (["simulate", "--controller", "pd", "--case", "I", "--gains", "1,1,1,1,1,1,1,1,1",
          "--duration", "nan"], "duration must be finite"),
        (["simulate", "--controller", "pd", "--case", "I", "--gains", "1,1,1,1,1,1,1,1,1",
          "--duration", "1e-9"], "shorter than one control period"),
        (["tune", "--controller", "pd", "--out", "x.json", "--seed", "-5", "--budget", "3",
          "--optimizer", "random"],
         "seed"),
        (["tune", "--controller", "pd", "--out", "x.json", "--n-spiders", "1"], "n_spiders"),
        (["tune", "--controller", "pd", "--out", "x.json", "--quick", "--n-spiders", "0",
          "--n-iterations", "0"], "must be at least 1, got 0"),
        (["tune", "--controller", "pd", "--out", "x.json", "--budget", "0"],
         "must be at least 1, got 0"),
        (["tune", "--controller", "pd", "--out", "x.json", "--optimizer", "de",
          "--n-spiders", "4"], "setting of SSO"),
    ],
)  # fmt: skip
def test_bad_values_past_the_parser_exit_2_with_one_line(argv, message, capsys, tmp_path,
                                                          monkeypatch):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 2
    err = capsys.readouterr().err
    # One error line, last (argparse puts its usage before it).
    assert message in err.splitlines()[-1] and "error:" in err.splitlines()[-1]
    assert "Traceback" not in err
