"""The diagonal passive compensator K(s) = diag(Y_1(s), ..., Y_m(s)).

Conventions shared by all of synth/: the loop is closed as ``u = -K(s) y``
(y: what the network senses, e.g. a velocity; u: what it exerts, e.g. a force),
so a plain damper Y = c > 0 adds damping; each Y_j is a proper scalar rational
function stored as coefficient tuples in descending powers of s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from synth.exceptions import InvalidInputError
from synth.validation import check_frequencies, check_integer

__all__ = ["PassiveCompensator", "PR_RTOL", "balance_realization", "normalize_coefficients",
           "scalar_realization"]

#: Pole-zero pairs closer than this are cancelled before realising Y, relative to
#: max(|r|, sqrt(|r| typical)) for a root of magnitude |r| among roots of typical
#: (geometric mean) magnitude. Exact cancellations come back from np.roots with
#: errors ~1e-16 |r| (simple roots) up to ~1e-8 sqrt(|r| typical) (double roots,
#: whose error scales with sqrt(eps) and the polynomial's size); a residue this
#: small is numerically indistinguishable from none, and leaving it in would put an
#: almost uncontrollable mode (e.g. an unstable one) into the realisation. The
#: geometric mean alone as the scale would cancel, among roots spanning decades, a
#: small pair that is 1e-4 apart relative to itself (and could hide Re Y < 0).
CANCEL_RTOL = 1e-7

#: What "positive real" means in floating point, to every test of it in synth: Re Y(j w) may
#: dip below zero by at most PR_RTOL |Y(j w)|, i.e. cos(phase Y) >= -PR_RTOL, a phase beyond
#: 90 degrees by at most 1e-6 rad, read as touching the imaginary axis, not crossing it. The
#: certificates' scattering test (synth.certify.positive_real: ||S_n||_inf <= 1 + PR_RTOL,
#: which at |Y_n| = 1 reads so) and the entry test of network realisation
#: (synth.networks.rational.check_positive_real: min Re Y >= -PR_RTOL |Y| in units where Y is
#: of order one) both use it, so a certified Y is never refused as not positive real by the
#: realisation. Why 1e-6: ab13dd is accurate to 1e-10 and the balanced realisations lose at
#: most a few more digits, so it leaves 1e3 headroom over rounding, while a network could
#: exploit no violation this small (the realisation's self-check, CHECK_CAP = 1e-6, judges
#: any network built for a Y it admits).
PR_RTOL = 1e-6


def normalize_coefficients(num, den, name: str = "Y") -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Validate one proper scalar rational function and pad num to den's length.

    Parameters
    ----------
    num, den : sequence of float
        Coefficients in descending powers of s. Leading zeros of ``num`` are
        allowed (the padded convention); ``den`` must have a nonzero leading
        coefficient.
    name : str
        How the function is called in error messages (e.g. ``"channel 1"``).

    Returns
    -------
    num, den : tuple of float
        Same length n + 1, n = deg den.

    Raises
    ------
    InvalidInputError
        Empty, non-finite, non-numeric, leading zero in den, zero constant den,
        or improper (deg num > deg den).
    """
    arrays = []
    for label, coeffs in (("num", num), ("den", den)):
        try:
            a = np.atleast_1d(np.asarray(coeffs, dtype=float))
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{name} {label}: expected a sequence of real numbers, "
                                    f"found {coeffs!r}") from exc
        if a.ndim != 1 or a.size == 0:
            raise InvalidInputError(f"{name} {label}: expected a non-empty 1-D coefficient "
                                    f"sequence, found shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise InvalidInputError(f"{name} {label}: expected finite coefficients, found {a.tolist()}")
        arrays.append(a)
    n_arr, d_arr = arrays
    if d_arr[0] == 0.0:
        raise InvalidInputError(f"{name} den: expected a nonzero leading coefficient, "
                                f"found {d_arr.tolist()}")
    nz = np.flatnonzero(n_arr)
    n_arr = n_arr[nz[0]:] if nz.size else n_arr[-1:]
    if n_arr.size > d_arr.size:
        raise InvalidInputError(f"{name}: expected a proper function (deg num <= deg den), "
                                f"found deg num = {n_arr.size - 1} > deg den = {d_arr.size - 1}")
    padded = np.concatenate([np.zeros(d_arr.size - n_arr.size), n_arr])
    return tuple(float(x) for x in padded), tuple(float(x) for x in d_arr)


def _cancel_common_roots(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Remove pole-zero pairs that coincide within CANCEL_RTOL (num already stripped)."""
    rn, rd = list(np.roots(num)), np.roots(den)
    if not rn or rd.size == 0:
        return num, den
    mags = np.abs(np.concatenate([rn, rd]))
    typical = float(np.exp(np.mean(np.log(mags[mags > 0])))) if np.any(mags > 0) else 1.0
    kept_d = []
    for r in rd:
        dist = [abs(r - q) for q in rn]
        j = int(np.argmin(dist)) if dist else -1
        size = max(abs(r), abs(rn[j])) if j >= 0 else 0.0
        if j >= 0 and dist[j] <= CANCEL_RTOL * max(size, math.sqrt(size * typical)):
            rn.pop(j)
        else:
            kept_d.append(r)
    if len(kept_d) == rd.size:
        return num, den
    return (num[0] * np.atleast_1d(np.real(np.poly(rn))), den[0] * np.atleast_1d(np.real(np.poly(kept_d))))


def scalar_realization(num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Minimal, balanced state-space realisation of a proper scalar Y(s) = num/den.

    Returns
    -------
    A, B, C, D : ndarray
        Shapes (n, n), (n, 1), (1, n), (1, 1) with Y(s) = D + C (sI - A)^-1 B,
        n <= deg den.

    Notes
    -----
    Common pole-zero pairs are cancelled first (``CANCEL_RTOL``), so the
    controllable companion form of what remains is minimal; it is then
    diagonally balanced (``balance_realization``) so that the LMI and norm
    computations that use it see entries of similar size. (slycot ``tb01pd``
    is not used for this: its own balancing makes a residue of 1e-16 look
    controllable and observable in the scalar case.)
    """
    num, den = normalize_coefficients(num, den)
    nz = np.flatnonzero(num)
    if nz.size == 0:  # Y = 0
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.zeros((1, 1))
    n_arr, d_arr = _cancel_common_roots(np.asarray(num)[nz[0]:], np.asarray(den))
    n_arr = np.concatenate([np.zeros(d_arr.size - n_arr.size), n_arr])
    d = d_arr / d_arr[0]
    b = n_arr / d_arr[0]
    n = d.size - 1
    D = np.array([[b[0]]])
    r = b[1:] - b[0] * d[1:]  # strictly proper remainder, descending powers
    if n == 0 or not np.any(r):
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), D
    A = np.zeros((n, n))
    A[0, :] = -d[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = r.reshape(1, n)
    A, B, C = balance_realization(A, B, C)
    return A, B, C, D


def balance_realization(A, B, C) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal state similarity that balances [[A, B], [C, 0]] (transfer function unchanged).

    Why: models in SI units mix entries from 1e-6 to 1e7; eigenvalue, norm and
    LMI computations on the balanced realisation lose far fewer digits.
    Uses ``scipy.linalg.matrix_balance`` (LAPACK gebal, powers of 2, so exact).

    Returns
    -------
    A, B, C : ndarray
        T^-1 A T, T^-1 B c, C T / c with T diagonal and c a power of 2.
    """
    A, B, C = (np.asarray(X, dtype=float) for X in (A, B, C))
    k, m, p = A.shape[0], B.shape[1], C.shape[0]
    if k == 0:
        return A, B, C
    M = np.zeros((k + max(m, p), k + max(m, p)))
    M[:k, :k], M[:k, k:k + m], M[k:k + p, :k] = A, B, C
    _, (scaling, _) = scipy.linalg.matrix_balance(M, permute=False, separate=True)
    t = scaling[:k]
    # The input/output part of the scaling is not a similarity: use one common
    # power of 2 so that it cancels between B and C.
    c = np.exp2(np.round(np.mean(np.log2(scaling[k:]))))
    return A * t[None, :] / t[:, None], B / t[:, None] * c, C * t[None, :] / c


def _spring_split(num: tuple, den: tuple, channel: int) -> tuple[float, tuple, tuple]:
    """(K, num0, den0) with num/den = K/s + num0/den0, exact (see PassiveCompensator.springs)."""
    if den[-1] != 0.0 or num[-1] == 0.0:
        if den[-1] == 0.0:             # num and den share the factor s: cancel it exactly
            return _spring_split(num[:-1], den[:-1], channel)
        return 0.0, num, den
    d0 = np.asarray(den[:-1], dtype=float)
    if d0[-1] == 0.0:
        raise InvalidInputError(f"PassiveCompensator channel {channel}: expected at most a "
                                f"simple pole at s = 0, found den {list(den)}")
    spring = num[-1] / d0[-1]
    rest = np.asarray(num, dtype=float) - spring * np.concatenate([[0.0], d0])
    return float(spring), tuple(float(v) for v in rest[:-1]), tuple(float(v) for v in d0)


def _as_coefficient_table(value, field: str) -> tuple[tuple[float, ...], ...]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise InvalidInputError(f"PassiveCompensator.{field}: expected a sequence of coefficient "
                                f"sequences (one per channel), found {type(value).__name__}")
    if len(value) == 0:
        raise InvalidInputError(f"PassiveCompensator.{field}: expected at least one channel, found none")
    return tuple(value)


@dataclass(frozen=True)
class PassiveCompensator:
    """K(s) = diag(Y_1, ..., Y_m), each Y_j(s) = num[j](s) / den[j](s), proper.

    Parameters
    ----------
    num, den : tuple of tuple of float
        Per channel j, coefficients in descending powers of s; after
        construction ``num[j]`` is zero-padded to the length of ``den[j]``
        (n_j + 1, n_j = deg den[j]). Units: u/y per channel (e.g. N s/m for a
        force-from-velocity network).

    Raises
    ------
    InvalidInputError
        Mismatched channel counts, empty or non-finite coefficients, a zero
        leading denominator coefficient, or deg num > deg den; the message
        names the field and channel.

    Notes
    -----
    Being a ``PassiveCompensator`` does not prove passivity: that is what
    ``synth.certify.positive_real.certify_compensator`` certifies.
    """

    num: tuple[tuple[float, ...], ...]
    den: tuple[tuple[float, ...], ...]

    def __post_init__(self):
        num = _as_coefficient_table(self.num, "num")
        den = _as_coefficient_table(self.den, "den")
        if len(num) != len(den):
            raise InvalidInputError(f"PassiveCompensator: num has {len(num)} channels but den "
                                    f"has {len(den)}; expected the same number")
        pairs = [normalize_coefficients(n, d, name=f"PassiveCompensator channel {j}")
                 for j, (n, d) in enumerate(zip(num, den))]
        object.__setattr__(self, "num", tuple(p[0] for p in pairs))
        object.__setattr__(self, "den", tuple(p[1] for p in pairs))

    @property
    def n_channels(self) -> int:
        """m, the number of diagonal channels."""
        return len(self.den)

    @property
    def order(self) -> int:
        """Largest denominator degree over the channels."""
        return max(len(d) - 1 for d in self.den)

    @classmethod
    def symmetric(cls, num, den, n_channels: int) -> "PassiveCompensator":
        """The same Y(s) = num/den on every one of ``n_channels`` channels."""
        n_channels = check_integer(n_channels, "n_channels", minimum=1)
        return cls(num=(tuple(num),) * n_channels, den=(tuple(den),) * n_channels)

    def is_symmetric(self) -> bool:
        """True if every channel has exactly the same coefficients."""
        return all(n == self.num[0] and d == self.den[0] for n, d in zip(self.num, self.den))

    @property
    def springs(self) -> tuple[float, ...]:
        """K_j = lim_{s->0} s Y_j(s) per channel: the spring to ground (units of Y times rad/s).

        A channel has a spring when den_j has the root s = 0 exactly (``den[j][-1] == 0.0``,
        the form the loop's spring parametrisation produces) and num_j does not: then
        K_j = num_j(0) / d0_j(0) with den_j = s d0_j. Otherwise K_j = 0. A double pole at
        s = 0 is not a spring (and not positive real): it raises.

        Raises
        ------
        InvalidInputError
            A channel with a pole of order > 1 at s = 0.
        """
        if "_springs" not in self.__dict__:
            object.__setattr__(self, "_springs", tuple(
                _spring_split(n, d, j)[0] for j, (n, d) in enumerate(zip(self.num, self.den))))
        return self.__dict__["_springs"]

    def remainder(self) -> "PassiveCompensator":
        """diag(Y0_j) with Y0_j = Y_j - K_j / s (:attr:`springs`): the network without its springs.

        Exact in the coefficients: with den = s d0 and K = num(0) / d0(0), num - K d0 has a
        zero constant term, so Y0 = ((num - K d0) / s) / d0, of order deg den - 1. Channels
        without a spring are returned unchanged. Computed once per compensator.
        """
        if "_remainder" not in self.__dict__:
            pairs = [_spring_split(n, d, j)[1:] for j, (n, d) in enumerate(zip(self.num, self.den))]
            object.__setattr__(self, "_remainder", PassiveCompensator(
                num=tuple(p[0] for p in pairs), den=tuple(p[1] for p in pairs)))
        return self.__dict__["_remainder"]

    def frequency_response(self, omega) -> np.ndarray:
        """Diagonal entries Y_j(j omega).

        Parameters
        ----------
        omega : array_like, shape (k,)
            Angular frequencies (rad/s).

        Returns
        -------
        ndarray, complex, shape (k, m)

        Raises
        ------
        InvalidInputError
            ``omega`` is not a non-empty finite 1-D array
            (:func:`synth.validation.check_frequencies`).
        """
        s = 1j * check_frequencies(omega)
        return np.stack([np.polyval(n, s) / np.polyval(d, s) for n, d in zip(self.num, self.den)], axis=1)

    def realization(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of the m x m diagonal model, each channel realised minimally.

        Block-diagonal A; channel j's states drive only output j. Plain numpy, for the
        synthesis loop's batched evaluations (:meth:`to_statespace` wraps it). Computed
        once per compensator (the coefficients are frozen); each call returns copies.
        """
        if "_realization" not in self.__dict__:
            object.__setattr__(self, "_realization", self._realize())
        return tuple(X.copy() for X in self.__dict__["_realization"])

    def _realize(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        channels = {}        # equal channels (a symmetric compensator) are realised once
        for pair in zip(self.num, self.den):
            if pair not in channels:
                channels[pair] = scalar_realization(*pair)
        blocks = [channels[pair] for pair in zip(self.num, self.den)]
        m = self.n_channels
        ns = [b[0].shape[0] for b in blocks]
        N = sum(ns)
        A = np.asarray(scipy.linalg.block_diag(*[b[0] for b in blocks]), dtype=float).reshape(N, N)
        B = np.zeros((N, m))
        C = np.zeros((m, N))
        D = np.zeros((m, m))
        start = 0
        for j, (_, Bj, Cj, Dj) in enumerate(blocks):
            B[start:start + ns[j], j] = Bj[:, 0]
            C[j, start:start + ns[j]] = Cj[0, :]
            D[j, j] = Dj[0, 0]
            start += ns[j]
        return A, B, C, D

    def to_statespace(self) -> control.StateSpace:
        """m x m diagonal state-space model (:meth:`realization` as a control.StateSpace)."""
        return control.ss(*self.realization())

    def to_json_dict(self) -> dict:
        """Plain-JSON form: {"num": [[...], ...], "den": [[...], ...]}."""
        return {"num": [list(n) for n in self.num], "den": [list(d) for d in self.den]}

    @classmethod
    def from_json_dict(cls, d: dict) -> "PassiveCompensator":
        """Inverse of ``to_json_dict``; validates like the constructor."""
        if not isinstance(d, dict) or set(d) != {"num", "den"}:
            found = sorted(d) if isinstance(d, dict) else type(d).__name__
            raise InvalidInputError(f"d: expected a dict with keys 'num' and 'den', found {found}")
        return cls(num=tuple(tuple(n) for n in d["num"]), den=tuple(tuple(x) for x in d["den"]))
