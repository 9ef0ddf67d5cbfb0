"""The PR-lemma LMI is solved once per realisation and process (synth.certify.positive_real
._solve_kyp): a repeat gives the same certificate, its P a copy of its own."""

import numpy as np

from synth.certify import positive_real
from synth.certify.positive_real import certify_positive_real


def test_a_repeated_certificate_is_the_same_and_solved_once():
    num, den = (0.5, 3.0, 2.0), (1.0, 1.7, 0.9)
    first = certify_positive_real(num, den)
    hits = positive_real._kyp_memo.cache_info().hits
    again = certify_positive_real(num, den)
    assert positive_real._kyp_memo.cache_info().hits > hits
    assert first.passed and again.passed and first.solver_status == again.solver_status
    assert again.P.tobytes() == first.P.tobytes() and again.lmi_margin == first.lmi_margin
    again.P[:] = np.nan                     # a caller's copy: the next one is untouched
    assert certify_positive_real(num, den).P.tobytes() == first.P.tobytes()
