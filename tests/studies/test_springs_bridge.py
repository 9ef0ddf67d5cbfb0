"""A spring to ground on the bridge: synth's closed loop against the mechanism modelled in models.

models.closed_loop_poles puts each network's spring K = lim s Y(s) into the structural
stiffness (a rack stiffness, B_u K G) and realises only Y - K/s; synth.certify.norms.loop_matrices
realises K/s + Y0 on the plant of models.linearize without an integrator. Both are exact, so
the spectra agree to rounding; neither has the spurious zero eigenvalue of an integrator.
"""

from __future__ import annotations

import numpy as np
import pytest

from models import ControlledSection, closed_loop_poles as mechanism_poles
from models import linearize
from studies.designs import Conventions, base_section, design_section, network_admittance
from synth import PassiveCompensator
from synth.certify.norms import loop_eigenvalues

from tests.models.spectra import assert_same_spectrum
from models import PAPER_MOUNTING, Mounting

GROUND = Mounting("ground")
HINGE = Mounting("hinge")

CASES = [  # (K, Y0 num, Y0 den): spring + damper, spring + lag, spring + biproper lag
    (590.0, (2.0e4,), (1.0,)),
    (1.2e3, (2.1e4 * 1.0,), (1.0, 0.27)),
    (300.0, (800.0, 2.6e4), (1.0, 0.3)),
]


@pytest.mark.parametrize("mounting, inertia", [(GROUND, "physical"), (PAPER_MOUNTING, "paper"),
                                               (HINGE, "physical")])
@pytest.mark.parametrize("spring, num0, den0", CASES)
@pytest.mark.parametrize("wind_speed", [20.0, 69.0])
def test_synth_spring_loop_equals_the_rack_stiffness_mechanism(mounting, inertia, spring, num0,
                                                               den0, wind_speed):
    section = design_section(base_section(None), 1.5579, Conventions(inertia, mounting.name))
    num = np.polyadd(np.append(num0, 0.0), spring * np.asarray(den0, dtype=float))
    comp = PassiveCompensator.symmetric(tuple(num), tuple(np.append(den0, 0.0)), 2)
    plant = linearize(ControlledSection(section, pinion_radius=1.0, mounting=mounting), wind_speed)
    ours = loop_eigenvalues(plant, comp)
    theirs = mechanism_poles(ControlledSection(section, pinion_radius=1.0, mounting=mounting),
                             network_admittance(comp), wind_speed)
    assert ours.size == theirs.size == plant.nstates + 2 * (len(den0) - 1)
    assert_same_spectrum(ours, theirs, rtol=1e-9)
