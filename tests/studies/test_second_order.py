"""The second-order study seeded with the first-order one ends no worse than it (issue #4)."""

import pytest

from studies import second_order
from studies.records import DesignStudyResult, read_result
from synth.certify.norms import HINF_RTOL


@pytest.mark.slow
def test_seeded_second_order_is_no_worse_than_first_order(tmp_path, first_order_quick):
    seed = first_order_quick[0] / "result.json"
    assert second_order.main(["--out", str(tmp_path / "second"), "--quick",
                              "--seed-from", str(seed)]) == 0
    first = read_result(DesignStudyResult, seed)
    second = read_result(DesignStudyResult, tmp_path / "second" / "result.json")
    assert second.order == 2 and second.headline.certificate.passed
    assert len(second.headline.compensator.den[0]) == 3  # a biquadratic
    for one, two in zip(first.by_radius_bound, second.by_radius_bound):
        assert one.pinion_radius_bound == two.pinion_radius_bound
        # seeded from the first-order design, whose loop never increases gamma; the two
        # indices are hinf_norm values, each to HINF_RTOL
        assert two.index <= one.index * (1 + HINF_RTOL)
