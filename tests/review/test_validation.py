"""The review's input checks at their edges: what is accepted exactly, and the one-line reasons."""

from __future__ import annotations

import math

import pytest

from lfo.review import validation as v
from lfo.utils.errors import InputError


def test_names_are_trimmed_and_limited_to_80_printable_characters():
    assert v.clean_name("  Ada  ") == "Ada"
    assert v.clean_name("x" * 80) == "x" * 80
    for bad in ["", "   ", "x" * 81, "a\tb"]:
        with pytest.raises(InputError) as err:
            v.clean_name(bad)
        assert err.value.message == "a name is 1 to 80 printable characters"
    with pytest.raises(InputError) as err:
        v.clean_name(3)
    assert err.value.message == "name must be text"


def test_comments_up_to_2000_characters_without_nul():
    assert v.clean_comment(None) == "" and v.clean_comment("") == ""
    assert v.clean_comment("y" * 2000) == "y" * 2000
    with pytest.raises(InputError, match=r"^comment too long \(2001 characters; at most 2000\)$"):
        v.clean_comment("y" * 2001)
    with pytest.raises(InputError, match="^comment contains a NUL character$"):
        v.clean_comment("a\x00b")
    with pytest.raises(InputError, match="^comment must be text$"):
        v.clean_comment(5)


@pytest.mark.parametrize("value, expected", [(0, 0), (-5, -5), (999_999_999, 999_999_999), (-999_999_999, -999_999_999),
                                             ("7", 7), (" 12 ", 12), ("-3", -3), ("999999999", 999_999_999)])
def test_whole_numbers_accepted(value, expected):
    got = v.parse_int(value, "n")
    assert got == expected and type(got) is int


@pytest.mark.parametrize("value, shown", [(True, "True"), (False, "False"), (10**9, "'1000000000'"),
                                          (-(10**9), "'-1000000000'"), ("1000000000", "'1000000000'"),
                                          ("1.5", "'1.5'"), ("", "''"), ("x" * 50, repr("x" * 40)), (2.0, "'2.0'"),
                                          (None, "'None'")])
def test_whole_numbers_refused_with_the_value_shown(value, shown):
    with pytest.raises(InputError) as err:
        v.parse_int(value, "rank")
    assert err.value.message == f"rank must be a whole number, got {shown}"


@pytest.mark.parametrize("value", [0, 10, "0", "10", 5])
def test_grades_zero_to_ten_accepted(value):
    assert v.parse_grade(value) == int(value)


@pytest.mark.parametrize("value, message", [(-1, "grade -1 is outside 0..10"), (11, "grade 11 is outside 0..10"),
                                            ("abc", "grade must be a whole number, got 'abc'")])
def test_grades_outside_refused(value, message):
    with pytest.raises(InputError) as err:
        v.parse_grade(value)
    assert err.value.message == message


@pytest.mark.parametrize("value, expected", [(None, None), ("", None), (0, 0.0), ("0", 0.0), (1e6, 1e6),
                                             ("12.5", 12.5), (3, 3.0)])
def test_seconds_accepted(value, expected):
    got = v.parse_seconds(value)
    assert got == expected and (got is None or type(got) is float)


@pytest.mark.parametrize("value, message", [(-0.001, "seconds -0.001 is out of range"),
                                            (1e6 + 1, "seconds 1000001.0 is out of range"),
                                            ("nan", "seconds nan is out of range"), (math.inf, "seconds inf is out of range"),
                                            ("soon", "seconds must be a number, got 'soon'"),
                                            ([1], "seconds must be a number, got '[1]'"),
                                            ("9" * 50, None)])
def test_seconds_refused(value, message):
    with pytest.raises(InputError) as err:
        v.parse_seconds(value)
    if message is not None:
        assert err.value.message == message
    else:
        assert err.value.message.startswith("seconds 1e+50") or "out of range" in err.value.message


def test_finite_keeps_numbers_and_none_and_drops_nan_and_infinity():
    assert v.finite(1.5) == 1.5 and v.finite(None) is None and v.finite(0.0) == 0.0
    assert v.finite(math.nan) is None and v.finite(-math.inf) is None


def test_default_sentences_are_the_five_then_none():
    sentences = v.default_sentences()
    assert [c for c, _ in sentences] == ["closer", "away", "next_to", "past", "around", "none"]
    assert sentences[0] == ("closer", "Slide A toward B") and sentences[-1] == ("none", "None of these")


def test_experiment_names_are_url_and_file_safe():
    assert v.EXPERIMENT_NAME.match("day-1_v2.0") and v.EXPERIMENT_NAME.match("x" * 80)
    for bad in ["", "x" * 81, "a b", "../x", "a/b"]:
        assert not v.EXPERIMENT_NAME.match(bad)


def test_seconds_that_are_not_numbers_show_forty_characters():
    with pytest.raises(InputError) as err:
        v.parse_seconds("x" * 50)
    assert err.value.message == f"seconds must be a number, got {'x' * 40!r}"
