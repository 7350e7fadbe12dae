"""benchmarks/tune_example.py: the scenes it picks per kind."""

import importlib.util
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

_path = Path(__file__).parents[1] / "benchmarks" / "tune_example.py"
_spec = importlib.util.spec_from_file_location("tune_example", _path)
tune_example = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tune_example)


@given(st.integers(0, 40), st.integers(1, 12))
def test_spread_keeps_order_ends_and_count(n, at_most):
    items = list(range(n))
    picked = tune_example.spread(items, at_most)
    assert len(picked) == min(n, at_most) and picked == sorted(set(picked))
    if n and at_most > 1:
        assert picked[0] == 0 and picked[-1] == n - 1


def test_spread_picks_across_the_recipes_of_the_suite_mazes():
    names = ["narrow-s0", "narrow-s1", "narrow-s2", "wide-s0", "wide-s1", "wide-large-s0", "levels-narrow-s0",
             "levels-narrow-s1", "levels-wide-s0", "levels-wide-s1", "levels-tall-s0"]
    assert tune_example.spread(names, 4) == ["narrow-s0", "wide-s0", "levels-narrow-s1", "levels-tall-s0"]


def test_drawn_reals_are_shown_to_three_figures():
    assert tune_example._short("0.7684895991953815") == "0.768"
    assert tune_example._short("24x48") == "24x48" and tune_example._short("12") == "12"
