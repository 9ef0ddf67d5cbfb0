"""studies.robustness.robust_design (issue 11 item 4): the robust design checked without the
loop that made it (an independent positive-real test, closed-loop eigenvalues of the model's
own interconnection, norms by python-control's interconnection and Hamiltonian level sets),
its training stream apart from the Monte Carlo's, its resumption from the store, its JSON
and its errors. The claim on fresh samples is the slow test at the end."""

import dataclasses
import json
import math

import control
import numpy as np
import pytest

from models import ControlledSection, closed_loop_poles
from studies import robustness
from studies.designs import (base_section, design_mounting, design_section, divergence_or_none,
                             network_admittance, plant_family)
from studies.exceptions import InvalidConfigError
from studies.exceptions import InvalidResultError
from studies.records import RobustDesign, read_result
from synth import synthesize
from synth.certify.norms import hinf_norm_hamiltonian
from synth.certify.positive_real import certify_compensator

#: A reduced robust design: few training samples, rounds and plants (as quick_config).
SMALL = dict(robust_training_samples=6, robust_rounds=2, robust_plants_per_round=2)


@pytest.fixture(scope="module")
def setup():
    cfg = robustness.Config(seed=4, **SMALL)
    section = design_section(base_section(None), cfg.flap_chord, cfg.conventions)
    plants = plant_family(section, cfg.speeds, cfg.pinion_radius,
                          design_mounting(cfg.conventions, section))
    headline = synthesize(plants, order=1)
    store = {}
    design = robustness.robust_design(cfg, plants, headline, store=store)
    return cfg, plants, headline, design, store


def _sensitivity_norm(plant, comp) -> float:
    """||(I + P K)^-1||_inf by python-control's feedback and Hamiltonian level sets (not
    synth's loop matrices, not slycot); inf for an unstable loop."""
    eye = control.ss([], [], [], np.eye(plant.noutputs))
    loop = control.feedback(eye, plant * comp.to_statespace(), sign=-1)
    if np.max(np.linalg.eigvals(np.asarray(loop.A)).real) >= 0.0:
        return math.inf
    return hinf_norm_hamiltonian(loop)[0]


def _training_sections(cfg):
    """Per training sample: its section and its U_i below its own divergence speed, rebuilt
    from training_parameters (not from training_plants)."""
    base = base_section(cfg.deck_file)
    for i in range(cfg.robust_training_samples):
        sampled = robustness._sampled_base(base, robustness.training_parameters(cfg.seed, i))
        section = design_section(sampled, cfg.flap_chord, cfg.conventions)
        diverge = divergence_or_none(
            section, approximation="quartic", rack_stiffness=None,
            pinion_radius=cfg.pinion_radius,
            mounting=design_mounting(cfg.conventions, section))
        yield i, section, [u for u in cfg.speeds if diverge is None or u < diverge]


def test_certified_by_an_independent_check(setup):
    """Re-certified from the JSON coefficients; for a first-order Y = (b1 s + b0)/(s + a0)
    Re Y(jw) = (a0 b0 + b1 w^2) / (a0^2 + w^2), nonnegative iff a0 > 0, b0, b1 >= 0; and
    Re Y(jw) >= 0 on a dense grid."""
    _, _, _, design, _ = setup
    comp = RobustDesign.model_validate_json(design.model_dump_json()).compensator
    assert design.certificate.passed and all(c.passed for c in certify_compensator(comp))
    assert comp.is_symmetric() and comp.order == 1
    (b1, b0), (one, a0) = comp.num[0], comp.den[0]
    assert one == 1.0 and a0 > 0 and b0 >= 0 and b1 >= 0
    omega = np.logspace(-4, 4, 4001)
    assert comp.frequency_response(omega).real.min() >= 0.0


def test_stabilises_every_training_plant_and_its_record_holds(setup):
    """Closed-loop eigenvalues (models.closed_loop_poles, the model's interconnection) at
    every U_i below every training sample's divergence speed and at the nominal U_i; the
    recorded worst training index and the added plants match a recomputation."""
    cfg, plants, headline, design, _ = setup
    network = network_admittance(design.compensator)
    worst, worst_headline, pairs = 0.0, 0.0, set()
    nominal = design_section(base_section(None), cfg.flap_chord, cfg.conventions)
    for u in cfg.speeds:
        poles = closed_loop_poles(ControlledSection(nominal, pinion_radius=cfg.pinion_radius,
                                                    mounting=design_mounting(cfg.conventions,
                                                                             nominal)), network, u)
        assert poles.real.max() < 0.0, u
    for i, section, below in _training_sections(cfg):
        for u in below:
            poles = closed_loop_poles(ControlledSection(section, pinion_radius=cfg.pinion_radius,
                                                         mounting=design_mounting(cfg.conventions,
                                                                                   section)),
                                       network, u)
            assert poles.real.max() < 0.0, (i, u)
            pairs.add((i, float(u)))
        for plant in plant_family(section, below, cfg.pinion_radius,
                                  design_mounting(cfg.conventions, section)):
            worst = max(worst, _sensitivity_norm(plant, design.compensator))
            worst_headline = max(worst_headline, _sensitivity_norm(plant, headline.compensator))
    # two norm methods on two realisations: the agreement the designs demand (NORM_RTOL)
    assert design.training_index == pytest.approx(worst, rel=1e-6)
    assert design.training_index_history[0] == pytest.approx(worst_headline, rel=1e-6)
    # the best round is kept: never worse on the training plants than the start (exact: the
    # least of the history, one method)
    assert design.training_index <= design.training_index_history[0]
    added = [(a.sample, a.wind_speed) for a in design.added_plants]
    assert set(added) <= pairs
    assert len(set(added)) == len(added)
    assert design.plants == len(cfg.speeds) + len(design.added_plants)
    assert design.training_samples == cfg.robust_training_samples and design.seed == cfg.seed


def test_nominal_index_and_cost(setup):
    """index: the exact nominal index by a second method; nominal_cost from it and the
    headline design's index."""
    _, plants, headline, design, _ = setup
    index = max(_sensitivity_norm(p, design.compensator) for p in plants)
    # two norm methods on two realisations: NORM_RTOL, as above
    assert design.index == pytest.approx(index, rel=1e-6)
    assert design.headline_index == headline.index
    # the same formula (JSON keeps doubles exactly)
    assert design.nominal_cost == pytest.approx(design.index / headline.index - 1, rel=1e-12)
    # the headline design is the nominal optimum its loop found, to its stopping rule
    # (relative progress gamma_rtol, 1e-4 or the quick 1e-3): another loop may end 1e-3 below
    assert design.nominal_cost >= -1e-3


def test_training_stream_is_apart_from_the_evaluation_samples():
    """The same index gives different parameters; no training sample is an evaluation sample
    of the same seed; both reproducible from the seed."""
    seed, n = 11, 300
    training = [robustness.training_parameters(seed, i) for i in range(n)]
    evaluation = [robustness.sample_parameters(seed, i) for i in range(n)]
    assert training == [robustness.training_parameters(seed, i) for i in range(n)]
    assert training != [robustness.training_parameters(seed + 1, i) for i in range(n)]
    keys = {json.dumps(p, sort_keys=True) for p in evaluation}
    assert not keys & {json.dumps(p, sort_keys=True) for p in training}
    # same distribution: every factor within its spread
    for p in training:
        for name, value in p["factors"].items():
            assert abs(value - 1) <= robustness.SPREAD[name]


def test_resume_reads_the_store_without_synthesis(setup, monkeypatch):
    """A store holding the design: robust_design returns it and calls synthesize not once;
    a changed knob is another key, designed again."""
    cfg, plants, headline, design, store = setup
    assert len(store) == 1 and next(iter(store)).startswith("robust-design:")
    calls = []

    def counting(*args, **kwargs):
        calls.append(len(args[0]))
        return synthesize(*args, **kwargs)

    monkeypatch.setattr(robustness, "synthesize", counting)
    again = robustness.robust_design(cfg, plants, headline, store=dict(store))
    assert calls == []
    assert again == design
    other = dataclasses.replace(cfg, robust_plants_per_round=1)
    fresh = {}
    robustness.robust_design(other, plants, headline, store=fresh)
    assert calls and max(calls) > len(plants)       # plants of training samples joined
    assert set(fresh).isdisjoint(store)


def test_json_round_trip_and_named_errors(setup, tmp_path):
    _, _, _, design, _ = setup
    data = json.loads(design.model_dump_json())
    assert {"index", "compensator", "pinion_radius", "flap_chord", "conventions",
            "certificate", "iterations", "converged", "training_samples", "plants",
            "headline_index", "added_plants"} <= set(data)
    back = RobustDesign.model_validate_json(json.dumps(data))
    assert back == design and json.loads(back.model_dump_json()) == data
    path = tmp_path / "robust_design.json"
    for key, value, match in [("plants", "20", r"plants: Input should be a valid integer"),
                              ("added_plants", [[1, 64.0]],
                               r"added_plants\.0: Input should be an object"),
                              ("converged", 1, r"converged: Input should be a valid boolean")]:
        path.write_text(json.dumps({**data, key: value}))
        with pytest.raises(InvalidResultError, match=match):
            read_result(RobustDesign, path)
    path.write_text(json.dumps({k: v for k, v in data.items() if k != "rounds"}))
    with pytest.raises(InvalidResultError, match=r"rounds: Field required"):
        read_result(RobustDesign, path)


@pytest.mark.parametrize("field, value", [
    ("robust_training_samples", 0), ("robust_rounds", -1), ("robust_plants_per_round", 1.5),
    ("robust_rounds", True), ("samples", -2), ("seed", -1)])
def test_bad_knobs_are_one_typed_line(field, value):
    cfg = dataclasses.replace(robustness.Config(), **{field: value})
    with pytest.raises(InvalidConfigError) as info:
        robustness.run(cfg)
    message = str(info.value)
    assert isinstance(info.value, ValueError) and "\n" not in message
    assert message.startswith(f"Config.{field}: expected an integer >= ") and repr(value) in message


@pytest.mark.slow
def test_robust_design_lowers_the_95_percent_index_on_fresh_samples():
    """The default robust design against the nominal headline design on 200 fresh
    evaluation samples (the Monte Carlo's, never trained on): a lower 95 % quantile of the
    index below divergence, at a nominal cost."""
    cfg = dataclasses.replace(robustness.Config(), samples=200)
    section = design_section(base_section(None), cfg.flap_chord, cfg.conventions)
    plants = plant_family(section, cfg.speeds, cfg.pinion_radius,
                          design_mounting(cfg.conventions, section))
    headline = synthesize(plants, order=1)
    design = robustness.robust_design(cfg, plants, headline)
    assert design.converged and design.nominal_cost > 0
    summary = robustness.monte_carlo(cfg, [
        ("headline order 1", headline.compensator, cfg.pinion_radius, cfg.flap_chord,
         cfg.conventions),
        ("robust", design.compensator, cfg.pinion_radius, cfg.flap_chord, cfg.conventions)])
    by_name = {d.name: d for d in summary.designs}
    robust, nominal = by_name["robust"], by_name["headline order 1"]
    assert robust.index_quantiles.q95 < nominal.index_quantiles.q95
