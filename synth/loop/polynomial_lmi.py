"""Univariate polynomials on the imaginary axis and their nonnegativity as LMIs.

Two jobs, both used by the convex step of the loop (:mod:`synth.loop.step`):

* split a real polynomial c(s) evaluated on the imaginary axis, c(j w), into its
  real and imaginary parts, each a real polynomial in w whose coefficients are a
  *linear* map of the coefficients of c;
* impose that a real symmetric matrix polynomial F(w) (entries affine in the
  decision variables) is positive semidefinite for *every* real w, as an exact
  LMI via a Gram (sum-of-squares) matrix: as cvxpy constraints
  (:func:`psd_on_real_line`), or as the linear maps of a conic program that holds the
  Gram matrix in a PSD cone (:func:`gram_coefficient_maps`, the form the loop solves).

Conventions: all polynomials here are in **ascending** powers (index k is the
coefficient of s**k or w**k). The public compensator API uses descending
powers; the conversion happens in the caller.
"""

from __future__ import annotations

from collections.abc import Sequence

import cvxpy as cp
import numpy as np


def imaginary_axis_maps(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Linear maps from the coefficients of c(s) to those of Re c(jw) and Im c(jw).

    Parameters
    ----------
    degree : int
        Degree bound n of c (coefficient vectors have length n + 1).

    Returns
    -------
    re_map, im_map : ndarray, shape (n + 1, n + 1)
        Diagonal matrices with ``Re c(jw) = sum_k (re_map @ c)_k w**k`` and the same
        for ``Im``: ``(j w)**k = j**k w**k``, so the real part keeps the even powers
        with sign (-1)**(k/2) and the imaginary part the odd ones with (-1)**((k-1)/2).
    """
    jk = (1j) ** np.arange(degree + 1)
    return np.diag(jk.real.round()), np.diag(jk.imag.round())


def product_matrix(a: np.ndarray, degree: int) -> np.ndarray:
    """Matrix T with ``T @ b == np.convolve(a, b)`` for every b of length degree + 1.

    Multiplication by a fixed polynomial is linear in the other factor; the loop
    needs it to linearise |c(jw)|**2 about the previous iterate.
    """
    a = np.asarray(a, dtype=float)
    T = np.zeros((a.size + degree, degree + 1))
    for k in range(degree + 1):
        T[k:k + a.size, k] = a
    return T


def _antidiagonal_sum_matrix(rows: int, cols: int) -> np.ndarray:
    """H with ``(H @ vec_C(B))_p = sum_{k + l = p} B[k, l]`` for a rows x cols block B."""
    H = np.zeros((rows + cols - 1, rows * cols))
    for k in range(rows):
        for l in range(cols):
            H[k + l, k * cols + l] = 1.0
    return H


def psd_on_real_line(
    coefficients: Sequence[Sequence[cp.Expression | np.ndarray | float]],
    row_degrees: Sequence[int],
) -> tuple[list[cp.Constraint], cp.Variable]:
    """Constraints that make a symmetric matrix polynomial PSD for every real w.

    Parameters
    ----------
    coefficients : k x k nested sequence
        ``coefficients[a][b]`` is the ascending coefficient vector, of length
        ``row_degrees[a] + row_degrees[b] + 1`` (a cvxpy expression or constant), of the
        entry F_ab(w). Only the upper triangle (a <= b) is read: F is symmetric.
    row_degrees : sequence of int
        Half-degrees r_a with deg F_ab <= r_a + r_b.

    Returns
    -------
    constraints : list of cvxpy constraints
    gram : cvxpy Variable, shape (sum(r_a + 1), sum(r_a + 1))
        The Gram matrix Q (PSD).

    Notes
    -----
    With V(w) = blockdiag(v_{r_1}(w), ..., v_{r_k}(w)), v_r(w) = [1, w, ..., w**r]^T,
    the condition is the existence of Q >= 0 with F(w) = V(w)^T Q V(w): for each entry
    (a, b) and power p, the anti-diagonal k + l = p of block (a, b) of Q sums to the
    coefficient of w**p in F_ab. Linear equalities plus one PSD cone: an exact LMI, no
    frequency sampling. Sufficiency is immediate (F = (Q^1/2 V)^T (Q^1/2 V)). Necessity
    holds for univariate matrix polynomials PSD on R (they factor as G^T G: the matrix
    Fejer-Riesz / Jakubovic theorem; Aylward, Itani & Parrilo, CDC 2007) when the row
    degrees match the factor; for the Schur-complement form used by the loop,
    [[f, e^T], [e, I]] with deg f <= 2 r, deg e <= r, it is elementary: F >= 0 on R iff
    f - |e|^2 >= 0 on R iff f - |e|^2 = v^T R v with R >= 0 (scalar SOS), and then
    Q = [[R + E^T E, E^T], [E, I]] >= 0 with e = E v.

    Row degrees matter for solver accuracy: a constant entry written with the full
    basis v_r forces a rank-one Gram block and leaves the LMI with no interior.
    """
    degrees = [int(r) for r in row_degrees]
    k = len(degrees)
    offsets = np.concatenate([[0], np.cumsum([r + 1 for r in degrees])])
    gram = cp.Variable((offsets[-1], offsets[-1]), PSD=True)
    constraints = []
    for a in range(k):
        for b in range(a, k):
            rows, cols = degrees[a] + 1, degrees[b] + 1
            block = gram[offsets[a]:offsets[a + 1], offsets[b]:offsets[b + 1]]
            H = _antidiagonal_sum_matrix(rows, cols)
            constraints.append(H @ cp.vec(block, order="C") == coefficients[a][b])
    return constraints, gram


def svec_index(i: int, j: int) -> int:
    """Position of Q[i, j] (either order) in svec(Q): upper triangle, column by column.

    The convention of Clarabel's PSDTriangleCone, whose vector holds Q[i, i] and
    sqrt(2) Q[i, j] for i < j, so that svec(A) . svec(B) = trace(A B).
    """
    i, j = min(i, j), max(i, j)
    return j * (j + 1) // 2 + i


def svec_rows(Q: np.ndarray) -> np.ndarray:
    """svec of real symmetric k x k matrices (leading axes kept): shape (..., k (k + 1) / 2)."""
    k = Q.shape[-1]
    rows = [Q[..., i, j] * (1.0 if i == j else np.sqrt(2.0)) for j in range(k) for i in range(j + 1)]
    return np.stack(rows, axis=-1)


def gram_coefficient_maps(row_degrees: Sequence[int]) -> dict[tuple[int, int], np.ndarray]:
    """The Gram condition of :func:`psd_on_real_line` as linear maps of u = svec(Q).

    F(w) = V(w)^T Q V(w) reads, for every entry a <= b, ``G[a, b] @ u == f_ab`` with f_ab
    the ascending coefficients of F_ab (length r_a + r_b + 1) and Q >= 0 the PSD cone of u
    (:func:`svec_index` convention). The same anti-diagonal sums as
    :func:`psd_on_real_line`, with Q[i, j] = u_ij / sqrt(2) off the diagonal.

    Returns
    -------
    dict (a, b) -> ndarray, shape (r_a + r_b + 1, k (k + 1) / 2), k = sum(r_a + 1)
    """
    degrees = [int(r) for r in row_degrees]
    offsets = np.concatenate([[0], np.cumsum([r + 1 for r in degrees])])
    k = int(offsets[-1])
    maps = {}
    for a in range(len(degrees)):
        for b in range(a, len(degrees)):
            G = np.zeros((degrees[a] + degrees[b] + 1, k * (k + 1) // 2))
            for i in range(degrees[a] + 1):
                for j in range(degrees[b] + 1):
                    row, col = offsets[a] + i, offsets[b] + j
                    G[i + j, svec_index(row, col)] += 1.0 if row == col else 1.0 / np.sqrt(2.0)
            maps[(a, b)] = G
    return maps
