"""The fast decimal reader gives exactly the doubles ``float()`` gives, or refuses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animcli import number_parse
from animcli.number_parse import parse_numbers, parse_rows


def _expected(text: str) -> list[float] | None:
    try:
        return [float(w) for w in text.split()]
    except ValueError:
        return None


def _same(got: np.ndarray | None, want: list[float] | None) -> bool:
    if want is None or got is None:
        return got is None and want is None
    return len(got) == len(want) and all(float(a).hex() == b.hex() for a, b in zip(got, want, strict=True))


EDGES = [
    "1.5 -0.0 0 -0 .5 -.5 5. +3.25",
    "-0.0000 0.0000 12.3456\n",
    "-00.00 1 0.",
    "1e5 2",
    "0.1 0.2 0.30000000000000004",
    "9007199254740993 9007199254740992.5",
    "123456789012345678901.5",
    "1.00000000000000000000001",
    "1.5\t\r\n-2.25\r\n",
    "",
    "   \n ",
    # not numbers: the reader must refuse, never read them as something
    "1.2.3",
    ".",
    "-",
    "+",
    "5 . 6",
    "0 .",
    "1 +",
    "-.",
    "5 . 6",
    "0 .",
    "nan",
    "0x10",
    "1-2",
    "1.5-2",
    "--1",
    "5..",
]


@pytest.mark.parametrize("text", EDGES)
def test_edge_cases_match_float(text: str) -> None:
    assert _same(parse_numbers(text.encode()), _expected(text))


@st.composite
def token(draw: st.DrawFn) -> str:
    kind = draw(st.integers(0, 5))
    x = draw(st.floats(-1e6, 1e6, allow_nan=False)) * 10.0 ** draw(st.integers(-9, 9))
    if kind == 0:
        return f"{x:.{draw(st.integers(0, 14))}f}"
    if kind == 1:
        return repr(x)
    if kind == 2:
        return str(draw(st.integers(-(10**18), 10**18)))
    if kind == 3:
        return draw(st.sampled_from(["-0.0", "0.000", "-0", "+1.5", "-.25", "7.", "-", ".", "+", "1-2", "5..", ".5."]))
    return f"{x:.4f}"


@st.composite
def texts(draw: st.DrawFn) -> str:
    tokens = draw(st.lists(token(), min_size=1, max_size=40))
    return draw(st.sampled_from([" ", "\n", "  ", "\t", " \r\n"])).join(tokens)


@settings(max_examples=400, deadline=None)
@given(texts())
def test_random_tokens_match_float(text: str) -> None:
    assert _same(parse_numbers(text.encode()), _expected(text))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=1, max_size=300), st.integers(0, 8))
def test_fixed_point_tables_across_blocks(values: list[float], places: int) -> None:
    """A table in one format (the fast path), cut into tiny blocks so every block edge is tried."""
    text = "\n".join(" ".join(f"{v:.{places}f}" for v in values[i : i + 7]) for i in range(0, len(values), 7))
    old = number_parse.BLOCK
    number_parse.BLOCK = 16
    try:
        got = parse_numbers(text.encode())
        rows = parse_rows(text.encode(), len(values))
    finally:
        number_parse.BLOCK = old
    assert _same(got, _expected(text))
    assert rows is not None and _same(rows[0], _expected(text))
    assert rows[1].tolist() == [len(values[i : i + 7]) for i in range(0, len(values), 7)]


def test_rows_count_numbers_per_line_and_refuse_a_wrong_total() -> None:
    text = b"1.0 2.0 3.0\n\n  \n4.0 5.0\r\n6.0"
    values, per_line = parse_rows(text, 6)  # type: ignore[misc]
    assert values.tolist() == [1, 2, 3, 4, 5, 6] and per_line.tolist() == [3, 2, 1]
    assert parse_rows(text, 5) is None and parse_rows(text, 7) is None
    assert parse_rows(b"junk 1.0 2.0", 2, start=5) is not None  # from an offset, without a copy


def test_the_fast_path_is_taken_for_mocap_tables() -> None:
    """A fixed-point table is read by the integer route (so a regression to the slow one shows)."""
    text = b"-12.3456 0.0000 -0.0000 7.5000\n1.0000 2.0000 3.0000 4.0000\n"
    fast = number_parse._plain_decimals(text)
    assert fast is not None
    assert fast[0].tolist() == [-12.3456, 0.0, -0.0, 7.5, 1, 2, 3, 4]
    assert np.signbit(fast[0]).tolist() == [True, False, True, False, False, False, False, False]
    assert number_parse._plain_decimals(b"1e5 2.5") is None  # exponents go to numpy's reader


@pytest.mark.parametrize("bad_row", [None, 3, 40])
def test_rows_parsed_by_two_processes_are_the_rows_parsed_by_one(monkeypatch: pytest.MonkeyPatch, bad_row) -> None:
    """A long table's second half is parsed by a forked helper: the same values, line counts and
    refusals (a bad token in either half) as one process gives."""
    rng = np.random.default_rng(2)
    rows = [" ".join(f"{v:.4f}" for v in rng.normal(0, 50, 6)) for _ in range(50)]
    if bad_row is not None:
        rows[bad_row] = rows[bad_row].replace(" ", " x", 1)
    text = ("junk\n" + "\n".join(rows) + "\n").encode()
    monkeypatch.setattr(number_parse, "BLOCK", 64)
    monkeypatch.setattr(number_parse, "PARALLEL_BYTES", 1 << 40)
    alone = parse_rows(text, 300, start=5)
    monkeypatch.setattr(number_parse, "PARALLEL_BYTES", 100)
    assert number_parse._middle_line(text, 5) is not None  # the helper is used
    shared = parse_rows(text, 300, start=5)
    if bad_row is not None:
        assert alone is None and shared is None
        return
    assert alone is not None and shared is not None
    assert _same(shared[0], [float(w) for w in text.split()[1:]])
    assert shared[1].tolist() == alone[1].tolist() == [6] * 50
    assert parse_rows(text, 299, start=5) is None and parse_rows(text, 301, start=5) is None


def test_a_caller_that_knows_the_count_is_held_to_it() -> None:
    """With ``expected`` the token count is not taken (the caller's structure gives it), so a
    reader that stops quietly (numpy's, at "0 .") still cannot pass a short result."""
    assert parse_numbers(b"0 .", expected=2) is None
    assert parse_numbers(b"1.5 2.5e3", expected=3) is None
    assert parse_numbers(b"1.5 2.5e3", expected=2).tolist() == [1.5, 2500.0]  # type: ignore[union-attr]


def test_a_helper_that_dies_leaves_its_half_to_this_process(monkeypatch: pytest.MonkeyPatch) -> None:
    """If the forked helper ends without its result, this process parses that half itself."""
    from animcli import forked

    text = ("\n".join(" ".join(f"{i + j / 8:.3f}" for j in range(4)) for i in range(40)) + "\n").encode()
    monkeypatch.setattr(number_parse, "PARALLEL_BYTES", 100)
    original = forked.start
    monkeypatch.setattr(forked, "start", lambda work: original(lambda pipe: None))  # sends nothing
    got = parse_rows(text, 160)
    assert got is not None and _same(got[0], [float(w) for w in text.split()])
