"""certify_positive_real on admittances with a spring to ground, Y(s) = K/s + Y0(s).

Closed forms (derived here; the numbers below check them, not the library):

- Y = K/s + Y0 with Y0 proper and analytic in Re s >= 0 is PR iff K >= 0 and Y0 is PR.
  On the axis K/(j w) is imaginary, so Re Y(j w) = Re Y0(j w) for w != 0; the only pole
  of Y on the closed right half-plane is s = 0, with residue K, and a PR function's
  axis poles are simple with a positive residue (Anderson and Vongpanitlerd 1973,
  sec. 2.7). K = 0 is a removable pole (num(0) = 0 too).
- order 0, Y0 = c: PR iff c >= 0.
- order 1, Y0 = (a s + b)/(s + p), p > 0 (the lag a/(s + p) is a = 0):
  Re Y0(j w) = (a w^2 + b p)/(w^2 + p^2), >= 0 for all w iff a >= 0 and b >= 0
  (w -> inf gives a, w = 0 gives b/p).
- order 2, Y0 = (a2 s^2 + a1 s + a0)/(s^2 + b1 s + b0), b1, b0 > 0, a2, a0 >= 0:
  Re Y0(j w) |den|^2 = a2 x^2 + (a1 b1 - a0 - a2 b0) x + a0 b0, x = w^2. A quadratic with
  positive ends is >= 0 on x >= 0 iff its middle coefficient is >= -2 sqrt(a2 a0 b0)
  (vertex at x < 0, or discriminant <= 0), i.e. a1 b1 >= (sqrt(a2 b0) - sqrt(a0))^2.
  ``test_biquad_closed_form_against_a_dense_grid`` checks this numerically first.
- Not PR whatever else: a double pole at s = 0 (K2/s^2, either sign of K2: K2 > 0 makes
  Re Y -> -inf as w -> 0, K2 < 0 keeps Re Y > 0 near 0 but 1 + cY then has a positive
  real zero), and a right-half-plane pole r/(s - p), p > 0 (with r < 0, Re Y >= 0 on the
  axis and only the pole itself violates PR).

Dead bands (cases not compared, counted in ``test_skipped_cases_are_few``):

- cos(phase) band: where the verdict rests on Re Y < 0 somewhere (Y0 not PR), the
  library's scale-free tolerance reads cos(phase Y(j w)) >= -PR_RTOL as touching (module
  docstring of synth.certify.positive_real); with a spring, |Y| is large where Re Y0 dips and the
  closed-form min cos(phase) can be tiny. Cases with min cos(phase) > -DEAD_BAND are
  skipped; DEAD_BAND = 10 PR_RTOL = 1e-5, because a band of 1e-6 would sit exactly on the
  library's decision threshold PR_RTOL.
- relative closed-form margin: biquadratic cases with |a1 b1 - q|/(a1 b1 + q) < 1e-6
  (q = (sqrt(a2 b0) - sqrt(a0))^2) are within rounding of the boundary and skipped.
- near cancellations: synth.compensator cancels pole-zero pairs closer than CANCEL_RTOL =
  1e-7 (relative to max(|r|, sqrt(|r| typical)), see its comment) as numerically
  indistinguishable; a tiny negative K, or a tiny residue of a right-half-plane pole,
  puts a zero that close to the pole. Cases with such a pair within NEAR_CANCEL = 10
  CANCEL_RTOL are skipped.

Both paths run on every compared draw: the scattering test alone (lmi=False) and the full
certificate (PR-lemma LMI with Clarabel, numpy re-check, scattering test); an LMI solve
takes ~20 ms, so no subset is needed.
"""

import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

import synth.certify.positive_real as pr
from synth.compensator import CANCEL_RTOL, PR_RTOL
from synth.certify.positive_real import FEAS_TOL, certify_positive_real

DEAD_BAND = 10 * PR_RTOL
REL_MARGIN = 1e-6
NEAR_CANCEL = 10 * CANCEL_RTOL
N_CASES = 720
SEED = 20240611

KINDS = ("spring+c", "spring+lag", "spring+first-order", "spring+biquad", "spring only", "no spring",
         "negative K", "negative c", "negative first-order residue", "biquad below boundary",
         "negative biquad end", "double pole at 0", "pole at 0 + RHP pole")
PR_KINDS = KINDS[:6]
RE_Y_KINDS = ("negative c", "negative first-order residue", "biquad below boundary",
              "negative biquad end")


# ----------------------------------------------------------------------------- closed forms
def re_biquad(a2, a1, a0, b1, b0, w):
    """Re (a2 s^2 + a1 s + a0)/(s^2 + b1 s + b0) at s = j w (closed form above)."""
    x = w * w
    return (a2 * x * x + (a1 * b1 - a0 - a2 * b0) * x + a0 * b0) / ((b0 - x) ** 2 + b1 * b1 * x)


def biquad_is_pr(a2, a1, a0, b1, b0):
    q = (np.sqrt(a2 * b0) - np.sqrt(a0)) ** 2
    return bool(a2 >= 0 and a0 >= 0 and a1 * b1 >= q), abs(a1 * b1 - q) / (abs(a1 * b1) + q)


class Case:
    """Y = sum of terms n_i/d_i, its closed-form verdict and Re Y(j w)."""

    def __init__(self, kind, terms, truth, re_y, rel_margin=np.inf):
        self.kind, self.terms, self.truth, self.re_y, self.rel_margin = kind, terms, truth, re_y, rel_margin
        num, den = np.array([0.0]), np.array([1.0])
        for n_i, d_i in terms:
            num = np.polyadd(np.polymul(num, d_i), np.polymul(n_i, den))
            den = np.polymul(den, d_i)
        self.num, self.den = tuple(float(v) for v in num), tuple(float(v) for v in den)

    def y(self, w):
        return sum(np.polyval(n, 1j * w) / np.polyval(d, 1j * w) for n, d in self.terms)

    def min_cos_phase(self):
        """Closed-form Re Y over |Y| (terms summed, not num/den) on 1e-9 .. 1e9 rad/s."""
        w = np.logspace(-9, 9, 36001)
        return float(np.min(self.re_y(w) / np.abs(self.y(w))))

    def cancel_margin(self):
        """Smallest pole-zero distance of num/den, as synth.compensator measures it; the
        exact common root s = 0 of the K = 0 cases is the intended cancellation."""
        rn, rd = np.roots(np.trim_zeros(self.num, "f")), np.roots(self.den)
        if not rn.size:
            return np.inf
        mags = np.abs(np.concatenate([rn, rd]))
        typical = np.exp(np.mean(np.log(mags[mags > 0]))) if np.any(mags > 0) else 1.0
        rel = []
        for r in rd:
            if r == 0 and np.any(rn == 0):
                continue
            z = rn[np.argmin(np.abs(rn - r))]
            size = max(abs(r), abs(z))
            rel.append(abs(z - r) / max(size, np.sqrt(size * typical)))
        return float(min(rel)) if rel else np.inf


def draw_case(rng, kind):
    def mag():  # gains and frequencies over six decades, 1e-3 .. 1e3
        return 10.0 ** rng.uniform(-3.0, 3.0)

    K = mag()
    spring = ([K], [1.0, 0.0])

    def first_order(a, b, p):
        return ([a, b], [1.0, p]), lambda w: (a * w * w + b * p) / (w * w + p * p)

    def biquad(below=False):
        wp, zeta = mag(), 10.0 ** rng.uniform(-1.0, 1.0)
        b1, b0 = 2 * zeta * wp, wp * wp
        a2, a0 = mag(), mag() * b0  # high- and low-frequency gains
        q = (np.sqrt(a2 * b0) - np.sqrt(a0)) ** 2
        if below:
            a1 = q * (1 - 10.0 ** rng.uniform(-3.0, -0.3)) / b1
        elif rng.random() < 0.7:
            a1 = q * (1 + 10.0 ** rng.uniform(-3.0, 1.0)) / b1
        else:
            a1 = mag() * a2 * wp
        return a2, a1, a0, b1, b0

    def pr_y0():
        """A PR Y0 of order 0, 1 or 2 with its Re Y0(j w)."""
        order = rng.integers(0, 3)
        if order == 0:
            c = mag()
            return ([c], [1.0]), lambda w: c + 0 * w
        if order == 1:
            p = mag()
            return first_order(mag(), mag() * p, p)
        a2, a1, a0, b1, b0 = biquad()
        a1 = max(a1, 1.001 * (np.sqrt(a2 * b0) - np.sqrt(a0)) ** 2 / b1)
        return ([a2, a1, a0], [1.0, b1, b0]), lambda w: re_biquad(a2, a1, a0, b1, b0, w)

    if kind == "spring+c":
        c = 0.0 if rng.random() < 0.2 else mag()  # c = 0: the pure spring, lossless
        return Case(kind, [spring, ([c], [1.0])], True, lambda w: c + 0 * w)
    if kind == "spring+lag":
        p = mag()
        term, re = first_order(0.0, mag() * p, p)
        return Case(kind, [spring, term], True, re)
    if kind == "spring+first-order":
        p = mag()
        a, b = (0.0 if rng.random() < 0.15 else mag()), mag() * p
        term, re = first_order(a, b, p)
        return Case(kind, [spring, term], True, re)
    if kind == "spring+biquad":
        a2, a1, a0, b1, b0 = biquad()
        truth, rel = biquad_is_pr(a2, a1, a0, b1, b0)
        return Case(kind, [spring, ([a2, a1, a0], [1.0, b1, b0])], truth,
                    lambda w: re_biquad(a2, a1, a0, b1, b0, w), rel)
    if kind == "spring only":  # K/s, lossless
        return Case(kind, [spring], True, lambda w: 0 * w)
    if kind == "no spring":  # K = 0 stored with den[-1] == 0: num(0) = 0 cancels it exactly
        term, re = pr_y0()
        return Case(kind, [(np.polymul(term[0], [1.0, 0.0]), np.polymul(term[1], [1.0, 0.0]))], True, re)
    if kind == "negative K":
        term, re = pr_y0()
        return Case(kind, [([-K], [1.0, 0.0]), term], False, re)
    if kind == "negative c":
        c = -mag()
        return Case(kind, [spring, ([c], [1.0])], False, lambda w: c + 0 * w)
    if kind == "negative first-order residue":
        p = mag()
        a, b = mag(), mag() * p
        if rng.random() < 0.5:
            a = -a  # Re Y0(j inf) = a < 0
        else:
            b = -b  # Re Y0(0) = b / p < 0
        term, re = first_order(a, b, p)
        return Case(kind, [spring, term], False, re)
    if kind == "biquad below boundary":
        a2, a1, a0, b1, b0 = biquad(below=True)
        truth, rel = biquad_is_pr(a2, a1, a0, b1, b0)
        return Case(kind, [spring, ([a2, a1, a0], [1.0, b1, b0])], truth,
                    lambda w: re_biquad(a2, a1, a0, b1, b0, w), rel)
    if kind == "negative biquad end":  # a2 < 0 (Re Y0(j inf) < 0) or a0 < 0 (Re Y0(0) < 0)
        a2, a1, a0, b1, b0 = biquad()
        if rng.random() < 0.5:
            a2 = -a2
        else:
            a0 = -a0
        return Case(kind, [spring, ([a2, a1, a0], [1.0, b1, b0])], False,
                    lambda w: re_biquad(a2, a1, a0, b1, b0, w))
    if kind == "double pole at 0":
        K2 = mag() * rng.choice([-1.0, 1.0])
        term, re = pr_y0()
        return Case(kind, [([K2], [1.0, 0.0, 0.0]), spring, term], False, lambda w: re(w) - K2 / (w * w))
    if kind == "pole at 0 + RHP pole":
        r, p = mag() * rng.choice([-1.0, 1.0]), mag()
        term, re = pr_y0()
        return Case(kind, [spring, ([r], [1.0, -p]), term], False, lambda w: re(w) - r * p / (w * w + p * p))
    raise KeyError(kind)


def all_cases(seed: int = SEED, n_cases: int = N_CASES):
    """``n_cases`` draws, the kinds in turn, from one Generator seeded ``seed``; each with its
    skip reason ("" if compared)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_cases):
        case = draw_case(rng, KINDS[i % len(KINDS)])
        skip = ""
        if case.rel_margin < REL_MARGIN:
            skip = "relative margin"
        elif case.kind in RE_Y_KINDS or (case.kind == "spring+biquad" and not case.truth):
            if case.min_cos_phase() > -DEAD_BAND:
                skip = "cos(phase) band"
        if not skip and case.cancel_margin() < NEAR_CANCEL:
            skip = "near cancellation"
        out.append((i, case, skip))
    return out


CASES = all_cases()
COMPARED = [(i, c) for i, c, skip in CASES if not skip]


def _check_reason(case, cert):
    """The reason names the failing condition, and a named frequency really has Re Y < 0."""
    reason = cert.reason
    if case.kind == "negative K":
        assert re.search(r"pole at s = 0 with negative residue -", reason), reason
    elif case.kind == "double pole at 0":
        assert "double pole at s = 0" in reason, reason
    elif case.kind == "pole at 0 + RHP pole":
        assert "in the open right half-plane" in reason, reason
    else:
        assert "Re Y(j" in reason, reason
    m = re.search(r"Re Y\(j w\) = (\S+) < 0 at w = (\S+) rad/s", reason)
    if m and case.kind != "double pole at 0":  # 1/s^2 parts: Re Y -> -inf, any low w will do
        w = float(m.group(2))
        re_true = case.re_y(np.array([w]))[0] if np.isfinite(w) else case.re_y(np.array([1e12]))[0]
        assert re_true < 0, (reason, re_true)


# ----------------------------------------------------------------------------- the closed form itself
def test_biquad_closed_form_against_a_dense_grid():
    """a1 b1 >= (sqrt(a2 b0) - sqrt(a0))^2 against min Re Y0(j w) on a dense grid and the
    exact minimiser x* = (a0 + a2 b0 - a1 b1)/(2 a2) of the numerator quadratic, for draws
    at relative distance 1e-3 .. 1 either side of the boundary."""
    rng = np.random.default_rng(1)
    w = np.logspace(-6, 6, 24001)
    for _ in range(300):
        a2, b1, b0 = 10.0 ** rng.uniform(-3, 3, 3)
        a0 = 10.0 ** rng.uniform(-3, 3) * b0
        q = (np.sqrt(a2 * b0) - np.sqrt(a0)) ** 2
        a1 = q * (1 + rng.choice([-1, 1]) * 10.0 ** rng.uniform(-3, 0)) / b1
        truth, _ = biquad_is_pr(a2, a1, a0, b1, b0)
        x_star = max(0.0, (a0 + a2 * b0 - a1 * b1) / (2 * a2))
        grid_min = min(np.min(re_biquad(a2, a1, a0, b1, b0, w)), re_biquad(a2, a1, a0, b1, b0, np.sqrt(x_star)))
        y0 = np.polyval([a2, a1, a0], 1j * w) / np.polyval([1.0, b1, b0], 1j * w)
        # closed form against Horner: rtol covers a condition number of Horner at j w up to
        # ~4e6 (u cond), atol the points where Re Y0 crosses zero (there it is |Y0|-relative)
        assert_allclose(re_biquad(a2, a1, a0, b1, b0, w), y0.real, rtol=1e-9, atol=1e-12 * np.max(np.abs(y0)))
        assert (grid_min >= 0) == truth, (a2, a1, a0, b1, b0)


# ----------------------------------------------------------------------------- verdicts
def test_skipped_cases_are_few():
    """Every kind is compared many times, and the dead bands (module docstring) take at most
    1 in 8 draws. Measured with SEED: 29 of 720 skipped (18 in the cos(phase) band, 11 near
    cancellations, none by the relative margin); 691 compared, 328 PR and 363 not."""
    skipped = [skip for _, _, skip in CASES if skip]
    assert len(skipped) <= N_CASES // 8, {s: skipped.count(s) for s in set(skipped)}
    counts = {k: sum(c.kind == k for _, c in COMPARED) for k in KINDS}
    assert min(counts.values()) >= 30, counts
    assert sum(not c.truth for _, c in COMPARED) >= 250
    assert sum(c.truth for _, c in COMPARED) >= 250


def check_scattering_path(compared):
    """lmi=False (how the synthesis loop screens candidates) on every compared draw."""
    wrong = []
    for i, case in compared:
        assert case.den[-1] == 0.0
        cert = certify_positive_real(case.num, case.den, lmi=False)
        if cert.passed != case.truth:
            wrong.append((i, case.kind, case.num, case.den, cert.reason, cert.scattering_norm))
            continue
        assert cert.solver_status == "skipped" and cert.P is None
        if case.truth:
            assert cert.scattering_norm <= 1 + PR_RTOL and cert.reason == ""
        else:
            _check_reason(case, cert)
    assert not wrong, wrong


def test_scattering_path_matches_closed_form():
    check_scattering_path(COMPARED)


def check_full_certificates(compared):
    """The full certificate on every compared draw (test_full_certificate_matches_closed_form);
    the draws in the LMI's own dead band, by index."""
    lmi_band = []
    for i, case in compared:
        cert = certify_positive_real(case.num, case.den)
        assert cert.passed == case.truth, (i, case.kind, case.num, case.den, cert)
        if "disagree" in cert.reason:
            assert not case.truth and -FEAS_TOL <= cert.lmi_margin < 0, (i, case.kind, cert)
            lmi_band.append(i)
            continue
        if not case.truth:
            _check_reason(case, cert)
            continue
        A, B, C, D = cert.realization
        if A.shape[0] == 0:  # the K = 0 draws with Y0 = c
            continue
        assert cert.solver_status in ("optimal", "optimal_inaccurate"), cert.solver_status
        P = cert.P
        M = np.block([[A.T @ P + P @ A, P @ B - C.T], [B.T @ P - C, -2 * D]])
        size = np.linalg.norm(P, 2) * (np.linalg.norm(A, 2) + np.linalg.norm(B, 2)) + np.linalg.norm(C, 2) + abs(D[0, 0])
        assert np.min(np.linalg.eigvalsh(-(M + M.T) / 2)) >= -FEAS_TOL * size  # the library's bound
        assert np.min(np.linalg.eigvalsh(P)) > 0
        if case.kind != "no spring":  # the spring's pole survived the minimal realisation:
            # eigvals returns an exact 0 within a few eps ||A||, and the draws' other poles
            # (magnitudes >= 1e-3, ||A|| <= ~1e3 after scaling) lie >= 1e-6 ||A|| away
            assert np.min(np.abs(np.linalg.eigvals(A))) <= 1e-9 * np.linalg.norm(A, 2)
    return lmi_band


def test_full_certificate_matches_closed_form():
    """lmi=True on every compared draw: the verdict matches; the KYP re-check and the
    scattering test agree except for non-PR draws inside the LMI's own dead band
    (-FEAS_TOL <= t* < 0: the margin-maximising LMI is infeasible by less than its
    tolerance, so its numpy re-check may accept P; the certificate then fails with
    "disagree", which is the right verdict). Measured with SEED: 1 such draw of 686
    (Re Y0(0) < 0 under a dominant spring, cos(phase) -2.6e-5, t* = -4e-8). For PR draws
    the KYP matrix is checked again here, from the certificate's own realisation."""
    lmi_band = check_full_certificates(COMPARED)
    assert len(lmi_band) <= 5, lmi_band


def test_min_real_part_is_the_finite_part():
    """Y(j 0) is infinite: min_real_part is Re Y over w > 0 (where K/(j w) adds nothing),
    for K/s + c exactly c, and no RuntimeWarning reaches the caller (warnings as errors)."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        for K, c in [(1.0, 2.0), (1e3, 1e-3), (1e-3, 1e3), (5.0, 0.0)]:
            cert = certify_positive_real((c, K), (1.0, 0.0))
            assert cert.passed
            # exactly c; Re K/(j w) is 0 but computed to a few u |K/w|, |Y| ~ max(K, c) on
            # the normalised grid: atol 4500 u of that scale, rtol the rounding of c itself
            assert_allclose(cert.min_real_part, c, rtol=1e-9, atol=1e-12 * max(K, c))
        for i, case in COMPARED[:200]:
            cert = certify_positive_real(case.num, case.den, lmi=False)
            if case.truth:
                scale = np.max(np.abs(case.y(np.logspace(-4, 4, 81))))
                # Re Y >= 0 exactly for PR draws; computed, it errs by u |Y| times Horner's
                # condition number, below 1e-9 |Y| for condition numbers up to ~4e6
                assert cert.min_real_part >= -1e-9 * scale, (case.kind, cert.min_real_part)


# ----------------------------------------------------------------------------- the KYP form at s = 0
@pytest.mark.parametrize("K", [1e-3, 1.0, 1e3])
def test_pure_spring_kyp_matrix_is_the_stiffness(K):
    """Y = K/s: A = 0, B = 1, C = K (up to the realisation's scaling B C = K), and the
    lemma's off-diagonal block P B = C^T gives P = C/B > 0 (KYP margin 0: lossless)."""
    cert = certify_positive_real((0.0, K), (1.0, 0.0))
    assert cert.passed and cert.solver_status == "optimal", cert.reason
    A, B, C, D = cert.realization
    assert A.shape == (1, 1) and A[0, 0] == 0.0 and D[0, 0] == 0.0
    # a product of two scaled numbers against one of three: a few u, below 1e-12
    assert_allclose(B[0, 0] * C[0, 0], cert.gain_scale * K / cert.frequency_scale, rtol=1e-12)
    # P from Clarabel: its equality block P B = C^T and the zero margin hold to the solver's
    # tolerance, absorbed by FEAS_TOL = 1e-7 (synth.certify.positive_real), relative to P here
    assert_allclose(cert.P[0, 0], C[0, 0] / B[0, 0], rtol=FEAS_TOL)
    assert abs(cert.kyp_margin) <= FEAS_TOL * cert.P[0, 0]
    # lossless: ||S|| = 1 exactly, computed by hinf_norm to HINF_RTOL < PR_RTOL
    assert_allclose(cert.scattering_norm, 1.0, atol=PR_RTOL)


def test_grid_covers_poles_far_from_w0():
    """1e-7/s + (s^2 + s - 1)/(s^2 + 1e5 s + 1): poles at 1e-5 and 1e5 rad/s, w0 ~ 1, so the
    dip Re Y0(j w) ~ -1 for w < 1e-5 lies below w0 1e-4: the grid is widened (GRID_ROOT_MARGIN)
    and min_real_part is the closed-form Re Y0(0) = a0/b0 = -1. (A larger spring would put
    a zero of Y within CANCEL_RTOL of the pole at -1e-5.)"""
    case = Case("negative biquad end", [([1e-7], [1.0, 0.0]), ([1.0, 1.0, -1.0], [1.0, 1e5, 1.0])], False,
                lambda w: re_biquad(1.0, 1.0, -1.0, 1e5, 1.0, w))
    assert case.cancel_margin() > 1e-6
    cert = certify_positive_real(case.num, case.den, lmi=False)
    assert not cert.passed
    # Re Y0 -> a0/b0 = -1 as w -> 0 with a relative deficit ~ (w / 1e-5)^2 (the pole), and
    # the grid reaches GRID_ROOT_MARGIN = 2 decades below it: (1e-2)^2 = 1e-4 < 1e-3
    assert_allclose(cert.min_real_part, -1.0, rtol=1e-3)
    _check_reason(case, cert)


@pytest.mark.parametrize("num, den, where", [
    ((1.0, 2.0, -3.0), (1.0, 1.0, 0.0), r"pole at s = 0 with negative residue -3 .*unstable"),
    ((0.0, 1.0, 1.0), (1.0, 0.0, 0.0), r"double pole at s = 0"),        # (s + 1)/s^2
    ((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), r"double pole at s = 0"),       # -1/s^2: Re Y > 0 on the axis
    ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0, 0.0), r"3-fold pole at s = 0"),
    ((1.0, -1.0, 1.0), (1.0, 1.0, 0.0), r"Re Y\(j w\) = -\S+ < 0 at w = \S+ rad/s"),  # 1/s + (s-2)/(s+1)
    ((1.0, 1.0), (1.0, 0.0, -1.0), r"pole at s = 1 in the open right half-plane"),
])
def test_spring_failures_are_named(num, den, where):
    for lmi in (False, True):
        cert = certify_positive_real(num, den, lmi=lmi)
        assert not cert.passed
        assert re.search(where, cert.reason), cert.reason


def test_exact_critical_gain_is_used_only_beyond_pr_rtol():
    """K/s + Y0 with Re Y0(0) < 0 where |Y| is over GAIN_RANGE times its median: at the
    clipped critical gains alone the scattering norm is within 1 + PR_RTOL (the function
    was certified PR), the exact critical gain gives ||S|| - 1 = |cos(phase)| = 3.2e-5.
    Found by a search over 20000 draws (seed 5); the Y0 pole-zero pairs are 1.1e-6
    apart, relatively, so not cancelled."""
    case = Case("negative biquad end", [([30.79380581306411], [1.0, 0.0]),
                                        ([0.00579647441645456, 0.000901886738751615, -1.2454360701769197e-06],
                                         [1.0, 0.00035107756096478324, 1.363541957326177e-06])],
                False, None)
    g = pr._grid_facts(*pr.normalize_coefficients(case.num, case.den))
    assert g.exact_critical_gain is not None and g.cos_critical < -10 * PR_RTOL
    clipped = [pr._scattering_norm(*pr.scalar_realization(c * g.num_w, g.den_w))[0] for c in g.gains]
    assert max(clipped) <= 1 + PR_RTOL
    cert = certify_positive_real(case.num, case.den, lmi=False)
    assert not cert.passed
    # ||S|| - 1 = |cos| to first order (next term ~|cos| = 3.2e-5 relative), the norm to
    # HINF_RTOL (1.2e-8 / 3.2e-5 = 4e-4 relative): together below 1e-3
    assert_allclose(cert.scattering_norm - 1, -g.cos_critical, rtol=1e-3)
