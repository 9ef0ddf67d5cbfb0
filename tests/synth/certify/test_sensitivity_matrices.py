"""synth.certify.norms.sensitivity_matrices writes its blocks into preallocated arrays (it runs
for every candidate of the loop): the same numbers, to the last bit, as stacking the blocks
of S = (I + P K)^-1 by their formula (the function's Notes), for real and complex data and
for plants with and without a feedthrough."""

import numpy as np
import pytest

from synth.certify.norms import sensitivity_matrices


def _stacked(Ap, Bp, Cp, Dp, Ak, Bk, Ck, Dk):
    m = Dp.shape[0]
    E = np.linalg.inv(np.eye(m) + Dp @ Dk)
    Cy = E @ np.hstack([Cp, -Dp @ Ck])
    Cu = np.hstack([np.zeros((m, Ap.shape[0])), -Ck]) - Dk @ Cy
    A = np.block([[Ap, np.zeros((Ap.shape[0], Ak.shape[0]))],
                  [np.zeros((Ak.shape[0], Ap.shape[0])), Ak]]) + np.vstack([Bp @ Cu, Bk @ Cy])
    return A, np.vstack([Bp @ (-Dk @ E), Bk @ E]), Cy, E


@pytest.mark.parametrize("seed", range(40))
def test_the_same_bits_as_stacking_the_blocks(seed):
    """Bitwise: the same products and sums in the same order, only stored differently, so
    the equality holds on any IEEE-754 machine (the reference runs the same BLAS calls)."""
    rng = np.random.default_rng(seed)
    n, k, m = int(rng.integers(1, 16)), int(rng.integers(0, 5)), int(rng.integers(1, 4))
    shapes = [(n, n), (n, m), (m, n), (m, m), (k, k), (k, m), (m, k), (m, m)]
    mats = [rng.normal(size=shape) * 10.0 ** rng.integers(-4, 5) for shape in shapes]
    mats[7] = np.diag(np.diag(mats[7]))
    if seed % 2:
        mats[3] = np.zeros((m, m))                      # strictly proper
    if seed % 4 == 3:
        for j in rng.choice(8, size=3, replace=False):
            mats[j] = mats[j] + 1j * rng.normal(size=mats[j].shape)
    for found, expected in zip(sensitivity_matrices(*mats), _stacked(*mats)):
        assert found.dtype == expected.dtype and found.shape == expected.shape
        assert found.tobytes() == expected.tobytes()


@pytest.mark.parametrize("seed", range(10))
def test_a_stack_of_compensators_gives_each_slice_bit_for_bit(seed):
    """The batched call (the initial search's): slice c is the 2-D call with compensator c,
    bitwise (numpy's matmul runs the same BLAS call on each slice as on a 2-D operand)."""
    rng = np.random.default_rng(100 + seed)
    n, k, m, count = int(rng.integers(1, 16)), int(rng.integers(1, 5)), int(rng.integers(1, 4)), 7
    plant = [rng.normal(size=shape) for shape in ((n, n), (n, m), (m, n))]
    plant.append(np.zeros((m, m)) if seed % 2 else rng.normal(size=(m, m)))
    stack = [rng.normal(size=(count,) + shape) for shape in ((k, k), (k, m), (m, k))]
    stack.append(np.stack([np.diag(rng.normal(size=m)) for _ in range(count)]))
    found = sensitivity_matrices(*plant, *stack)
    for c in range(count):
        for part, expected in zip(found, sensitivity_matrices(*plant, *(X[c] for X in stack))):
            assert (part[c] if part.ndim == 3 else part).tobytes() == expected.tobytes()
