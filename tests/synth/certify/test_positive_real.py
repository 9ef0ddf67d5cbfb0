"""Tests of synth/certify/positive_real.py against closed-form positive-realness conditions.

Closed forms (exact, so any disagreement outside the dead band is a bug):
- k (s + z)/(s + p), k != 0, is PR iff k, z, p >= 0 (all of one sign).
- (a2 s^2 + a1 s + a0)/(d2 s^2 + d1 s + d0) with positive coefficients is PR iff
  a1 d1 >= (sqrt(a0 d2) - sqrt(a2 d0))^2 (Re Y(jw) has numerator
  a2 d2 x^2 + (a1 d1 - a0 d2 - a2 d0) x + a0 d0, x = w^2, nonnegative on x >= 0).

Dead band: the library decides tight cases by PR_RTOL, a bound on cos(phase Y)
at the critical frequency (module docstring of synth.certify.positive_real), so cases
whose closed-form cos(phase) margin is within DEAD_BAND = 10 PR_RTOL of 0 are
not compared (they are counted, and must stay a minority of the near-boundary
draws).
"""

import logging
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import synth.certify.positive_real as pr
from synth.compensator import PR_RTOL, PassiveCompensator
from synth.exceptions import InvalidInputError
from synth.certify.norms import HINF_RTOL
from synth.certify.positive_real import (FEAS_TOL, Certificate, certify_compensator,
                                         certify_positive_real)

DEAD_BAND = 10 * PR_RTOL
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])

log_magnitude = st.floats(-3.0, 3.0).map(lambda e: 10.0**e)
sign = st.sampled_from([1.0, -1.0])


# ----------------------------------------------------------------------------- closed forms
def bilinear_truth(k, z, p):
    """(is PR, closed-form min cos(phase Y(jw)) up to sign): for z, p > 0 the
    phase of (jw + z)/(jw + p) peaks at w = sqrt(z p) with cos = 2 sqrt(z p)/(z + p)."""
    if z == p:  # Y = k: the closed form assumes no cancellation
        return k > 0, 1.0
    is_pr = k > 0 and z >= 0 and p >= 0
    if z > 0 and p > 0:
        margin = 2 * np.sqrt(z * p) / (z + p)
    elif z < 0 and p < 0:
        # Re Y > 0 on the axis; only the right-half-plane pole makes Y non-PR,
        # and a nearby zero almost cancels it: the distance to PR is |z - p|/|p|.
        margin = abs(z - p) / max(abs(z), abs(p))
    else:
        margin = 1.0  # Y(0) = k z/p and Y(inf) = k differ in sign: cos(phase) = -1 there
    return is_pr, margin


def biquad_truth(a2, a1, a0, d2, d1, d0):
    """(is PR, closed-form cos(phase) at the minimiser x* of the Re Y numerator)."""
    is_pr = a1 * d1 >= (np.sqrt(a0 * d2) - np.sqrt(a2 * d0)) ** 2
    x = max(0.0, (a0 * d2 + a2 * d0 - a1 * d1) / (2 * a2 * d2))
    N = a2 * d2 * x**2 + (a1 * d1 - a0 * d2 - a2 * d0) * x + a0 * d0
    w = np.sqrt(x)
    num = abs(np.polyval([a2, a1, a0], 1j * w))
    den = abs(np.polyval([d2, d1, d0], 1j * w))
    with np.errstate(invalid="ignore", divide="ignore"):  # Y(j w*) = 0: on the boundary
        margin = abs(N / (num * den))
    return is_pr, margin if np.isfinite(margin) else 0.0


class Tally:
    """Counts compared and dead-band cases across hypothesis examples."""

    def __init__(self):
        self.compared = 0
        self.dead = 0


def check(num, den, truth, margin, tally, lmi):
    # Exactly on the boundary and PR (e.g. a0 d2 = a2 d0 and a1 = 0: Y(j w) = 0 at
    # one frequency) is compared too: touching must pass.
    if margin < DEAD_BAND and not (truth and margin == 0.0):
        tally.dead += 1
        return
    tally.compared += 1
    cert = certify_positive_real(num, den, lmi=lmi)
    assert cert.passed == truth, (num, den, cert)
    if not truth:
        assert "rad/s" in cert.reason or "pole" in cert.reason or "inf" in cert.reason or "unstable" in cert.reason


# ----------------------------------------------------------------------------- strategies
@st.composite
def bilinear(draw):
    k = draw(sign) * draw(log_magnitude)
    p = draw(sign) * draw(log_magnitude)
    if draw(st.booleans()):  # near the boundary z = 0: z = +-1e-3 |p|
        z = draw(sign) * 1e-3 * abs(p)
    else:
        z = draw(sign) * draw(log_magnitude)
    return k, z, p


@st.composite
def biquad(draw):
    a2, a0, d2, d1, d0 = (draw(log_magnitude) for _ in range(5))
    boundary = (np.sqrt(a0 * d2) - np.sqrt(a2 * d0)) ** 2 / d1
    if draw(st.integers(0, 3)) > 0:  # 3 in 4 draws sit on the boundary, perturbed by +-1e-3
        a1 = boundary * (1 + draw(sign) * 1e-3)
    else:
        a1 = draw(log_magnitude)
    return a2, a1, a0, d2, d1, d0


# ----------------------------------------------------------------------------- property tests
BILINEAR_TALLY, BIQUAD_TALLY = Tally(), Tally()


@settings(max_examples=400, **SETTINGS)
@given(bilinear())
def test_bilinear_scattering_path_matches_closed_form(case):
    k, z, p = case
    truth, margin = bilinear_truth(k, z, p)
    check((k, k * z), (1.0, p), truth, margin, BILINEAR_TALLY, lmi=False)


@settings(max_examples=600, **SETTINGS)
@given(biquad())
def test_biquad_scattering_path_matches_closed_form(case):
    a2, a1, a0, d2, d1, d0 = case
    truth, margin = biquad_truth(*case)
    check((a2, a1, a0), (d2, d1, d0), truth, margin, BIQUAD_TALLY, lmi=False)


@settings(max_examples=100, **SETTINGS)
@given(bilinear())
def test_bilinear_with_lmi_matches_closed_form(case):
    k, z, p = case
    truth, margin = bilinear_truth(k, z, p)
    check((k, k * z), (1.0, p), truth, margin, Tally(), lmi=True)


@settings(max_examples=150, **SETTINGS)
@given(biquad())
def test_biquad_with_lmi_matches_closed_form(case):
    truth, margin = biquad_truth(*case)
    check(case[:3], case[3:], truth, margin, Tally(), lmi=True)


@pytest.mark.slow
@settings(max_examples=1000, **SETTINGS)
@given(st.one_of(bilinear().map(lambda c: ("bilinear", c)), biquad().map(lambda c: ("biquad", c))))
def test_full_lmi_run_matches_closed_form(tagged):
    kind, case = tagged
    if kind == "bilinear":
        k, z, p = case
        check((k, k * z), (1.0, p), *bilinear_truth(k, z, p), Tally(), lmi=True)
    else:
        check(case[:3], case[3:], *biquad_truth(*case), Tally(), lmi=True)


def test_dead_band_is_a_minority():
    """The property tests above compare verdicts outside the dead band only: on draws made
    here like theirs (numpy, seeded, so the test stands alone of the file order), the dead
    band must stay a minority. Measured: 212 of 600 biquadratic draws (3 in 4 of which sit
    within 1e-3 of the PR boundary) and none of 400 bilinear ones; a dead band grown tenfold
    takes 342 of 600, and fails."""
    rng = np.random.default_rng(0)
    magnitude = lambda size=None: 10.0 ** rng.uniform(-3.0, 3.0, size)  # noqa: E731
    signed = lambda: rng.choice([-1.0, 1.0])  # noqa: E731
    biquad_dead = 0
    for _ in range(600):
        a2, a0, d2, d1, d0 = magnitude(5)
        boundary = (np.sqrt(a0 * d2) - np.sqrt(a2 * d0)) ** 2 / d1
        a1 = boundary * (1 + signed() * 1e-3) if rng.integers(0, 4) > 0 else magnitude()
        truth, margin = biquad_truth(a2, a1, a0, d2, d1, d0)
        biquad_dead += margin < DEAD_BAND and not (truth and margin == 0.0)
    bilinear_dead = 0
    for _ in range(400):
        k, p = signed() * magnitude(), signed() * magnitude()
        z = signed() * (1e-3 * abs(p) if rng.integers(0, 2) else magnitude())
        truth, margin = bilinear_truth(k, z, p)
        bilinear_dead += margin < DEAD_BAND
    assert biquad_dead < 0.5 * 600
    assert bilinear_dead < 0.05 * 400


# ----------------------------------------------------------------------------- certificates
def _kyp_eigs(cert):
    A, B, C, D = cert.realization
    P = cert.P
    M = np.block([[A.T @ P + P @ A, P @ B - C.T], [B.T @ P - C, -2 * D]])
    return np.linalg.eigvalsh(-(M + M.T) / 2), np.linalg.eigvalsh(P)


@pytest.mark.parametrize("num, den", [
    ((1.0, 2.0), (1.0, 1.0)),                 # lead-lag, strictly PR
    ((2.0, 1.0, 2.0, 1.0), (1.0, 1.0, 1.0, 1.0)),
    ((0.0, 1.0), (1.0, 1.0)),                 # strictly proper 1/(s+1)
    ((5.0e6, 2.0e9), (1.0, 3.0e2)),           # SI-sized damper with a lag
])
def test_certificate_checked_without_the_solver(num, den):
    cert = certify_positive_real(num, den)
    assert cert.passed and cert.reason == "" and cert.solver_status == "optimal"
    assert cert.method == "kyp+scattering"
    kyp, peig = _kyp_eigs(cert)
    # the same symmetric eigenvalue problems as the library's (eigvalsh of matrices of
    # O(1) norm after its scaling): equal to a few eps ||M|| (Weyl), far below 1e-12
    assert_allclose(kyp.min(), cert.kyp_margin, rtol=1e-12, atol=1e-14)
    assert_allclose(peig.min(), cert.p_margin, rtol=1e-12)
    assert peig.min() > 0 and kyp.min() > -FEAS_TOL  # FEAS_TOL: Clarabel's residual, absorbed
    # the realisation is that of c Y(w0 s)
    A, B, C, D = cert.realization
    x = np.logspace(-2, 2, 25)
    Yn = np.array([(C @ np.linalg.solve(1j * xi * np.eye(A.shape[0]) - A, B) + D)[0, 0] for xi in x])
    ref = cert.gain_scale * np.polyval(num, 1j * x * cert.frequency_scale) / np.polyval(den, 1j * x * cert.frequency_scale)
    # a balanced minimal realisation against Horner: both a few u times the conditioning of
    # these first- and third-order Y on 1e-2..1e2 (at most ~1e3), so 1e-9 is 4500 times that
    assert_allclose(Yn, ref, rtol=1e-9)
    # scattering norm <= 1 recomputed on a grid (a lower bound of the exact one, which the
    # library computes by hinf_norm to HINF_RTOL)
    Sg = np.abs((1 - Yn) / (1 + Yn))
    assert Sg.max() <= cert.scattering_norm * (1 + HINF_RTOL) and cert.scattering_norm <= 1 + PR_RTOL


@pytest.mark.parametrize("num, den", [
    ((1.0, 0.0), (1.0, 1.0)),            # s/(s+1): Re Y touches 0 at w = 0
    ((1.0, 1.0), (1.0, 0.0)),            # (s+1)/s: damper + spring, lossless pole at 0
    ((0.0, 1.0, 0.0), (1.0, 0.0, 1.0)),  # s/(s^2+1): lossless pair at +-j
    ((1.0, 0.0, 1.0), (1.0, 1.0, 1.0)),  # (s^2+1)/(s^2+s+1): Re Y = 0 at w = 1
    ((0.0,), (1.0, 2.0)),                # Y = 0
])
def test_boundary_pr_functions_pass(num, den):
    cert = certify_positive_real(num, den)
    assert cert.passed, cert.reason
    assert abs(cert.scattering_norm - 1.0) <= PR_RTOL


@pytest.mark.parametrize("num, den, where", [
    ((1.0, -1.0), (1.0, 1.0), "at w = 0 rad/s"),              # Re Y(0) = -1
    ((0.0, 1.0), (1.0, 1.0, 1.0), "= -0.333333 < 0 at w = 1.41421 rad/s"),  # min at w = sqrt 2, -1/3 exact
    ((1.0, 3.0), (1.0, -1.0), "pole at s = 1 in the open right half-plane"),
    ((-1.0,), (1.0, 0.0), "unstable"),                        # -1/s: negative residue
    ((1.0,), (1.0, 0.0, 0.0), "rad/s"),                       # 1/s^2: double pole
    ((1.0, 0.0, 1.0), (1.0, 0.0, 4.0), "rad/s"),              # non-interlacing lossless
    ((-2.0,), (1.0,), "Re Y\\(j inf\\)"),
])
def test_known_non_pr_rejected_with_reason(num, den, where):
    cert = certify_positive_real(num, den)
    assert not cert.passed
    assert re.search(where, cert.reason), cert.reason


@pytest.mark.parametrize("num, den", [
    ((1.0, 2.0), (1.0, 1.0)),
    ((1.0, -2e-3), (1.0, 1.0)),
    ((1.0, 0.1, 1.0), (1.0, 0.2, 1.0)),
    ((0.0, 1.0), (1.0, 1.0, 1.0)),
])
@pytest.mark.parametrize("c, w0", [(1e-6, 1.0), (1e6, 1e-3), (3.0, 1e4)])
def test_rescaling_keeps_the_verdict(num, den, c, w0):
    base = certify_positive_real(num, den)
    n = len(den) - 1
    # c Y(s / w0): coefficient of s^j divided by w0^j
    num_s = c * np.asarray(num, float) / w0 ** np.arange(len(num) - 1, -1, -1)
    den_s = np.asarray(den, float) / w0 ** np.arange(n, -1, -1)
    scaled = certify_positive_real(num_s, den_s)
    assert scaled.passed == base.passed
    if np.isfinite(base.scattering_norm):
        # one normalised function either way (the certificate rescales to w0 and the median
        # gain), two norm evaluations: the design's agreement (synth.certify.design.NORM_RTOL)
        assert_allclose(scaled.scattering_norm, base.scattering_norm, rtol=1e-6)


def test_tightness_flips_the_verdict():
    # (s^2 + a1 s + 1)/(s^2 + s + 4): boundary a1 = (sqrt(4) - sqrt(1))^2 / 1 = 1; 1e-3
    # either side moves cos(phase) at the critical frequency by ~1e-3, a thousand PR_RTOL
    assert certify_positive_real((1.0, 1.0 + 1e-3, 1.0), (1.0, 1.0, 4.0)).passed
    assert not certify_positive_real((1.0, 1.0 - 1e-3, 1.0), (1.0, 1.0, 4.0)).passed


def test_optimal_inaccurate_is_recorded_and_scattering_decides(monkeypatch, caplog):
    """An inaccurate LMI status is a diagnostic (the certificate's solver_status and a DEBUG
    log line), not a console warning; the scattering test decides the verdict."""
    real = pr._solve_kyp

    def inaccurate(A, B, C, D):
        _, P, t = real(A, B, C, D)
        return "optimal_inaccurate", P, t

    monkeypatch.setattr(pr, "_solve_kyp", inaccurate)
    caplog.set_level(logging.DEBUG, logger="synth.certify.positive_real")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cert = certify_positive_real((1.0, 2.0), (1.0, 1.0))
    assert cert.passed and cert.solver_status == "optimal_inaccurate"
    assert cert.method == "scattering"  # the LMI's answer did not count
    assert "optimal_inaccurate" in caplog.text


@pytest.mark.parametrize("num, den", [((1.0, 2.0), (1.0, 1.0)),      # PR: both tests pass
                                      ((1.0, -2.0), (1.0, 1.0))])    # not PR: both fail
def test_method_names_the_tests_that_decided(num, den):
    """Certificate.method: "kyp+scattering" where the LMI ran to a verdict, "scattering"
    where it was skipped; the record keeps it through JSON."""
    both, alone = certify_positive_real(num, den), certify_positive_real(num, den, lmi=False)
    assert (both.method, alone.method) == ("kyp+scattering", "scattering")
    assert both.passed == alone.passed
    assert alone.solver_status == "skipped" and alone.P is None
    for cert in (both, alone):
        assert Certificate.from_json_dict(cert.to_json_dict()).method == cert.method


def test_lmi_and_scattering_disagreement_fails(monkeypatch):
    # A KYP "solution" that is wrong (P = -I) must not be trusted: the numpy re-check
    # rejects it and the verdict is False with the disagreement named.
    monkeypatch.setattr(pr, "_solve_kyp", lambda A, B, C, D: ("optimal", -np.eye(A.shape[0]), 1.0))
    cert = certify_positive_real((1.0, 2.0), (1.0, 1.0))
    assert not cert.passed
    assert "disagree" in cert.reason


def test_certify_compensator_and_json():
    comp = PassiveCompensator(num=((1.0, 2.0), (1.0, -1.0), (1.0, 2.0)), den=((1.0, 1.0),) * 3)
    certs = certify_compensator(comp)
    assert [c.passed for c in certs] == [True, False, True]
    again = Certificate.from_json_dict(certs[1].to_json_dict())
    assert again.passed == certs[1].passed and again.reason == certs[1].reason
    assert again.scattering_norm == certs[1].scattering_norm
    for X, Y in zip(again.realization, certs[1].realization):  # JSON keeps doubles exactly
        assert_allclose(X, Y, rtol=0)
    assert_allclose(again.P, certs[1].P, rtol=0)
    with pytest.raises(InvalidInputError, match="comp: expected a PassiveCompensator"):
        certify_compensator(((1.0,), (1.0,)))


@pytest.mark.parametrize("num, den, match", [
    ((), (1.0,), "Y num: expected a non-empty"),
    ((1.0,), (), "Y den: expected a non-empty"),
    ((np.nan,), (1.0, 1.0), "Y num: expected finite"),
    ((1.0,), (1.0, np.inf), "Y den: expected finite"),
    ((1.0, 0.0, 0.0), (1.0, 1.0), "proper .* deg num = 2 > deg den = 1"),
    ((1.0,), (0.0, 1.0), "Y den: expected a nonzero leading coefficient"),
    ((1.0,), (0.0,), "Y den: expected a nonzero leading coefficient"),
])
def test_malformed_input_raises(num, den, match):
    with pytest.raises(InvalidInputError, match=match):
        certify_positive_real(num, den)


def test_bad_tolerance_raises():
    with pytest.raises(InvalidInputError, match="pr_rtol: expected a finite number >= 0, found -1"):
        certify_positive_real((1.0,), (1.0, 1.0), pr_rtol=-1.0)
    with pytest.raises(InvalidInputError, match="feas_tol: expected a finite number >= 0, found nan"):
        certify_positive_real((1.0,), (1.0, 1.0), feas_tol=float("nan"))


def _sum_of_fractions(terms):
    """num, den of sum_i n_i(s)/d_i(s) (coefficient lists, descending powers)."""
    num, den = np.array([0.0]), np.array([1.0])
    for n_i, d_i in terms:
        num = np.polyadd(np.polymul(num, d_i), np.polymul(n_i, den))
        den = np.polymul(den, d_i)
    return num, den


def check_sums_of_pr_terms(seed: int) -> None:
    """A sum of PR functions is PR (Re adds up, no right-half-plane poles appear): random
    sums drawn with ``seed`` are certified."""
    rng = np.random.default_rng(seed)
    order = 1 + seed % 4
    # strictly PR lead-lag terms k (s + z)/(s + p), k, z, p > 0, spread over decades
    k, z, p = (10.0 ** rng.uniform(-1, 1, order) for _ in range(3))
    num, den = _sum_of_fractions([([ki, ki * zi], [1.0, pi]) for ki, zi, pi in zip(k, z, p)])
    cert = certify_positive_real(num, den)
    assert cert.passed, cert.reason
    assert cert.solver_status in ("optimal", "optimal_inaccurate")
    # a lossless Foster part (spring k0/s and resonators a s/(s^2 + w^2)) plus a damper c
    terms = [([1.0 + seed], [1.0, 0.0]), ([0.5], [1.0])]
    terms += [([a, 0.0], [1.0, 0.0, w**2]) for a, w in zip(10.0 ** rng.uniform(-1, 1, 2), [0.5, 3.0])]
    num, den = _sum_of_fractions(terms)
    cert = certify_positive_real(num, den)
    assert cert.passed, cert.reason


@pytest.mark.parametrize("seed", range(6))
def test_sums_of_pr_terms_are_certified(seed):
    check_sums_of_pr_terms(seed)


def test_certificate_json_is_plain_json():
    import json
    for num, den in [((1.0, 2.0), (1.0, 1.0)), ((-2.0,), (1.0,)), ((1.0, -1.0), (1.0, 1.0))]:
        cert = certify_positive_real(num, den)
        back = Certificate.from_json_dict(json.loads(json.dumps(cert.to_json_dict())))
        assert back.passed == cert.passed and back.reason == cert.reason
        assert back.scattering_norm == cert.scattering_norm or (np.isinf(back.scattering_norm)
                                                                and np.isinf(cert.scattering_norm))
    with pytest.raises(InvalidInputError, match="d: expected a dict with keys"):
        Certificate.from_json_dict({"passed": True})


def test_wide_dynamic_range_pr_function_is_certified():
    # Poles at -2.7e5 and -2.3e-4 rad/s, |Y| from 0.08 to 1.2e3: Clarabel fails on the
    # first normalisation and the retry with another gain must still certify it.
    num = (2.0960609947183584, 0.01372511622034675, 0.009041138965231725)
    den = (0.0017187609338373835, 459.9631196325954, 0.10644470574420427)
    truth, margin = biquad_truth(*num, *den)
    assert truth and margin > 0.5
    cert = certify_positive_real(num, den)
    assert cert.passed, cert.reason
