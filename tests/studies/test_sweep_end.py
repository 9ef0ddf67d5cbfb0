"""Critical-speed sweeps end where the deck says, and "none found" says up to where (issue 18
item 7): no fixed 120 m/s (studies.designs) or 150 m/s (studies.open_loop)."""

import dataclasses
import json
from types import SimpleNamespace

import numpy as np
import pytest

from models import (PAPER_MOUNTING, BridgeSection, ControlledSection, Mounting, closed_loop_poles,
                    divergence_speed, linearize)
from studies import open_loop
from studies.designs import (SWEEP_DIVERGENCE_FACTOR, Conventions, closed_loop_critical_speed,
                             design_mounting, design_section, evaluate, network_admittance,
                             sweep_end)
from studies.records import CriticalPoint, Evaluation
from synth.compensator import PassiveCompensator

GROUND = Mounting("ground")


def stiff_base() -> BridgeSection:
    """The paper's deck with three times its heave and pitch frequencies: its free flaps
    diverge near 207 m/s and a damper on each rack flutters near 154 m/s."""
    base = BridgeSection()
    deck = base.deck
    return dataclasses.replace(base, deck=dataclasses.replace(
        deck, heave_frequency=3 * deck.heave_frequency,
        pitch_frequency=3 * deck.pitch_frequency))


RADIUS = 0.4868


def damper() -> PassiveCompensator:
    """Y = 1e4 N s/m on both racks: a plain damper."""
    return PassiveCompensator.symmetric((1e4,), (1.0,), 2)


@pytest.fixture(scope="module")
def stiff_section():
    return design_section(stiff_base(), 1.5579, Conventions())


def test_a_loop_that_goes_unstable_above_120_m_s_has_a_critical_speed(stiff_section):
    """With the sweep's old fixed end this read null, i.e. "stable"."""
    comp = damper()
    point = closed_loop_critical_speed(stiff_section, comp, RADIUS, PAPER_MOUNTING)
    assert point is not None and point.speed > 120.0
    # a crossing on the closed-loop poles themselves (models.closed_loop_poles, another
    # construction of the loop than synth's): stable just below, unstable just above; 1e-6
    # relative is far beyond the bisection's 1e-9 and far below the 0.5 m/s sweep step
    network = network_admittance(comp)

    def abscissa(u):
        return closed_loop_poles(ControlledSection(stiff_section, pinion_radius=RADIUS,
                                                   mounting=PAPER_MOUNTING), network, u).real.max()
    assert abscissa(point.speed * (1 - 1e-6)) < 0.0 < abscissa(point.speed * (1 + 1e-6))


def test_the_sweep_ends_past_the_loop_s_static_divergence(stiff_section):
    free = divergence_speed(ControlledSection(stiff_section))
    assert sweep_end(stiff_section, None, RADIUS, PAPER_MOUNTING) == \
        SWEEP_DIVERGENCE_FACTOR * free
    assert sweep_end(stiff_section, (0.0, 0.0), RADIUS, PAPER_MOUNTING) == pytest.approx(
        SWEEP_DIVERGENCE_FACTOR * free, rel=1e-12)   # zero springs: the same static stiffness
    # springs to ground on the mounting "ground" support the deck: the end moves with them
    grounded = design_section(stiff_base(), 1.5579, Conventions("physical", "ground"))
    assert sweep_end(grounded, (2e3, 2e3), RADIUS, GROUND) == SWEEP_DIVERGENCE_FACTOR * \
        divergence_speed(ControlledSection(grounded, pinion_radius=RADIUS, mounting=GROUND),
                         rack_stiffness=2e3)


def test_an_evaluation_says_where_its_sweeps_ended(stiff_section):
    comp = damper()
    evaluation = evaluate(stiff_section, comp, RADIUS, PAPER_MOUNTING, exact=False,
                          speeds=(4.0, 60.0))
    critical = evaluation.critical
    assert critical.searched_up_to == sweep_end(stiff_section, comp.springs, RADIUS, PAPER_MOUNTING)
    assert critical.kind == "flutter" and critical.speed is not None
    assert critical.speed <= critical.searched_up_to
    back = Evaluation.model_validate_json(json.dumps(json.loads(evaluation.model_dump_json())))
    assert back.critical == critical


def test_the_open_loop_records_no_flutter_up_to_its_sweep_s_end():
    """A sweep that ends before the flutter (here at 40 m/s) gives null flutter fields and
    the end, instead of failing or reading as stable."""
    cfg = dataclasses.replace(open_loop.quick_config(), search_upper=40.0)
    speeds = open_loop.critical_speeds(BridgeSection().without_flaps(), cfg)
    assert speeds.flutter_speed is None and speeds.flutter_speed_exact is None
    assert speeds.flutter_searched_up_to == 40.0
    bare = ControlledSection(BridgeSection().without_flaps())
    assert speeds.divergence_speed == divergence_speed(bare)


def test_the_open_loop_search_ends_past_the_deck_s_divergence_by_default():
    section = stiff_base().without_flaps()
    speeds = open_loop.critical_speeds(section, open_loop.quick_config())
    assert speeds.flutter_speed is not None and speeds.flutter_speed > 150.0
    assert speeds.flutter_searched_up_to == 2.0 * divergence_speed(ControlledSection(section))


def test_a_design_on_a_mass_uses_the_deck_file_s_anchor_and_others_ignore_it(tmp_path):
    """Where a network is mounted is a convention of each design (studies.designs.
    design_mounting): "paper" and "ground" are the inertial ground whatever the deck file
    says; "anchor" and "proof" hang the deck file's [anchor] (else models.default_anchor)
    from the ground or from the deck."""
    from models import AnchorParameters, default_anchor
    deck = tmp_path / "anchored.toml"
    deck.write_text("[anchor]\nmass = 1000.0\nfrequency = 0.5\ndamping_ratio = 0.05\n")
    anchor = AnchorParameters(mass=1000.0, frequency=0.5, damping_ratio=0.05)
    section = design_section(BridgeSection(), 1.5, Conventions("physical", "anchor"))
    assert design_mounting(Conventions(), section, str(deck)) == PAPER_MOUNTING
    assert design_mounting(Conventions("physical", "ground"), section, str(deck)) == GROUND
    assert design_mounting(Conventions("physical", "hinge"), section, str(deck)) == \
        Mounting("hinge")
    for far_side in ("anchor", "proof"):
        conventions = Conventions("physical", far_side)
        assert design_mounting(conventions, section, str(deck)) == Mounting(far_side,
                                                                            anchor=anchor)
        assert design_mounting(conventions, section) == Mounting(
            far_side, anchor=default_anchor(section))
    # the paper's torque-only mounting works on that deck
    plant = linearize(ControlledSection(design_section(BridgeSection(), 1.5, Conventions()),
                                         pinion_radius=RADIUS,
                                         mounting=design_mounting(Conventions(), section,
                                                                   str(deck))), 30.0)
    assert np.all(np.isfinite(plant.A))


def test_the_report_says_up_to_where_a_sweep_found_no_critical_speed():
    from studies.reproduce_report import _critical
    evaluation = SimpleNamespace(critical=CriticalPoint.of(None, 120.77),
                                 reverse=SimpleNamespace(critical_speed=69.01))
    assert _critical(evaluation) == "none up to 120.8"
    assert _critical(evaluation, reverse=True) == "69.01"
