"""synth/certify/design.py: the agreement verify_design holds the two exact norm methods to,
max(norm_rtol, n u kappa), and the refusal of a norm not known to one digit."""

from __future__ import annotations

import numpy as np
import pytest

from synth.certify import design
from synth.certify.design import (MAX_NORM_RTOL, NORM_RTOL, PassiveDesign, norm_agreement_rtol,
                                  verify_design)
from synth.certify.norms import hinf_norm_hamiltonian, sensitivity_statespace
from synth.compensator import PassiveCompensator
from synth.examples import family_siso
from synth.exceptions import SolverFailedError

DAMPER = 0.5  # N s/m: stabilises every member of family_siso (tests/synth/certify/test_norms.py)


def _verify(plants, comp, **options) -> PassiveDesign:
    return verify_design(plants, comp, gamma_history=(), solver_statuses=(), iteration_times=(),
                         iterations=0, converged=True, method="phase1", **options)


def _one_loop():
    plant = family_siso(3)[2]          # the open-loop unstable end of the family
    return [plant], PassiveCompensator.symmetric((DAMPER,), (1.0,), 1)


def test_a_well_conditioned_loop_is_held_to_norm_rtol():
    plants = family_siso(6)
    result = _verify(plants, PassiveCompensator.symmetric((DAMPER,), (1.0,), 1))
    # these loops are damped well clear of the axis: n u kappa is far below 1e-6
    assert result.norm_rtols == (NORM_RTOL,) * len(plants)


@pytest.mark.parametrize("factor, passes", [(0.5, True), (2.0, False)])
def test_the_agreement_flips_at_the_conditioning_bound(monkeypatch, factor, passes):
    """With norm_rtol far below rounding, the bound is n u kappa alone; a second method off by
    half of it passes, off by twice it is a mismatch (the bound is the verdict's edge)."""
    plants, comp = _one_loop()
    norm_rtol = 1e-300
    sens = sensitivity_statespace(plants[0], comp)
    value, peak = hinf_norm_hamiltonian(sens)
    bound = norm_agreement_rtol(sens, peak, norm_rtol)
    assert bound > norm_rtol           # the conditioning term decides here
    first = design.hinf_norm_reporting(sens)[0]

    def shifted(sys, **_):
        return first * (1.0 + factor * bound), peak
    monkeypatch.setattr(design, "hinf_norm_hamiltonian", shifted)
    if passes:
        assert _verify(plants, comp, norm_rtol=norm_rtol).norm_rtols == (bound,)
    else:
        with pytest.raises(SolverFailedError, match="norms disagree") as error:
            _verify(plants, comp, norm_rtol=norm_rtol)
        assert error.value.status == "norm_mismatch"


def test_a_norm_not_known_to_one_digit_is_refused(monkeypatch):
    plants, comp = _one_loop()
    # a condition number with n u kappa = 0.1 n above MAX_NORM_RTOL (the loop has n = 4 states)
    monkeypatch.setattr(design, "hinf_norm_condition",
                        lambda sys, peak: 2 * MAX_NORM_RTOL / np.finfo(float).eps)
    with pytest.raises(SolverFailedError, match="known only to .* MAX_NORM_RTOL") as error:
        _verify(plants, comp)
    assert error.value.status == "ill_conditioned"


def test_the_record_keeps_the_accuracies_and_reads_old_records():
    plants, comp = _one_loop()
    result = _verify(plants, comp)
    data = result.to_json_dict()
    assert PassiveDesign.from_json_dict(data).norm_rtols == result.norm_rtols
    del data["norm_rtols"]             # a record from before the field
    assert PassiveDesign.from_json_dict(data).norm_rtols == ()
