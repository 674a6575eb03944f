"""Values as text and back without loss: floats keep every digit, a comma stays in a string, empty stays empty."""

import pytest

from skiros2_gui.core.values import format_value, format_values, parse_value, parse_values


@pytest.mark.parametrize("value", [0.1, 0.30000000000000004, 1e-17, 123456.789012345, -0.0, 3.0])
def test_floats_round_trip_exactly(value):
    assert parse_value(format_value(value), float) == value
    assert format_value(value) == repr(value)


@pytest.mark.parametrize("value, data_type", [("a, b", str), ("", str), (" spaced ", str), (True, bool), (False, bool),
                                              (7, int), ({"a": [1, 2.5]}, dict), ([1, "x"], list)])
def test_single_values_round_trip(value, data_type):
    assert parse_values(format_values([value]), data_type) == [value]


def test_several_values_are_one_json_list():
    text = format_values(["a, b", "c"])
    assert text == '["a, b", "c"]'
    assert parse_values(text, str, multi=True) == ["a, b", "c"]
    assert parse_values("[1, 2]", float, multi=True) == [1.0, 2.0]


@pytest.mark.parametrize("text, data_type, message", [("heavy", float, "not a number"), ("1.5", int, "not an integer"),
                                                      ("maybe", bool, "not a boolean"), ("[1]", dict, "not a dict"),
                                                      ("{", list, "not a JSON list")])
def test_text_that_is_not_the_type_says_so(text, data_type, message):
    with pytest.raises(ValueError, match=message):
        parse_value(text, data_type)


def test_empty_text_of_a_number_is_no_value_and_of_a_string_the_empty_string():
    assert parse_values("", float) == []
    assert parse_values("", str) == [""]
    assert format_values([]) == ""
