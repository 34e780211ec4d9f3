"""fileio: the reader's limits (size, nesting depth, digits), named inputs and the BOM.

Device nodes are private ones made under ``tmp_path``; the machine's own ``/dev`` is never
touched.
"""

from __future__ import annotations

import json
import os
import stat

import pytest

from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    MAX_INT_DIGITS,
    parse_json_text,
    read_json,
    read_limited_bytes,
)

# --- the reader's limits ---------------------------------------------------------------------


def one_line_input_error(text: str) -> str:
    """Parse ``text`` expecting an InputError; return its (single-line) message."""
    with pytest.raises(InputError) as caught:
        parse_json_text(text, "doc.json")
    message = str(caught.value)
    assert "\n" not in message and message.startswith("doc.json: ")
    return message


def test_nesting_to_the_limit_is_read_and_one_level_more_is_refused():
    """64 levels of arrays are fine; 65 are refused with one line."""
    assert parse_json_text("[" * MAX_DEPTH + "]" * MAX_DEPTH, "doc.json") is not None
    message = one_line_input_error("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1))
    assert message.endswith(f"nested more than {MAX_DEPTH} levels deep")


def test_very_deep_nesting_is_one_line_not_a_recursion_error():
    """100,000 open brackets (the old code raised RecursionError) -> one line."""
    assert "nested more than" in one_line_input_error('{"a": ' + "[" * 100_000)
    assert "nested more than" in one_line_input_error('{"a": ' * 50_000)


def test_an_integer_of_5000_digits_is_refused_with_its_position():
    """int() of 5000 digits raised ValueError (int max str digits) -> one line at line 2."""
    message = one_line_input_error('{\n  "max_fleet": ' + "9" * 5000 + "\n}")
    assert message == (
        f"doc.json: an integer with 5000 digits at line 2 column 16 (at most {MAX_INT_DIGITS})"
    )


def test_integers_up_to_the_digit_limit_are_read():
    """A 30-digit integer is still an int (the typed layer judges its range)."""
    assert parse_json_text(f"[{'-' + '9' * MAX_INT_DIGITS}]", "d")[0] == -int("9" * 30)
    assert "31 digits" in one_line_input_error(f"[{'1' * (MAX_INT_DIGITS + 1)}]")


def test_an_overflowing_float_reads_as_infinity_for_the_typed_layer():
    """1e400 is inf after parsing; the typed readers refuse it with the field's path."""
    assert parse_json_text('{"x": 1e400}', "d")["x"] == float("inf")


def test_a_huge_file_is_refused_from_its_size_without_reading_it(tmp_path, monkeypatch):
    """A sparse file of 64 MiB + 1 byte: refused on its stat size; open() is never called."""
    huge = tmp_path / "huge.json"
    with open(huge, "wb") as stream:
        stream.truncate(MAX_FILE_BYTES + 1)

    def no_open(*_, **__):
        raise AssertionError("the file was opened")

    monkeypatch.setattr("builtins.open", no_open)
    with pytest.raises(InputError, match=r"^huge.json: larger than the limit of 64 MiB"):
        read_json(huge)


def test_an_endless_device_is_read_only_up_to_the_limit(tmp_path):
    """A private /dev/zero-like node: at most limit + 1 bytes are read, then one line."""
    node = tmp_path / "zero"
    try:
        os.mknod(node, stat.S_IFCHR | 0o600, os.makedev(1, 5))
    except PermissionError:
        pytest.skip("creating a device node needs CAP_MKNOD (run as root)")
    with pytest.raises(InputError, match=r"^zero: larger than the limit of 1000 bytes$"):
        read_limited_bytes(node, limit=1000)


def test_a_directory_given_as_input_is_named_as_one(tmp_path):
    """read_json(DIR) -> 'is a directory, not a file'."""
    (tmp_path / "inst.json").mkdir()
    with pytest.raises(InputError, match=r"^inst.json: is a directory, not a file$"):
        read_json(tmp_path / "inst.json")


def test_a_byte_order_mark_is_ignored(tmp_path):
    """A UTF-8 BOM (as some editors write) does not make the JSON invalid."""
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps({"a": 1}).encode())
    assert read_json(path) == {"a": 1}
