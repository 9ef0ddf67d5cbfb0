"""Positive-real compensators by construction: the port-Hamiltonian parametrisation.

Phase 1 of the synthesis (:mod:`synth.start.stabilize`) searches over compensators that are
positive real for every value of the parameters, so that no constraint is needed. Every
channel Y_j is, in the problem's internal units (:class:`synth.certify.design.Scaling`),

    Y0 = D + C (sI - A)^-1 B,   A = J - R,  B = G - P,  C = (G + P)^T,  D = S,
    [[R, P], [P^T, S]] = L L^T + PH_MARGIN I,      J = U - U^T,

with U strictly upper triangular (n0 x n0), G (n0), L lower triangular ((n0 + 1) x (n0 + 1))
free; with ``springs``, plus a spring Y = k / s + Y0 with k = x^2 (or, with a bound,
k = k_max x^2 / (1 + x^2) < k_max), n0 = order - 1.

Why every such Y is positive real: with the storage V = |x|^2 / 2,
u y - dV/dt = [x; u]^T (L L^T + PH_MARGIN I) [x; u] >= PH_MARGIN (|x|^2 + u^2), so the system
is passive (strictly, by PH_MARGIN), and a passive linear system with a positive definite
storage is positive real (Willems 1972; van der Schaft, L2-Gain and Passivity Techniques,
3rd ed., 2017, Sec. 6.1). Conversely every positive-real Y with a minimal realisation has a
KYP matrix Q > 0, and the state change x -> Q^(1/2) x makes Q = I, which is this form
(:meth:`PortHamiltonian.from_compensator`). A spring k/s with k >= 0 is positive real (a
lossless pole at s = 0 with a positive residue).

Symmetric designs share one parameter group across the channels; independent ones have one
group per channel. The map from the parameters to (A, B, C, D) is polynomial, hence complex
analytic, which is what :mod:`synth.start.stabilize` uses for exact derivatives by complex steps.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from synth.compensator import PassiveCompensator
from synth.certify.design import Scaling
from synth.exceptions import InvalidInputError, NotPositiveRealError
from synth.certify.positive_real import certify_positive_real

__all__ = ["PortHamiltonian", "PH_MARGIN"]

#: Strict passivity of every candidate, in internal units (the plants' unit gain and
#: frequency): Re Y'(jw) >= PH_MARGIN at every w. It keeps the independent certificate from
#: being decided by rounding on the boundary of positive realness, at the cost of a damper of
#: a millionth of the unit loop gain.
PH_MARGIN = 1e-6
#: Relative jitter added before the Cholesky factor of a start's [[R, P], [P^T, S]]: a
#: lossless part makes it singular, and 1e-12 of its trace is far below anything that
#: matters in a start.
CHOLESKY_JITTER = 1e-12
#: A start's spring at or above the bound is moved this fraction below it: the bounded
#: spring k_max x^2 / (1 + x^2) reaches k_max only as x -> inf, and at 1e-4 below it x = 100,
#: well inside synth.start.stabilize.THETA_BOUND.
START_SPRING_RTOL = 1e-4
#: Dissipation of the states added to pad a start of lower order (internal units, 1/s'): a
#: decoupled, stable state at the problem's unit frequency.
PAD_DISSIPATION = 1.0


@dataclass(frozen=True)
class PortHamiltonian:
    """The parameter vector theta of a diagonal compensator, and its maps.

    Parameters
    ----------
    order : int
        Order of every channel (counting the spring's pole with ``springs``).
    n_channels : int
        m.
    symmetric : bool
        One parameter group for all channels.
    springs : bool
        Every channel carries a spring k/s.
    max_spring : float or None
        Bound on k in internal units (sigma K / omega0), exclusive; None for none.
    """

    order: int
    n_channels: int
    symmetric: bool
    springs: bool = False
    max_spring: float | None = None

    def __post_init__(self):
        if self.order - int(self.springs) < 0:
            raise InvalidInputError(f"order: expected >= 1, found {self.order}")

    @property
    def n_states(self) -> int:
        """n0, the states of Y0 per channel."""
        return self.order - int(self.springs)

    @property
    def n_groups(self) -> int:
        return 1 if self.symmetric else self.n_channels

    @property
    def group_size(self) -> int:
        n = self.n_states
        return n * (n - 1) // 2 + n + (n + 1) * (n + 2) // 2 + int(self.springs)

    @property
    def size(self) -> int:
        return self.n_groups * self.group_size

    def group(self, channel: int) -> int:
        return 0 if self.symmetric else channel

    @functools.cached_property
    def _indices(self):
        """Index arrays of the vectorised maps (computed once per form)."""
        n, m = self.n_states, self.n_channels
        sizes = np.cumsum([n * (n - 1) // 2, n, (n + 1) * (n + 2) // 2])
        channels = np.arange(m)
        groups = np.zeros(m, dtype=int) if self.symmetric else channels
        a, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        return {"sizes": sizes, "upper": np.triu_indices(n, 1), "lower": np.tril_indices(n + 1),
                "groups": groups,
                "block_rows": (channels[:, None, None] * n + a).ravel(),
                "block_cols": (channels[:, None, None] * n + b).ravel(),
                "states": (channels[:, None] * n + np.arange(n)).ravel(),
                "state_channels": np.repeat(channels, n)}

    def group_matrices(self, theta):
        """(A0, B0, C0, D0, k) of every group: Y0 = D0 + C0 (sI - A0)^-1 B0 and the spring k.

        ``theta`` may carry leading batch axes and be complex (the map is polynomial):
        A0 (..., G, n0, n0), B0 and C0 (..., G, n0), D0 and k (..., G) (k = 0 without springs).
        """
        n, idx = self.n_states, self._indices
        t = np.asarray(theta)
        t = t.reshape(t.shape[:-1] + (self.n_groups, self.group_size))
        u, G = t[..., :idx["sizes"][0]], t[..., idx["sizes"][0]:idx["sizes"][1]]
        l, x = t[..., idx["sizes"][1]:idx["sizes"][2]], t[..., idx["sizes"][2]:]
        batch = t.shape[:-1]
        U = np.zeros(batch + (n, n), dtype=t.dtype)
        U[..., idx["upper"][0], idx["upper"][1]] = u
        L = np.zeros(batch + (n + 1, n + 1), dtype=t.dtype)
        L[..., idx["lower"][0], idx["lower"][1]] = l
        M = L @ np.swapaxes(L, -1, -2) + PH_MARGIN * np.eye(n + 1)
        R, P, S = M[..., :n, :n], M[..., :n, n], M[..., n, n]
        if self.springs:
            x2 = x[..., 0] ** 2
            k = x2 if self.max_spring is None else self.max_spring * x2 / (1 + x2)
        else:
            k = np.zeros(batch, dtype=t.dtype)
        return U - np.swapaxes(U, -1, -2) - R, G - P, G + P, S, k

    def realization(self, theta):
        """(Ak, Bk, Ck, Dk, k) of the m x m diagonal compensator without its springs.

        Block-diagonal, channel j's n0 states in the j-th block; k (..., m) the springs.
        Batch axes and complex theta as in :meth:`group_matrices`.
        """
        A0, B0, C0, D0, k = self.group_matrices(theta)
        n, m, idx = self.n_states, self.n_channels, self._indices
        g = idx["groups"]
        batch = A0.shape[:-3]
        Ak = np.zeros(batch + (m * n, m * n), dtype=A0.dtype)
        Ak[..., idx["block_rows"], idx["block_cols"]] = A0[..., g, :, :].reshape(batch + (-1,))
        Bk = np.zeros(batch + (m * n, m), dtype=B0.dtype)
        Bk[..., idx["states"], idx["state_channels"]] = B0[..., g, :].reshape(batch + (-1,))
        Ck = np.zeros(batch + (m, m * n), dtype=C0.dtype)
        Ck[..., idx["state_channels"], idx["states"]] = C0[..., g, :].reshape(batch + (-1,))
        Dk = D0[..., g, None] * np.eye(m)
        return Ak, Bk, Ck, Dk, k[..., g]

    def to_compensator(self, theta: np.ndarray, scaling: Scaling) -> PassiveCompensator:
        """The compensator in the plants' units: Y(s) = Y'(s / omega0) / sigma, den monic.

        Y0's coefficients come from det(sI - A0) and det(sI - A0 + B0 C0) (for a scalar
        channel, C0 adj(sI - A0) B0 = det(sI - A0 + B0 C0) - det(sI - A0)); with a spring,
        num = s num0 + k den0 and den = s den0.
        """
        nums, dens = [], []
        for A0, B0, C0, D0, k in zip(*self.group_matrices(np.asarray(theta, dtype=float))):
            den = np.poly(A0) if A0.size else np.ones(1)
            num = D0 * den + ((np.poly(A0 - np.outer(B0, C0)) - den) if A0.size else 0.0)
            if self.springs:
                num = np.polyadd(np.append(num, 0.0), k * den)
                den = np.append(den, 0.0)
            order = den.size - 1
            powers = scaling.omega0 ** np.arange(order + 1)     # descending: s^(order - i)
            nums.append(tuple(float(v) for v in np.real(num) * powers / scaling.sigma))
            dens.append(tuple(float(v) for v in np.real(den) * powers))
        return PassiveCompensator(num=tuple(nums[self.group(j)] for j in range(self.n_channels)),
                                  den=tuple(dens[self.group(j)] for j in range(self.n_channels)))

    def from_compensator(self, comp: PassiveCompensator, scaling: Scaling) -> np.ndarray:
        """Parameters of a positive-real compensator (a start), padded to this order.

        Per group (channel g, or channel 0 when symmetric): the spring K is split off
        (:attr:`PassiveCompensator.springs`; internal k' = sigma K / omega0), Y0's KYP matrix
        Q comes from its certificate (:func:`synth.certify_positive_real`), and
        the state change Q^(1/2) gives the port-Hamiltonian form (module docstring). The
        factor [[R, P], [P^T, S]] - PH_MARGIN I is projected onto the positive semidefinite
        cone (a start that is passive but not by PH_MARGIN moves by at most PH_MARGIN), and
        missing states are padded as decoupled ones (dissipation PAD_DISSIPATION).

        Raises
        ------
        InvalidInputError
            Wrong number of channels, unequal channels for a symmetric form, a spring without
            ``springs``, or a channel of higher order. (A spring at or above the bound is
            moved START_SPRING_RTOL below it; the caller checks the bound itself.)
        NotPositiveRealError
            A channel fails its certificate.
        """
        if comp.n_channels != self.n_channels:
            raise InvalidInputError(f"initial: expected {self.n_channels} channels, found "
                                    f"{comp.n_channels}")
        if self.symmetric and not comp.is_symmetric():
            raise InvalidInputError("initial: expected equal channels for a symmetric design, "
                                    "found different ones")
        springs = np.asarray(comp.springs) * scaling.sigma / scaling.omega0
        if not self.springs and np.any(springs):
            raise InvalidInputError(f"initial: expected no spring (a pole at s = 0) without "
                                    f"springs, found springs {list(comp.springs)}")
        rest = comp.remainder()
        theta = np.zeros(self.size)
        for g in range(self.n_groups):
            block = slice(g * self.group_size, (g + 1) * self.group_size)
            theta[block] = self._group_parameters(rest.num[g], rest.den[g], springs[g], scaling)
        return theta

    def _group_parameters(self, num, den, spring: float, scaling: Scaling) -> np.ndarray:
        n = self.n_states
        A, B, C, D = _port_hamiltonian_realization(num, den, scaling)
        r = A.shape[0]
        if r > n:
            raise InvalidInputError(f"initial: expected order <= {self.order}"
                                    f"{' (counting the spring pole at s = 0)' if self.springs else ''}"
                                    f", found a channel of order {r + int(self.springs)}")
        # (R, P, S) of the given states, then the padded ones: decoupled, dissipative
        M = np.zeros((n + 1, n + 1))
        M[:r, :r] = -(A + A.T) / 2
        M[:r, n] = M[n, :r] = (C - B) / 2
        M[n, n] = D
        M[r:n, r:n] = PAD_DISSIPATION * np.eye(n - r)
        lam, V = np.linalg.eigh(M - PH_MARGIN * np.eye(n + 1))
        M = (V * np.maximum(lam, 0.0)) @ V.T
        L = np.linalg.cholesky(M + CHOLESKY_JITTER * max(np.trace(M), 1.0) * np.eye(n + 1))
        U = np.zeros((n, n))
        U[:r, :r] = np.triu((A - A.T) / 2, 1)
        G = np.zeros(n)
        G[:r] = (B + C) / 2
        parts = [U[np.triu_indices(n, 1)], G, L[np.tril_indices(n + 1)]]
        if self.springs:
            if self.max_spring is not None:     # the bound is reached only as x -> inf
                spring = min(spring, self.max_spring * (1 - START_SPRING_RTOL))
            x2 = spring if self.max_spring is None else spring / (self.max_spring - spring)
            parts.append([np.sqrt(x2)])
        return np.concatenate(parts)


def _port_hamiltonian_realization(num, den, scaling: Scaling):
    """(A, B, C, D) of Y0' (internal units) whose KYP matrix is I: the storage |x|^2 / 2.

    The certificate is of Y0 in the plants' units, in its normalised form
    Y_n(s) = c Y0(w0 s) with the KYP matrix Q_n. Then Y0'(s') = sigma Y0(omega0 s')
    = b Y_n(s' / a) with a = w0 / omega0 and b = sigma / c, which has the realisation
    (a A_n, a B_n, b C_n, b D_n) and the KYP matrix (b / a) Q_n (the blocks of the KYP
    inequality scale by b). The state change x -> Q^(1/2) x then makes the KYP matrix I.
    B and C are returned as vectors.
    """
    dena = np.asarray(den, dtype=float)
    if dena.size == 1:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), scaling.sigma * float(num[-1] / den[0])
    cert = certify_positive_real(num, den)
    if not cert.passed:
        raise NotPositiveRealError(f"initial: expected a positive-real compensator, but a "
                                   f"channel is not certified positive real ({cert.reason})")
    An, Bn, Cn, Dn = cert.realization
    a = cert.frequency_scale / scaling.omega0
    b = scaling.sigma / cert.gain_scale
    if An.shape[0] == 0:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), b * float(Dn[0, 0])
    Q = (b / a) * cert.P
    lam, V = np.linalg.eigh((Q + Q.T) / 2)
    T = (V * np.sqrt(lam)) @ V.T
    Tinv = (V / np.sqrt(lam)) @ V.T
    A = T @ (a * An) @ Tinv
    B = (T @ (a * Bn))[:, 0]
    C = ((b * Cn) @ Tinv)[0, :]
    return A, B, C, b * float(Dn[0, 0])
