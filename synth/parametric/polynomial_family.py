"""Plant families whose state matrix is a polynomial in their parameter, and their closed loops.

A plant x' = A(p) x + B u, y = C x + D u with A(p) = A_0 + p A_1 + ... + p^d A_d and B, C, D
independent of p closes, with any compensator K of realisation (A_K, B_K, C_K, D_K), into
a closed-loop matrix of the same degree in p: the loop adds a constant to A_0 only. That is
what :func:`synth.find_crossings` needs to find every crossing of a design exactly.
(An aeroelastic section with a rational approximation of the Theodorsen function is such a
family in the wind speed: with a quartic one, A(U) is quadratic in U and B, C are constant.)

:func:`polynomial_plant` finds the coefficients of a family given as a callable p -> plant by
interpolation at Chebyshev nodes, and checks at other points that the family is polynomial
of that degree; :func:`closed_loop_coefficients` gives the closed loop's. Springs to ground
(K_j / s on a rate output, :attr:`synth.compensator.PassiveCompensator.springs`) act on the
displacement whose rate is y, y = d/dt (C_d x), as in :func:`synth.certify.norms.loop_matrices`; the
displacement output C_d = C A(p)^-1 is kept when it is the same at every node (for a
mechanism it is a selection of position states).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import control
import numpy as np

from synth.compensator import PassiveCompensator
from synth.exceptions import InvalidInputError
from synth.certify.norms import sensitivity_matrices
from synth.validation import check_integer, check_interval, check_statespace

__all__ = ["PolynomialPlant", "polynomial_plant", "closed_loop_coefficients"]

#: The interpolated family must reproduce A(p) at the check points to this relative
#: accuracy (||A(p) - sum p^k A_k||_F <= FIT_RTOL ||A(p)||_F), and B, C, D and the
#: displacement must agree at every node to it. Interpolation at d + 1 <= 5 Chebyshev nodes
#: amplifies the rounding of the samples (~1e-16 cond of the model's own computation) by the
#: Lebesgue constant (< 3) and the rescaling to [-1, 1]: 1e-9 leaves a margin of 1e5 over
#: it, while a family that is not polynomial of the degree misses by far more.
FIT_RTOL = 1e-9


@dataclass(frozen=True)
class PolynomialPlant:
    """x' = (sum_k p^k A_k) x + B u, y = C x + D u.

    Attributes
    ----------
    A : tuple of ndarray
        A_0, ..., A_d (n x n), ascending in p.
    B, C, D : ndarray
        n x m, m x n, m x m, independent of p.
    displacement : ndarray or None
        C_d (m x n) with C_d A(p) = C and C_d B = 0 for every p (y is the rate of C_d x), if
        the family has one; springs act on it.
    interval : tuple of float
        The parameter range the coefficients were fitted and checked on.
    """

    A: tuple[np.ndarray, ...]
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    displacement: np.ndarray | None
    interval: tuple[float, float]

    def state_matrix(self, p: float) -> np.ndarray:
        """A(p) (Horner)."""
        out = np.zeros_like(self.A[0])
        for A in reversed(self.A):
            out = out * p + A
        return out

    def at(self, p: float) -> control.StateSpace:
        """The plant at parameter p."""
        return control.ss(self.state_matrix(p), self.B, self.C, self.D)


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    scale = max(np.linalg.norm(a), np.linalg.norm(b))
    return float(np.linalg.norm(a - b) / scale) if scale else 0.0


def polynomial_plant(plant_of: Callable[[float], control.StateSpace], *, degree: int,
                     interval: tuple[float, float]) -> PolynomialPlant:
    """The coefficients of a plant family that is polynomial in its parameter.

    Parameters
    ----------
    plant_of : callable p -> control.StateSpace
        The family (e.g. wind speed -> plant); m x m, the same realisation structure at
        every p, with A polynomial in p and B, C, D constant.
    degree : int
        d >= 1, the degree of A(p).
    interval : (float, float)
        lower < upper: the nodes (d + 1 Chebyshev points) and the two check points (between
        nodes) lie in it.

    Returns
    -------
    PolynomialPlant

    Raises
    ------
    InvalidInputError
        Bad arguments, plants of different shapes, B, C or D depending on p, or A(p) not
        polynomial of this degree (the message gives the misfit).
    """
    degree = check_integer(degree, "degree", minimum=1)
    lo, hi = check_interval(interval)
    if not callable(plant_of):
        raise InvalidInputError(f"plant_of: expected a callable p -> control.StateSpace, "
                                f"found {type(plant_of).__name__}")
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    k = np.arange(degree + 1)
    nodes_t = np.cos((2 * k + 1) * np.pi / (2 * degree + 2))           # Chebyshev, in (-1, 1)
    checks_t = np.array([(nodes_t[0] + nodes_t[1]) / 2, (nodes_t[-2] + nodes_t[-1]) / 2])
    plants = [check_statespace(plant_of(centre + half * t), f"plant_of({centre + half * t:g})")
              for t in np.concatenate([nodes_t, checks_t])]
    first = plants[0]
    for p in plants[1:]:
        for label in "ABCD":
            if getattr(p, label).shape != getattr(first, label).shape:
                raise InvalidInputError(f"plant_of: expected the same shapes at every p, found "
                                        f"{label} of shape {getattr(p, label).shape} and "
                                        f"{getattr(first, label).shape}")
    B, C, D = (np.asarray(getattr(first, label), dtype=float) for label in "BCD")
    for p, t in zip(plants, np.concatenate([nodes_t, checks_t])):
        for label, ref in zip("BCD", (B, C, D)):
            if _relative(np.asarray(getattr(p, label), dtype=float), ref) > FIT_RTOL:
                raise InvalidInputError(f"plant_of: expected {label} independent of p, found it "
                                        f"changing at p = {centre + half * t:g}")
    # A(centre + half t) = sum_k t^k T_k: solve the Vandermonde system at the nodes, then
    # expand back to powers of p (binomial), all on stacked matrices
    samples = np.stack([np.asarray(p.A, dtype=float) for p in plants[:degree + 1]])
    vander = np.vander(nodes_t, degree + 1, increasing=True)
    T = np.linalg.solve(vander, samples.reshape(degree + 1, -1)).reshape(samples.shape)
    coeffs = [sum(math.comb(j, i) * (-centre) ** (j - i) * T[j] / half ** j
                  for j in range(i, degree + 1)) for i in range(degree + 1)]
    family = PolynomialPlant(A=tuple(coeffs), B=B, C=C, D=D, displacement=None,
                             interval=(lo, hi))
    for p, t in zip(plants[degree + 1:], checks_t):
        misfit = _relative(family.state_matrix(centre + half * t), np.asarray(p.A, dtype=float))
        if misfit > FIT_RTOL:
            raise InvalidInputError(f"plant_of: expected A(p) polynomial of degree {degree}, "
                                    f"but the fit misses A({centre + half * t:g}) by "
                                    f"{misfit:.3g} (relative)")
    return PolynomialPlant(A=family.A, B=B, C=C, D=D, displacement=_displacement(plants, B, C, D),
                           interval=(lo, hi))


def _displacement(plants, B, C, D) -> np.ndarray | None:
    """C A(p)^-1 if it is the same at every sampled p and is a displacement of y
    (D = 0 and C_d B = 0, so that y = d/dt C_d x); else None."""
    if np.any(D):
        return None
    try:
        rows = [np.linalg.solve(np.asarray(p.A, dtype=float).T, C.T).T for p in plants]
    except np.linalg.LinAlgError:
        return None
    Cd = rows[0]
    if any(_relative(r, Cd) > FIT_RTOL for r in rows[1:]):
        return None
    if np.linalg.norm(Cd @ B) > FIT_RTOL * np.linalg.norm(Cd) * np.linalg.norm(B):
        return None
    return Cd


def closed_loop_coefficients(plant: PolynomialPlant, comp: PassiveCompensator
                             ) -> tuple[np.ndarray, ...]:
    """The coefficients of the closed-loop matrix A_cl(p) of u = -K(s) y, ascending in p.

    States [x_P; x_K]: A_cl,0 = the closed loop of (A_0, B, C, D) with K (as
    :func:`synth.certify.norms.sensitivity_matrices`), A_cl,k = blockdiag(A_k, 0) for k >= 1. With
    springs and a displacement output, the springs act on it, u = -K_s C_d x - K_0 y (K_0 the
    rest of the network, :meth:`PassiveCompensator.remainder`), so that the loop has no
    integrator state (as :func:`synth.certify.norms.loop_matrices`); without a displacement output a
    spring is an integrator of y.

    Raises
    ------
    InvalidInputError
        Not a PolynomialPlant or a PassiveCompensator, or channel counts that differ.
    """
    if not isinstance(plant, PolynomialPlant):
        raise InvalidInputError(f"plant: expected a PolynomialPlant, found {type(plant).__name__}")
    if not isinstance(comp, PassiveCompensator):
        raise InvalidInputError(f"comp: expected a PassiveCompensator, found {type(comp).__name__}")
    m = plant.D.shape[0]
    if comp.n_channels != m:
        raise InvalidInputError(f"comp: expected {m} channels for the {m} x {m} plant, found "
                                f"{comp.n_channels}")
    springs = np.asarray(comp.springs)
    A0 = plant.A[0]
    if np.any(springs) and plant.displacement is not None:
        A0 = A0 - plant.B @ np.diag(springs) @ plant.displacement
        comp = comp.remainder()
    A, *_ = sensitivity_matrices(A0, plant.B, plant.C, plant.D, *comp.realization())
    n, N = A0.shape[0], A.shape[0]
    rest = []
    for Ak in plant.A[1:]:
        M = np.zeros((N, N))
        M[:n, :n] = Ak
        rest.append(M)
    return (A, *rest)
