"""The campaign's parameter sets: reproducible from the seed, inside the documented ranges, uniform."""

import numpy as np
import pytest

from sfjrm_cosim.jobs.campaign import sampling


def test_same_seed_same_sets_other_seed_other_sets():
    assert sampling.draw(50, 7) == sampling.draw(50, 7)
    assert sampling.draw(50, 7) != sampling.draw(50, 8)


def test_a_smaller_campaign_is_a_prefix_of_a_larger_one():
    # All sets are drawn up front, row by row: the first k of N are the k of a campaign of k.
    assert sampling.draw(1000, 3)[:30] == sampling.draw(30, 3)


def test_within_the_ranges_and_spread_over_them():
    sets = sampling.draw(20000, 1)
    values = np.array([[s[k] for k in sampling.NAMES] for s in sets])
    bounds = sampling.ranges()
    low = np.array([bounds[k][0] for k in sampling.NAMES])
    high = np.array([bounds[k][1] for k in sampling.NAMES])
    assert np.all(values >= low) and np.all(values < high)
    # +-20 % of the controller's nominal model (Table 1), as the spec says
    for name, nominal in {"M": 1.0, "L": 1.0, "K": 0.3, "I": 0.5, "J": 0.008}.items():
        assert bounds[name] == pytest.approx((0.8 * nominal, 1.2 * nominal))
    # uniform: mean and standard deviation of U(low, high) within 4 standard errors
    width = high - low
    assert np.all(np.abs(values.mean(axis=0) - (low + high) / 2) < 4 * width / np.sqrt(12 * len(sets)))
    assert np.allclose(values.std(axis=0), width / np.sqrt(12), rtol=0.02)


def test_no_sets_is_an_error():
    with pytest.raises(ValueError, match=">= 1"):
        sampling.draw(0, 1)
