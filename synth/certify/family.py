"""A plant family as numpy arrays, for the loop's many evaluations of candidate compensators.

The convex-concave loop (:mod:`synth.loop.convex_concave`) and the initial search
(:mod:`synth.start.initial`) evaluate hundreds of candidates on the same plants. Building
python-control objects for each (a StateSpace per loop, a balancing per call) cost more
than the arithmetic, so :class:`PlantFamily` keeps every plant once as balanced arrays
with its eigendecomposition (:class:`synth.certify.norms.FrequencyResponse`), and evaluates a
candidate on all plants with numpy: plant frequency responses, closed-loop matrices by the
same formula as :func:`synth.certify.norms.sensitivity_statespace`, their eigenvalues, and exact
norms by slycot ab13dd (:func:`synth.certify.norms.ab13dd_norm`).

Nothing here is a certificate: the returned design is re-verified from scratch by
:func:`synth.certify.design.verify_design` with the python-control based functions.
"""

from __future__ import annotations

from collections.abc import Sequence

import control
import numpy as np

from synth.compensator import PassiveCompensator, balance_realization
from synth.certify.norms import (FrequencyResponse, ab13dd_norm, loop_matrices,
                                 sensitivity_matrices, spring_absorption)

__all__ = ["PlantFamily", "Loop"]

class Loop:
    """The closed loop of one plant with one compensator: S = (I + P K)^-1.

    Attributes
    ----------
    A, B, C, D : ndarray
        Balanced realisation of S, states [x_P; x_K] (no reduction, so the eigenvalues
        are all the closed-loop poles).
    poles : ndarray
        Eigenvalues of A (rad/s, complex).
    """

    def __init__(self, A, B, C, D):
        self.A, self.B, self.C = balance_realization(A, B, C)
        self.D = D
        self.poles = np.linalg.eigvals(self.A) if self.A.shape[0] else np.zeros(0, complex)

    @property
    def abscissa(self) -> float:
        """Largest real part of the poles (1/s); -inf without states."""
        return float(self.poles.real.max()) if self.poles.size else -np.inf

    def norm(self) -> tuple[float, float]:
        """||S||_inf and its peak frequency (rad/s) by ab13dd; assumes a stable loop."""
        return ab13dd_norm(self.A, self.B, self.C, self.D)


class PlantFamily:
    """The plants of one design problem, each realised and diagonalised once.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        Already validated m x m continuous-time plants (:func:`synth.validation.check_plants`).
    """

    def __init__(self, plants: Sequence[control.StateSpace]):
        self.matrices = [tuple(np.asarray(X, dtype=float) for X in (p.A, p.B, p.C, p.D))
                         for p in plants]
        self.responses = [FrequencyResponse(*abcd) for abcd in self.matrices]
        self.open_loop_poles = [r.modal[0] if r.modal is not None else np.linalg.eigvals(r.A)
                                for r in self.responses]
        self.absorptions = [spring_absorption(*abcd) for abcd in self.matrices]

    def __len__(self) -> int:
        return len(self.matrices)

    def response(self, i: int, omega: np.ndarray) -> np.ndarray:
        """P_i(j omega), shape (len(omega), m, m)."""
        return self.responses[i](omega)

    @property
    def index_floor(self) -> float:
        """A lower bound of every compensator's index: 1 when every plant is strictly
        proper (S_i(j inf) = I), else 0 (no bound claimed)."""
        return 1.0 if all(not np.any(D) for _, _, _, D in self.matrices) else 0.0

    def loops(self, comp: PassiveCompensator) -> list[Loop]:
        """The closed loop of every plant with ``comp`` (u = -K y; springs as in
        :func:`synth.certify.norms.loop_matrices`)."""
        return [Loop(*loop_matrices(*abcd, comp, absorption))
                for abcd, absorption in zip(self.matrices, self.absorptions)]

    def abscissae(self, comps: Sequence[PassiveCompensator]) -> np.ndarray:
        """Closed-loop spectral abscissae (1/s) of every compensator with every plant.

        Returns
        -------
        ndarray, shape (len(comps), n_plants)
            -inf for a loop without states. The compensators without springs are stacked by
            state size, each stack's loops built in one call
            (:func:`synth.certify.norms.sensitivity_matrices`, bit for bit those of
            :func:`synth.certify.norms.loop_matrices`); the eigenvalues of each plant's loops
            of one size are computed in one batched call (LAPACK balances each matrix itself).
        """
        out = np.full((len(comps), len(self)), -np.inf)
        stacks: dict[int, list] = {}
        with_springs = []
        for c, comp in enumerate(comps):
            if np.any(comp.springs):
                with_springs.append(c)
            else:
                realization = comp.realization()
                stacks.setdefault(realization[0].shape[0], []).append((c, realization))
        stacked = {size: ([c for c, _ in items],
                          [np.stack([r[j] for _, r in items]) for j in range(4)])
                   for size, items in stacks.items()}
        for i, (abcd, absorption) in enumerate(zip(self.matrices, self.absorptions)):
            by_size: dict[int, tuple[list, list]] = {
                size: (list(rows), [sensitivity_matrices(*abcd, *matrices)[0]])
                for size, (rows, matrices) in stacked.items()}
            for c in with_springs:
                A = loop_matrices(*abcd, comps[c], absorption)[0]
                rows, blocks = by_size.setdefault(A.shape[0] - abcd[0].shape[0], ([], []))
                rows.append(c)
                blocks.append(A[None])
            for rows, blocks in by_size.values():
                loops = np.concatenate(blocks)
                if loops.shape[-1]:
                    out[rows, i] = np.linalg.eigvals(loops).real.max(axis=1)
        return out
