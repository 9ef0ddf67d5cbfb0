"""synth.certify.family.PlantFamily.abscissae, which stacks the compensators without springs by
state size: each abscissa is, bit for bit, the one of that loop built alone
(synth.certify.norms.loop_matrices) with its eigenvalues computed alone."""

import numpy as np
import pytest

from synth.certify.family import PlantFamily
from synth.certify.norms import loop_matrices
from synth.compensator import PassiveCompensator
from synth.examples import family_mimo, family_siso


def _compensators(m: int, rng) -> list[PassiveCompensator]:
    """Dampers, lags of orders 1 and 2, and springs with a damper or a lag, interleaved."""
    comps = []
    for _ in range(6):
        c, z, p = rng.uniform(0.1, 10.0, size=3)
        comps += [PassiveCompensator.symmetric((c,), (1.0,), m),
                  PassiveCompensator.symmetric((c, c * z), (1.0, p), m),
                  PassiveCompensator.symmetric(np.convolve((c, c * z), (1.0, p)),
                                               np.convolve((1.0, p), (1.0, z + p)), m),
                  PassiveCompensator.symmetric((c, z), (1.0, 0.0), m),
                  PassiveCompensator.symmetric((c, c * (z + p), z * p), (1.0, p, 0.0), m)]
    return comps


@pytest.mark.parametrize("family", [family_siso(5), family_mimo(5)], ids=["siso", "mimo"])
def test_abscissae_are_those_of_each_loop_alone(family):
    """Bitwise: the same BLAS and LAPACK calls on each matrix (the stack only batches
    them), so the equality holds on any IEEE-754 machine."""
    comps = _compensators(family[0].ninputs, np.random.default_rng(3))
    found = PlantFamily(family).abscissae(comps)
    plants = PlantFamily(family)
    for c, comp in enumerate(comps):
        for i, (abcd, absorption) in enumerate(zip(plants.matrices, plants.absorptions)):
            A = loop_matrices(*abcd, comp, absorption)[0]
            expected = np.linalg.eigvals(A[None])[0].real.max()
            assert found[c, i].tobytes() == expected.tobytes(), (c, i)
