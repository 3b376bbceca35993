"""The array formatter writes exactly Python's repr of every double, and decides nearly all of them itself."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from animcli.float_text import E_MAX, E_MIN, _shortest_digits, repr_lines


def expected(block: np.ndarray, sep: str = ",") -> str:
    with np.errstate(invalid="ignore"):
        rows = (np.asarray(block, dtype=np.float64) + 0.0).tolist()
    return "".join(sep.join(map(repr, r)) + "\n" for r in rows)


def _random_bits(rng: np.random.Generator, n: int, low: int, high: int) -> np.ndarray:
    """Doubles with uniformly random mantissas and biased exponents in [low, high)."""
    mantissa = rng.integers(0, 1 << 52, n, dtype=np.int64)
    exponent = rng.integers(low, high, n, dtype=np.int64)
    sign = rng.integers(0, 2, n, dtype=np.int64) << 63
    return (mantissa | (exponent << 52) | sign).view(np.float64)


CASES = {
    "normal": lambda rng, n: rng.normal(size=n) * 30,
    "every magnitude": lambda rng, n: _random_bits(rng, n, 1, 2047),
    "the fixed-notation range": lambda rng, n: _random_bits(rng, n, 1023 - 16, 1023 + 52),
    "short decimals": lambda rng, n: rng.integers(-(10**7), 10**7, n) / 10.0 ** rng.integers(0, 9, n),
    "long decimals": lambda rng, n: rng.integers(1, 10**17, n) / 10.0 ** rng.integers(0, 21, n),
    "dyadic": lambda rng, n: rng.integers(-(10**6), 10**6, n) / 2.0 ** rng.integers(0, 30, n),
    "next to powers of ten": lambda rng, n: np.nextafter(
        10.0 ** rng.integers(-6, 18, n) * rng.integers(1, 10, n), rng.choice([-np.inf, np.inf], n)
    ),
    "next to powers of two": lambda rng, n: np.nextafter(2.0 ** rng.integers(-20, 60, n), rng.choice([0.0, np.inf], n)),
    "powers": lambda rng, n: np.concatenate(
        [2.0 ** rng.integers(-30, 60, n // 2), 10.0 ** rng.integers(-8, 20, n - n // 2)]
    ),
    "specials and zeros": lambda rng, n: rng.choice([0.0, -0.0, np.nan, np.inf, -np.inf, 1e-320, 5e-324, 1.0], n),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_number_is_written_as_repr_writes_it(case: str) -> None:
    rng = np.random.default_rng(sorted(CASES).index(case))
    block = CASES[case](rng, 60_000).reshape(-1, 6)
    assert repr_lines(block) == expected(block)


def test_tab_separated_single_column_and_empty_blocks() -> None:
    rng = np.random.default_rng(3)
    block = rng.normal(size=(1000, 4)) * 10.0 ** rng.integers(-5, 17, (1000, 4))
    assert repr_lines(block, "\t") == expected(block, "\t")
    assert repr_lines(block[:, :1]) == expected(block[:, :1])
    assert repr_lines(np.empty((0, 3))) == ""
    assert repr_lines(np.array([[-0.0, 0.0]])) == "0.0,0.0\n"


@settings(max_examples=300, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(1, 40), st.integers(1, 5)), elements=st.floats(width=64)))
def test_any_doubles(block: np.ndarray) -> None:
    assert repr_lines(block) == expected(block)


@pytest.mark.parametrize("exponent", range(E_MIN, E_MAX + 1))
def test_the_array_route_decides_ordinary_numbers_itself(exponent: int) -> None:
    """Only exact halfway cases are left to repr: random numbers of every exponent written in
    fixed notation are decided by the array route (a route that fell back everywhere would be
    correct but no faster)."""
    rng = np.random.default_rng(exponent + 10)
    a = rng.uniform(1.0, 10.0, 20_000) * 10.0**exponent
    a = a[(a >= 10.0**exponent) & (a < 10.0 ** (exponent + 1))]
    digits, sure = _shortest_digits(a, exponent)
    assert sure.mean() > 0.999
    written = [repr(v).replace(".", "").lstrip("0").split("e")[0] for v in a[sure].tolist()]
    assert [str(d).rstrip("0") for d in digits[sure].tolist()] == [w.rstrip("0") for w in written]
