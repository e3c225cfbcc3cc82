""".fis and FML readers at their limits: sizes, duplicated keys, digits, encodings, suffixes."""

from __future__ import annotations

import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzy import IT2Controller, T1Controller
from fuzzy.fis import FisFormatError, from_fis, read_fis, to_fis
from fuzzy.fml import FmlFormatError, from_fml, read_fml, to_fml
from fuzzy.interchange import MAX_POINTS
from reports.cli import main
from reports.records.typed import TuneRecord

GAINS = (5.4, 0.2, 10.0)
FIS = to_fis(T1Controller(), GAINS)
IT2_FIS = to_fis(IT2Controller())
FML = to_fml(T1Controller(), GAINS)
IT2_FML = to_fml(IT2Controller(), GAINS)
TUNED = [5.4, 20.9, 11.2, 0.2, 0.5, 1.4, 10.0, 10.2, 5.4]
FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _line_of(text: str, needle: str, nth: int = 1) -> int:
    hits = [i for i, line in enumerate(text.splitlines(), 1) if needle in line]
    return hits[nth - 1]


# --------------------------------------------------------------------------- sizes
def test_fis_sample_points_past_the_bound_are_refused_naming_file_and_line():
    assert "% it2rrr.NumSamplePoints = 101" in FIS
    for count in ("200000000", str(MAX_POINTS + 1), "9" * 5000):
        bad = FIS.replace("NumSamplePoints = 101", f"NumSamplePoints = {count}")
        with pytest.raises(FisFormatError) as caught:
            from_fis(bad, "joint.fis")
        assert str(caught.value).startswith(f"joint.fis:{_line_of(bad, 'NumSamplePoints')}: ")
    at_bound = FIS.replace("NumSamplePoints = 101", f"NumSamplePoints = {MAX_POINTS}")
    assert from_fis(at_bound).settings.n_points == MAX_POINTS


def test_fml_points_past_the_bound_are_refused_naming_file_and_element():
    assert 'points="101"' in FML
    for count in ("200000000", str(MAX_POINTS + 1), "9" * 5000):
        with pytest.raises(FmlFormatError, match=r"^joint\.fml: <it2rrr:settings>: "):
            from_fml(FML.replace('points="101"', f'points="{count}"'), "joint.fml")
    at_bound = FML.replace('points="101"', f'points="{MAX_POINTS}"')
    assert from_fml(at_bound).settings.n_points == MAX_POINTS


# --------------------------------------------------------------------------- digits
@pytest.mark.parametrize("points", ["²", "١٠١", "１０１", "+101", " 101", "1e2", "10_1", ""])
def test_fml_points_must_be_ascii_decimal_digits(points):
    with pytest.raises(FmlFormatError, match=r"^joint\.fml: <it2rrr:settings>: attribute points"):
        from_fml(FML.replace('points="101"', f'points="{points}"'), "joint.fml")


@pytest.mark.parametrize("points", ["²", "١٠١", "１０１", "10_1"])
def test_fis_integers_must_be_ascii_digits(points):
    bad = FIS.replace("NumSamplePoints = 101", f"NumSamplePoints = {points}")
    with pytest.raises(FisFormatError, match="must be an integer") as caught:
        from_fis(bad, "joint.fis")
    assert str(caught.value).startswith(f"joint.fis:{_line_of(bad, 'NumSamplePoints')}: ")


# --------------------------------------------------------------------------- keys given twice
MF1 = next(line for line in FIS.splitlines() if line.startswith("MF1="))


@pytest.mark.parametrize(
    "text, old, again, message",
    [
        (FIS, MF1, MF1, "[Input1] MF1 is given twice"),
        (FIS, MF1, MF1.replace("-1.0 -0.6", "-1.0 -0.5"), "[Input1] MF1 is given twice"),
        (FIS, "Name='e'", "Name='x'", "[Input1] Name is given twice"),
        (FIS, "NumRules=49", "NumRules=49", "[System] NumRules is given twice"),
        (IT2_FIS, "TypeReductionMethod='karnikmendel'", "TypeReductionMethod='ekm'",
         "[System] TypeReductionMethod is given twice"),
        (FIS, "% it2rrr.K_p = 5.4", "% it2rrr.K_p = 6.0", "note it2rrr.K_p is given twice"),
    ],
)  # fmt: skip
def test_a_fis_key_given_twice_in_a_section_is_refused_naming_the_line(text, old, again, message):
    first = text[: text.index(old)].count("\n") + 1
    bad = text.replace(old, f"{old}\n{again}", 1)  # ``again`` on the line after ``old``
    with pytest.raises(FisFormatError, match=re.escape(message)) as caught:
        from_fis(bad, "joint.fis")
    assert str(caught.value).startswith(f"joint.fis:{first + 1}: ")
    assert str(caught.value).endswith(f"(first on line {first})")


def test_an_fml_term_given_twice_is_refused_naming_it():
    term = re.search(r'\s*<fuzzyTerm name="e_NS".*?</fuzzyTerm>', FML, flags=re.S).group(0)
    bad = FML.replace(term, term + term.replace("-0.6666666666666666", "-0.7"), 1)
    with pytest.raises(FmlFormatError, match=re.escape("<fuzzyTerm name='e_NS'>: a second term")):
        from_fml(bad, "joint.fml")


def test_the_same_key_in_different_sections_is_fine():
    assert from_fis(FIS).settings == T1Controller().settings  # Name=, NumMFs=, MF1= per section


# --------------------------------------------------------------------------- the CLI's suffix
@pytest.mark.parametrize(
    "fmt, name", [("fis", "x.fml"), ("fml", "x.fis"), ("fis", "x.FML"), ("fml", "d/x.Fis")]
)
def test_export_fis_refuses_a_suffix_of_the_other_format(fmt, name, tmp_path, capsys):
    TuneRecord.given("it2", TUNED).write(tmp_path / "tune_it2.json")
    out = tmp_path / name
    argv = ["export-fis", "--controller", "it2", "--format", fmt, "--out", str(out)]
    with pytest.raises(SystemExit) as caught:
        main([*argv, "--build", str(tmp_path)])
    assert caught.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is that of --format" in err
    assert not list(tmp_path.rglob("*_joint*"))


def test_export_fis_keeps_another_suffix_as_given(tmp_path):
    TuneRecord.given("it2", TUNED).write(tmp_path / "tune_it2.json")
    argv = ["export-fis", "--controller", "it2", "--format", "fml", "--out"]
    assert main([*argv, str(tmp_path / "x.xml"), "--build", str(tmp_path)]) == 0
    assert read_fml(tmp_path / "x_joint1.xml").settings == IT2Controller().settings


# --------------------------------------------------------------------------- fuzzing
def _fis_or_clean(text: str) -> None:
    try:
        from_fis(text, "fuzz.fis")
    except FisFormatError as error:
        assert str(error).startswith("fuzz.fis")


def _fml_or_clean(text: str) -> None:
    try:
        from_fml(text, "fuzz.fml")
    except FmlFormatError as error:
        assert str(error).startswith("fuzz.fml")


def _spliced(base: str, data: st.DataObject, fill: st.SearchStrategy[str]) -> str:
    """``base`` with one line's value (after ``=``, in a quote or a tag) replaced by ``fill``."""
    lines = base.splitlines()
    i = data.draw(st.integers(0, len(lines) - 1))
    line = lines[i]
    cut = data.draw(st.integers(0, len(line)))
    keep = data.draw(st.integers(cut, len(line)))
    lines[i] = line[:cut] + data.draw(fill) + line[keep:]
    return "\n".join(lines) + "\n"


SIZES = st.one_of(
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(["²", "١٠١", "１０１", "1e9", "inf", "nan", "0x10", "10_1", "", "9" * 5000]),
)
TEXT = st.text(max_size=60)


@FUZZ
@given(data=st.data(), base=st.sampled_from([FIS, IT2_FIS]))
def test_fuzz_fis_sizes_and_values_give_a_format_error_or_a_read(data, base):
    _fis_or_clean(_spliced(base, data, st.one_of(SIZES, TEXT)))


@FUZZ
@given(data=st.data(), base=st.sampled_from([FML, IT2_FML]))
def test_fuzz_fml_sizes_and_values_give_a_format_error_or_a_read(data, base):
    _fml_or_clean(_spliced(base, data, st.one_of(SIZES, TEXT)))


@FUZZ
@given(st.text(max_size=400))
def test_fuzz_random_unicode_text_gives_a_format_error_or_a_read(text):
    _fis_or_clean(text)
    _fml_or_clean(text)


@FUZZ
@given(
    raw=st.one_of(
        st.binary(max_size=400),
        st.binary(max_size=40).map(lambda b: FIS.encode()[:2000] + b),
        st.binary(max_size=40).map(lambda b: FML.encode()[:2000] + b),
        st.sampled_from(["utf-16", "latin-1", "utf-32"]).map(lambda c: FIS.encode(c)),
        st.sampled_from(["utf-16", "latin-1", "utf-32"]).map(lambda c: FML.encode(c)),
    )
)
def test_fuzz_random_bytes_in_a_file_give_a_format_error_or_a_read(raw, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "joint.txt"
    path.write_bytes(raw)
    for read, error in ((read_fis, FisFormatError), (read_fml, FmlFormatError)):
        try:
            read(path)
        except error as caught:
            assert str(caught).startswith(str(path))
