"""The randomised network, certificate and norm tests again, over 20 further seeds each.

A tolerance that holds for one draw on one machine's floating point can fail for another
(issue 18): these reruns of the default suite's generators (imported, not copied) make such
a failure show up here first. Seeds 101-120, disjoint from the default suite's.
"""

import numpy as np
import pytest

from tests.synth.networks.network_cases import (random_bicubic, random_biquadratic,
                                               random_biquartic, realise_checked)
from tests.synth.certify.test_norms import check_exact_methods_agree
from tests.synth.certify.test_positive_real import check_sums_of_pr_terms
from tests.synth.certify.test_positive_real_springs import (all_cases, check_full_certificates,
                                                            check_scattering_path)

SEEDS = range(101, 121)

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]


@pytest.mark.parametrize("seed", SEEDS)
def test_random_admittances_are_realised(seed):
    """20 biquadratics, 10 bicubics and 10 biquartics per seed, each network checked by the
    library's rule on a grid of its own (network_cases.realise_checked)."""
    rng = np.random.default_rng(seed)
    for generate, count in ((random_biquadratic, 20), (random_bicubic, 10),
                            (random_biquartic, 10)):
        for _ in range(count):
            realise_checked(*generate(rng))


@pytest.mark.parametrize("seed", SEEDS)
def test_certificates_match_the_closed_forms(seed):
    """52 spring draws per seed (every kind four times) through the scattering path and the
    full certificate, and the sums of PR terms."""
    compared = [(i, case) for i, case, skip in all_cases(seed, 52) if not skip]
    check_scattering_path(compared)
    lmi_band = check_full_certificates(compared)
    assert len(lmi_band) <= 5, lmi_band  # the default suite's bound (measured: 1 in 686)
    check_sums_of_pr_terms(seed)


@pytest.mark.parametrize("seed", SEEDS)
def test_exact_norm_methods_agree(seed):
    check_exact_methods_agree(seed)
