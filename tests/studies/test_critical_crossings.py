"""Every quartic-C critical speed comes from the exact crossing test (issue 20 item 4).

studies.designs.first_instability finds the first instability of the loop's state matrix,
a polynomial in U (models.plant_coefficients closed by synth.closed_loop_coefficients), by
the guardian map of synth.find_crossings. Here it is checked against a fine scan (0.02 m/s,
the first sign change of the spectral abscissa bisected) on every design of the quick main
job and the paper's baseline, against the open-loop sweeps of models, and on a constructed
instability window narrower than the 0.5 m/s step of the sweep it replaced.
"""

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.linalg import block_diag

from models import (PAPER_MOUNTING, BridgeSection, ControlledSection, CriticalSpeedNotFoundError,
                    Mounting, UnstableAtLowerSpeedError, divergence_speed, first_unstable_speed,
                    flutter_point, linearize, state_matrix_coefficients)
from studies.designs import (PAPER_DESIGN, SEARCH_LOWER, Conventions, base_section,
                             closed_loop_critical_speed, closed_loop_flutter_speed,
                             design_mounting, design_section, first_instability,
                             lag_compensator, loop_coefficients, open_loop_flutter, sweep_end)
from studies.records import CriticalPoint, DesignEntry
from studies.records.evaluation import critical_kind
from synth import PassiveCompensator, find_crossings
from synth import loop_eigenvalues

#: The scan's step [m/s] (issue 20: the re-check that found 61.8 m/s where a coarse scan
#: reported 64 m/s).
SCAN_STEP = 0.02
#: The scan's first sign change is bisected until its bracket is this wide, relative.
BISECTION_RTOL = 1e-13
#: The crossing test and the bisected scan locate the same zero of Re lambda(U). Both are
#: accurate to the rounding of the eigenvalues, about eps ||A(U)|| ~ 1e-13 1/s here, divided
#: by the crossing's rate d Re lambda / dU (>= 1e-3 1/s per m/s on these loops): ~1e-10 m/s,
#: i.e. ~1e-12 relative; 1e-9 leaves a margin of 1e3 and is still 1e7 times finer than the
#: scan's step.
AGREEMENT_RTOL = 1e-9


def _matrix(coefficients, speed):
    return sum(speed**k * A for k, A in enumerate(coefficients))


def _scan(coefficients, lower, upper, *, step=SCAN_STEP, oscillatory=False):
    """(speed, frequency) of the first unstable point of a scan of A(U) every ``step`` m/s
    from ``lower`` to ``upper``, bisected to BISECTION_RTOL; None if stable throughout,
    (lower, nan) if unstable at ``lower``."""
    def abscissa(speeds):
        values = np.linalg.eigvals(_matrix(coefficients, np.asarray(speeds)[:, None, None]))
        if oscillatory:
            values = np.where(values.imag != 0.0, values, -np.inf)
        return values.real.max(axis=-1)

    speeds = np.append(np.arange(lower, upper, step), upper)
    unstable = np.flatnonzero(abscissa(speeds) > 0.0)
    if not unstable.size:
        return None
    if unstable[0] == 0:
        return lower, math.nan
    a, b = speeds[unstable[0] - 1], speeds[unstable[0]]
    while b - a > BISECTION_RTOL * b:
        middle = 0.5 * (a + b)
        a, b = (a, middle) if abscissa([middle])[0] > 0.0 else (middle, b)
    values = np.linalg.eigvals(_matrix(coefficients, b))
    return b, abs(values[np.argmax(values.real)].imag)


def _assert_agrees(point, scanned):
    """A studies critical point (speed, frequency; None: none) against the scan's."""
    if scanned is None:
        assert point is None
        return
    speed, frequency = scanned
    assert point is not None
    assert point.speed == pytest.approx(speed, rel=AGREEMENT_RTOL)
    if math.isnan(frequency):
        assert math.isnan(point.frequency)
    else:
        # the frequency of the crossing eigenvalue: 0 exactly for a real one (LAPACK's real
        # solver), else |Im lambda| at points AGREEMENT_RTOL apart, where it moves by less
        # than its derivative times that (~1e-9 rad/s)
        assert point.frequency == pytest.approx(frequency, rel=1e-6, abs=1e-9)


@dataclass(frozen=True)
class Loop:
    """A loop of the main job and the quartic-C critical speeds its results report."""

    label: str
    comp: PassiveCompensator
    radius: float
    section: BridgeSection
    mounting: Mounting
    critical: CriticalPoint
    reverse: float | None | str = "not reported"


def _loops(result):
    """Every loop of a quick main job whose critical speed it reports: the paper's baseline,
    each bound's design of both design studies (with their variants, if any), each frontier
    row's design and its springs alone."""
    base = base_section(None)
    evaluated = [("baseline", result.baseline)]
    evaluated += [(f"baseline {v.key.label}", v) for v in result.baseline.variants]
    for study in (result.first_order, result.second_order):
        evaluated += [(f"order {study.order} r <= {e.pinion_radius_bound:g}", e)
                      for e in study.by_radius_bound]
        evaluated += [(f"order {study.order} {v.key.label}", v.outcome) for v in study.variants
                      if isinstance(v.outcome, DesignEntry)]
    for label, entry in evaluated:
        compensator = getattr(entry, "compensator", result.baseline.compensator)
        conventions = (entry.key.conventions if hasattr(entry, "key") else entry.conventions)
        radius = getattr(entry, "pinion_radius", result.baseline.pinion_radius)
        chord = getattr(entry, "flap_chord", result.baseline.flap_chord)
        evaluation = entry.evaluation
        section = design_section(base, chord, conventions)
        yield Loop(label, compensator, radius, section, design_mounting(conventions, section),
                   evaluation.critical, evaluation.reverse.critical_speed)
    frontier = result.frontier
    rows = [(frontier.conventions, "no springs", frontier.no_springs)]
    rows += [(frontier.conventions, f"share {row.share:g}", row) for row in frontier.by_share]
    if frontier.paper_coupling is not None:
        rows.append((frontier.paper_coupling.conventions, "paper coupling",
                     frontier.paper_coupling.no_springs))
    for conventions, label, row in rows:
        section = design_section(base, frontier.flap_chord, conventions)
        if row.compensator is not None:
            yield Loop(f"frontier {label}", row.compensator, frontier.pinion_radius, section,
                       design_mounting(conventions, section), row.critical)
        springs = PassiveCompensator(
            num=tuple((k,) for k in row.support_only_spring_stiffness),
            den=tuple((1.0, 0.0) for _ in row.support_only_spring_stiffness))
        yield Loop(f"frontier {label} springs alone", springs, frontier.pinion_radius, section,
                   design_mounting(conventions, section), row.support_only)


@pytest.fixture(scope="module")
def loops(main_job_quick_result):
    found = list(_loops(main_job_quick_result))
    # the baseline, two bounds of each design study, and frontier rows with their springs
    assert len(found) >= 9
    assert any(any(loop.comp.springs) for loop in found)
    return found


def test_every_reported_critical_speed_agrees_with_a_fine_scan(loops):
    """The critical speed the main job reports for each loop, forward and (where reported)
    reverse wind, is the first instability a 0.02 m/s scan of the same loop finds
    (bisected): none is missed between the scan's points, and none is invented."""
    for loop in loops:
        end = sweep_end(loop.section, loop.comp.springs, loop.radius, loop.mounting)
        assert loop.critical.searched_up_to == end, loop.label
        directions = [False] + ([True] if loop.reverse != "not reported" else [])
        for reverse in directions:
            coefficients = loop_coefficients(loop.section, loop.comp, loop.radius,
                                              loop.mounting, reverse_wind=reverse)
            scanned = _scan(coefficients, SEARCH_LOWER, end)
            point = closed_loop_critical_speed(loop.section, loop.comp, loop.radius,
                                               loop.mounting, reverse_wind=reverse)
            _assert_agrees(point, scanned)
            reported = loop.reverse if reverse else loop.critical.speed
            assert reported == (None if point is None else point.speed), loop.label
            if not reverse:
                assert loop.critical.kind == critical_kind(point), loop.label


def test_the_crossing_is_a_crossing_of_the_plant_of_linearize(loops):
    """Just below the reported crossing the loop of models.linearize closed by synth (not
    the polynomial) is stable, just above it unstable: 1e-6 relative is far beyond the
    crossing's accuracy (AGREEMENT_RTOL) and far below the scan's step."""
    for loop in loops:
        if loop.critical.kind not in ("flutter", "divergence"):
            continue
        speed = loop.critical.speed

        def abscissa(u):
            plant = linearize(ControlledSection(loop.section, pinion_radius=loop.radius,
                                                mounting=loop.mounting), u)
            return loop_eigenvalues(plant, loop.comp).real.max()
        assert abscissa(speed * (1 - 1e-6)) < 0.0 < abscissa(speed * (1 + 1e-6)), loop.label


def test_flutter_speeds_agree_with_a_scan_of_the_complex_poles(loops):
    """closed_loop_flutter_speed (the first oscillatory instability, a divergence passed
    over; reported for designs with springs) against the scan of the complex poles alone."""
    for loop in (loop for loop in loops if any(loop.comp.springs)):
        end = sweep_end(loop.section, loop.comp.springs, loop.radius, loop.mounting)
        scanned = _scan(loop_coefficients(loop.section, loop.comp, loop.radius, loop.mounting),
                        SEARCH_LOWER, end, oscillatory=True)
        speed = closed_loop_flutter_speed(loop.section, loop.comp, loop.radius, loop.mounting)
        if scanned is None:
            assert speed is None, loop.label
        else:
            assert speed == pytest.approx(scanned[0], rel=AGREEMENT_RTOL), loop.label


@pytest.mark.parametrize("section", [BridgeSection(), BridgeSection().without_flaps()],
                         ids=["free flaps", "bare deck"])
def test_open_loop_flutter_and_divergence_agree_with_models(section):
    """The open-loop flutter speed equals models.flutter_point's tracked sweep (bisected to
    1e-9 relative, models.analysis.SPEED_RTOL), and the first divergence crossing of det A(U)
    is models.divergence_speed (an eigenproblem of the static stiffness: the same zero, to
    the rounding of either, ~1e-12 relative)."""
    point = open_loop_flutter(section, upper=139.0)
    swept = flutter_point(section, upper=139.0)
    assert point.speed == pytest.approx(swept.speed, rel=1e-8)
    assert point.frequency == pytest.approx(swept.frequency, rel=1e-6)
    crossings = find_crossings(list(state_matrix_coefficients(section)), (1.0, 139.0))
    divergence = [c for c in crossings.crossings if c.kind == "divergence"]
    assert divergence[0].parameter == pytest.approx(divergence_speed(ControlledSection(section)),
                                                    rel=1e-10)


def _window_mode(start: float, end: float, frequency: float = 1.0, scale: float = 1e-3):
    """The coefficients of a 2 x 2 mode lambda = sigma(U) +- j omega with
    sigma(U) = -scale (U - start)(U - end): unstable only for start < U < end."""
    rotation = np.array([[0.0, frequency], [-frequency, 0.0]])
    return (-scale * start * end * np.eye(2) + rotation, scale * (start + end) * np.eye(2),
            -scale * np.eye(2))


def test_a_narrow_instability_window_that_a_half_metre_sweep_misses_is_found():
    """The paper's lag design on its deck (divergence at 69.01 m/s) with one more mode that
    flutters only between 50.1 and 50.3 m/s: the old sweep (0.5 m/s steps from 4 m/s,
    models.first_unstable_speed) steps over the window and reports divergence; the crossing
    test finds the window's start."""
    section = design_section(BridgeSection(), PAPER_DESIGN["flap_chord"],
                             Conventions(inertia="paper", mounting="paper"))
    loop = loop_coefficients(section, lag_compensator(), PAPER_DESIGN["pinion_radius"],
                             PAPER_MOUNTING)
    window = _window_mode(50.1, 50.3)
    coefficients = [block_diag(A, W) for A, W in zip(loop, window)]
    end = sweep_end(section, (0.0, 0.0), PAPER_DESIGN["pinion_radius"], PAPER_MOUNTING)

    def spectrum(u):
        return np.linalg.eigvals(_matrix(coefficients, u))
    swept = first_unstable_speed(spectrum, lower=SEARCH_LOWER, upper=end, step=0.5)
    assert swept.frequency == 0.0 and swept.speed > 69.0          # the window was missed
    point = first_instability(coefficients, upper=end)
    # the window's edges are the simple roots 50.1 and 50.3 of sigma (rate 2e-4 1/s per
    # m/s): located to eps ||A|| / rate ~ 1e-10 m/s
    assert point.speed == pytest.approx(50.1, rel=1e-9)
    assert point.frequency == pytest.approx(1.0, rel=1e-9)
    _assert_agrees(point, _scan(coefficients, SEARCH_LOWER, end))   # and the fine scan sees it
    # both edges of the window are crossings, in and out (a stable window follows)
    crossings = {(round(c.parameter, 6), c.direction)
                 for c in find_crossings(coefficients, (SEARCH_LOWER, end)).crossings}
    assert {(50.1, 1), (50.3, -1)} <= crossings


def test_oscillatory_search_passes_over_a_divergence():
    """With ``oscillatory`` a divergence does not count; a window of flutter after it does."""
    divergence = (np.array([[-1.0]]), np.array([[0.02]]), np.array([[0.0]]))   # 0 at 50 m/s
    window = _window_mode(60.0, 60.2)
    coefficients = [block_diag(D, W) for D, W in zip(divergence, window)]
    assert first_instability(coefficients, upper=100.0).frequency == 0.0
    point = first_instability(coefficients, upper=100.0, oscillatory=True)
    assert point.speed == pytest.approx(60.0, rel=1e-9)


def test_stable_throughout_and_unstable_at_the_start():
    stable = _window_mode(200.0, 201.0)
    assert first_instability(stable, upper=100.0) is None
    unstable = _window_mode(1.0, 10.0)
    point = first_instability(unstable, upper=100.0)
    assert point.speed == SEARCH_LOWER and math.isnan(point.frequency)


def test_open_loop_flutter_unstable_at_the_start_raises():
    window = BridgeSection()
    with pytest.raises(UnstableAtLowerSpeedError, match="already unstable at the lower speed"):
        open_loop_flutter(window, upper=139.0, lower=60.0)
    # below it, and where nothing flutters, the search says so
    assert open_loop_flutter(window, upper=50.0) is None
    assert issubclass(UnstableAtLowerSpeedError, CriticalSpeedNotFoundError)
