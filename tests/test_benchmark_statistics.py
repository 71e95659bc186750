"""The throughput benchmark's verdicts rest on a confidence interval for a median: the
interval it gives matches the binomial tables, and holds the median as often as it says."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.bench_service import median_interval


@pytest.mark.parametrize(("n", "ranks"), [
    (10, (2, 9)),   # 1 - 2 P(Binom(10, 1/2) <= 1) = 0.979 (P(<= 2) would give 0.891)
    (20, (6, 15)),  # 1 - 2 P(Binom(20, 1/2) <= 5) = 0.959 (P(<= 6) would give 0.885)
    (5, (1, 5)),    # even the extremes hold it only with 0.938: too few for 95 %
])
def test_the_interval_is_the_order_statistics_of_the_binomial_tables(n, ranks):
    values = [float(v) for v in np.random.default_rng(n).permutation(np.arange(1, n + 1))]
    assert median_interval(values) == ranks


def test_the_interval_holds_the_median_at_least_as_often_as_it_says():
    """4,000 samples of 20 from a skewed distribution whose median is known (exponential:
    ln 2): the interval holds it in 95.9 % of them, within the sampling error."""
    rng = np.random.default_rng(7)
    held = sum(low <= np.log(2) <= high for low, high in
               (median_interval(list(rng.exponential(size=20))) for _ in range(4_000)))
    assert 0.947 <= held / 4_000 <= 0.971  # 0.959 ± 3 standard errors (0.0031)
