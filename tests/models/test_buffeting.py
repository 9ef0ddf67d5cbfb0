"""Tests of models/buffeting.py: exact and rational buffeting responses agree; power balance."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from models import BridgeSection, ControlledSection
from models.buffeting import (UnstableLoopError, buffeting_frequency_response,
                              buffeting_rms_exact, buffeting_rms_rational, buffeting_state_space)
from models.turbulence import TurbulenceParameters
from networks import static_network

DAMPER = 2.0e4  # N s/m per metre of span on each rack


def test_damper_power_is_c_times_mean_square_velocity():
    # Y = c: the mean power E[F v] = c E[v^2], in both constructions (independent formulas:
    # Re Y |v|^2 integrated, and the Lyapunov cross-covariance).
    section = BridgeSection()
    network = static_network((DAMPER, DAMPER))
    A, B, outputs, intensity = buffeting_state_space(ControlledSection(section), 30.0,
                                                     network=network)
    from scipy.linalg import solve_continuous_lyapunov
    X = solve_continuous_lyapunov(A, -intensity * B @ B.T)
    mean_square_velocity = np.einsum("ij,jk,ik->i", outputs["velocity"], X, outputs["velocity"])
    rational = buffeting_rms_rational(ControlledSection(section), 30.0, network=network)
    # one Lyapunov solution X (the same A, B); the force row is c times the velocity row, so
    # the quadratic forms differ by rounding: n eps |v||X||v| / (v X v) < 1e-14 (that ratio
    # is below 2 here)
    assert_allclose(rational.power, DAMPER * mean_square_velocity, rtol=1e-12)
    assert_allclose(np.array(rational.network_force) ** 2, DAMPER ** 2 * mean_square_velocity,
                    rtol=1e-12)
    exact = buffeting_rms_exact(ControlledSection(section), 30.0, network=network)
    # a model difference (exact C and gust admittance against the quartic's rational forms,
    # the trapezoid on the resolved grid against Lyapunov), not rounding: below 0.6% here
    assert_allclose(exact.values(), rational.values(), rtol=0.02)
    assert all(p > 0 for p in exact.power)


@pytest.mark.parametrize("wind_speed", [10.0, 45.0])
def test_exact_and_rational_rms_agree_on_the_open_loop_heave_and_pitch(wind_speed):
    section = BridgeSection()
    exact = buffeting_rms_exact(ControlledSection(section), wind_speed)
    rational = buffeting_rms_rational(ControlledSection(section), wind_speed)
    # model differences, as above: heave and pitch within 1.1%; the lightly damped flap modes
    # (k up to ~45, where the quartic departs most from C) within 6.8%, not rounding
    assert_allclose([rational.heave, rational.pitch], [exact.heave, exact.pitch], rtol=0.02)
    assert_allclose([rational.le_flap, rational.te_flap], [exact.le_flap, exact.te_flap],
                    rtol=0.15)


def test_rms_scales_with_intensity_and_static_response_is_the_steady_load():
    section = BridgeSection().without_flaps()
    a = buffeting_rms_exact(ControlledSection(section), 20.0, TurbulenceParameters(0.05, 20.0))
    b = buffeting_rms_exact(ControlledSection(section), 20.0, TurbulenceParameters(0.10, 20.0))
    # exact: 0.10 = 2 * 0.05 in binary, and scaling by powers of 2 commutes with rounding
    assert_allclose(b.values(), 2 * a.values(), rtol=0, atol=0)
    assert a.le_flap is None and a.stroke == ()
    # omega -> 0: q = Z(0)^-1 F(0), F(0) the steady lift 2 pi rho U b w and its moment
    response = buffeting_frequency_response(ControlledSection(section), 20.0, [1e-7])
    from models.plant import aeroelastic_model, dynamic_stiffness
    model = aeroelastic_model(ControlledSection(section))
    b_, rho = section.deck.half_chord, section.deck.air_density
    force = np.array([-2 * np.pi * rho * 20.0 * b_, -2 * np.pi * rho * 20.0 * b_ * -b_ / 2])
    static = np.linalg.solve(dynamic_stiffness(model, 20.0, 0.0, 1.0), force)
    # omega = 1e-7 is not 0: C(k) and the gust admittance differ from 1 by ~k ln k = 1.2e-6
    # at k = 7.5e-8 (1.4e-6 in q); rounding, eps cond(Z(0)), is far smaller
    assert_allclose(response["coordinates"][0], static, rtol=1e-5)


def test_unstable_speed_is_a_typed_error():
    with pytest.raises(UnstableLoopError, match="unstable"):
        buffeting_rms_rational(ControlledSection(BridgeSection()), 55.0)
