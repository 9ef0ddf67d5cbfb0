"""studies/tolerances.py: the one slack of computed values against user-given bounds."""

from studies.tolerances import BOUND_RTOL, at_most, is_close


def test_a_value_that_equals_its_bound_but_for_rounding_is_within_it():
    computed = 0.1 + 0.2            # 0.30000000000000004: one rounding above 0.3
    assert computed > 0.3 and at_most(computed, 0.3) and is_close(computed, 0.3)


def test_a_value_beyond_the_slack_is_outside_the_bound():
    bound = 1150.0                  # a spring [N/m]: the slack is relative to it
    assert at_most(bound * (1 + BOUND_RTOL / 2), bound)
    assert not at_most(bound * (1 + 10 * BOUND_RTOL), bound)
    assert not is_close(1.0, 1.0 + 1e-9)


def test_values_below_the_bound_are_within_it_and_zero_is_only_close_to_zero():
    assert at_most(-5.0, 0.0) and at_most(0.0, 0.0)
    assert is_close(0.0, 0.0) and not is_close(0.0, 1e-300)
