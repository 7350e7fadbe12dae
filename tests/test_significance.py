"""The statistical tests of the thesis comparison, against values worked
by hand and SciPy's documented examples, and their properties."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sarpath.bench.significance import bootstrap_ci, kruskal_wallis, mann_whitney, median_ci, sign_test


def test_mann_whitney_exact_small_samples():
    # Fully separated 3 vs 3: U = 0, exact two-sided p = 2 / C(6, 3) = 0.1.
    r = mann_whitney([1, 2, 3], [4, 5, 6])
    assert r.statistic == 0 and r.p == pytest.approx(0.1)
    # SciPy's documented example (Mann & Whitney's): U = 17, exact p = 0.1111.
    males = [19, 22, 16, 29, 24]
    females = [20, 11, 17, 12]
    r = mann_whitney(males, females)
    assert r.statistic == 17 and r.p == pytest.approx(0.1111, abs=1e-4)


def test_mann_whitney_normal_approximation_with_ties():
    a = [1, 2, 2, 3, 3, 3, 4] * 8
    b = [3, 4, 4, 5, 5, 6, 6] * 8
    r = mann_whitney(a, b)
    assert r.p < 1e-6
    assert mann_whitney(a, a).p == pytest.approx(1.0)


@given(st.lists(st.floats(-100, 100), min_size=1, max_size=15), st.lists(st.floats(-100, 100), min_size=1, max_size=15))
def test_mann_whitney_is_symmetric_and_a_probability(a, b):
    ab, ba = mann_whitney(a, b), mann_whitney(b, a)
    assert 0.0 <= ab.p <= 1.0
    assert ab.p == pytest.approx(ba.p)
    assert ab.statistic + ba.statistic == pytest.approx(len(a) * len(b))


def test_sign_test_by_hand():
    # 5 of 5 above 1: two-sided p = 2 / 2^5; 3 of 5: 2 (10 + 5 + 1) / 32 = 1.
    r = sign_test([1.1, 1.2, 1.05, 1.3, 1.01])
    assert r.statistic == 5 and r.p == pytest.approx(0.0625)
    assert sign_test([1.1, 1.2, 0.9, 1.3, 0.8]).p == pytest.approx(1.0)
    # 9 of 10 above: 2 (10 + 1) / 1024; ties at 1 are dropped.
    assert sign_test([1.1] * 9 + [0.9, 1.0]).p == pytest.approx(22 / 1024)
    assert sign_test([]).p == 1.0 and sign_test([1.0, 1.0]).p == 1.0


@given(st.lists(st.floats(0.1, 10), max_size=30))
def test_sign_test_is_a_probability_and_blind_to_the_direction(ratios):
    r, flipped = sign_test(ratios), sign_test([1 / x for x in ratios])
    assert 0.0 < r.p <= 1.0
    assert r.p == pytest.approx(flipped.p)


def test_bootstrap_interval_holds_the_difference_and_repeats():
    rng = np.random.default_rng(1)
    a, b = rng.normal(10, 1, 30), rng.normal(8, 1, 30)
    d, lo, hi = bootstrap_ci(a, b)
    assert lo < d < hi and lo > 0.5
    assert bootstrap_ci(a, b) == (d, lo, hi)
    assert all(math.isnan(x) for x in bootstrap_ci([], b))


def test_median_interval_narrows_with_more_pairs_and_repeats():
    rng = np.random.default_rng(3)
    few, many = rng.normal(1.0, 0.1, 4), rng.normal(1.0, 0.1, 400)
    m, lo, hi = median_ci(many)
    assert lo <= m <= hi and hi - lo < 0.05 and median_ci(many) == (m, lo, hi)
    m4, lo4, hi4 = median_ci(few)
    assert lo4 <= m4 <= hi4 and hi4 - lo4 > hi - lo
    assert all(math.isnan(x) for x in median_ci([]))


def test_kruskal_wallis_sees_a_shift_and_not_noise():
    rng = np.random.default_rng(2)
    same = [rng.normal(0, 1, 10) for _ in range(3)]
    shifted = [rng.normal(m, 1, 10) for m in (0, 2, 4)]
    assert kruskal_wallis(same).p > 0.05
    assert kruskal_wallis(shifted).p < 0.01
    assert math.isnan(kruskal_wallis([[1.0]]).p)
