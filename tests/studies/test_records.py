"""studies/records: every study's record built through the new types round-trips exactly
through its JSON, that JSON validates against the record's schema.json with jsonschema (a
validator independent of pydantic), and a JSON that does not match is refused, naming the
field.

Exact equality after a round trip holds on any IEEE-754 machine: JSON carries each float
as Python's shortest repr, which reads back to the same double.
"""

import json
import math

import jsonschema
import pytest
from pydantic import ValidationError

from studies.exceptions import InvalidConfigError, InvalidResultError
from studies.records import (
    RESULT_TYPES, AddedPlant, BaselineResult, BaselineVariant, BracketRow, BuffetingDesign,
    BuffetingResult, BuffetingTolerance, Case, CertificateSummary, ComparisonRow,
    ContinuousIndex, Conventions, CostConfig, CostResult, CriticalPoint, CriticalSpeeds,
    Curves, DesignEntry, DesignNorms, DesignSpectra, DesignStudyResult, DesignVariant,
    Diagnostics, DivergenceRow, Evaluation, ExactTheodorsen, Feasibility, Fig7Elements,
    FrontierResult, FrontierRow, Geometry, GeometryTable, GuaranteedMargins,
    HeavePitch, HeavePitchInterval, LocalOptimum, Locus, MarginRow, MonteCarloDesign,
    MonteCarloSummary, NotRealised,
    OpenLoopResult, OrderRow, PaperCouplingFrontier, PaperFigures, PerChannel, Quantiles,
    QuarticSpringRow, Realised, Refinement, Reverse, RmsTable, RobustDesign, RobustnessResult,
    SimulatedDesign, Simulation, Spectra, SpeedNorm, SpeedRefinement, Spread, SpringRow,
    SpringSummary, SupportShares, TableRow, TopSpeedLimit, TopSpeedSearch, TopSpeedTrial,
    Turbulence, VariantFailure, VariantKey, WorstDiskMargin, read_result, schema_of,
    write_result, write_schema)
from studies.records.network import ELEMENT_UNITS, NetworkPart
from models import BridgeSection, FlutterPoint, InvalidParameterError, Mounting, default_anchor
from pydantic import TypeAdapter
from synth import PassiveCompensator, certify_compensator, realize_admittance
from synth.networks.elements import with_units
from synth.networks.realize import Element, Graph, Network

# The paper's lag design, eq. (12): Y = k (s + z0)/(s + p0) on both flaps.
LAG = PassiveCompensator.symmetric((20936.0141, 20936.0141 * 1.2639), (1.0, 0.2687), 2)
# Independent channels: a lag on the leading edge, a damper on the trailing edge.
MIXED = PassiveCompensator(num=((1.0e4, 1.3e4), (0.0, 5.0e3)), den=((1.0, 0.3), (1.0, 1.0)))
# A two-terminal bridge network (the graph form of synth.networks.elements), per metre of span.
BRIDGE = with_units(
    Graph(4, (0, 1), (((0, 2), Element("spring", 2.0)), ((0, 3), Element("damper", 1.0)),
                      ((2, 3), Network("parallel", (Element("damper", 3.0),
                                                    Element("inerter", 4.0)))),
                      ((2, 1), Element("damper", 5.0)), ((3, 1), Element("spring", 6.0)))),
    ELEMENT_UNITS)
SPEEDS = (4.0, 24.0, 69.0)
PAPER = Conventions()
PHYSICAL = Conventions(inertia="physical", mounting="ground")


def round_trip(record):
    """The record through its JSON: equal, the same text again, and valid by its schema."""
    text = record.model_dump_json()
    again = type(record).model_validate_json(text)
    assert again == record
    assert again.model_dump_json() == text
    data = json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in strict JSON"))
    jsonschema.validate(data, schema_of(type(record)))
    return data


def critical(speed=69.0, frequency=1.2):
    return CriticalPoint.of(FlutterPoint(speed=speed, frequency=frequency), 120.0)


def evaluation(index=1.45, exact=True) -> Evaluation:
    rows = tuple(SpeedNorm(wind_speed=u, norm=index if u == SPEEDS[-1] else 1.1,
                           peak_frequency=None if math.isinf(index) else 1.3) for u in SPEEDS)
    stable = math.isfinite(index)
    return Evaluation(
        index=index, per_speed_norm=rows, critical=critical(),
        reverse=Reverse(index=math.inf, critical_speed=None),
        exact_theodorsen=ExactTheodorsen(
            index=math.inf, stable=False,
            critical=CriticalPoint.of(FlutterPoint(speed=68.9, frequency=0.0), 120.0),
            per_speed_norm=(1.0, 1.3, math.inf), index_stable_speeds=1.3) if exact else None,
        index_continuous=ContinuousIndex(index=index * 1.01, wind_speed=66.5) if stable
        else None)


def feasibility(conventions=PAPER) -> Feasibility:
    return Feasibility(max_wind_speed=69.0, pinion_radius=1.0, conventions=conventions,
                       divergence_by_chord=(DivergenceRow(
                           flap_chord=1.5, divergence_speed=68.3,
                           divergence_speed_exact=math.inf,
                           divergence_with_rack_spring=(
                               SpringRow(spring_stiffness=0.0, divergence_speed=68.3,
                                         divergence_speed_exact=68.2),
                               SpringRow(spring_stiffness=1e4, divergence_speed=83.3,
                                         divergence_speed_exact=math.inf))),))


def design_entry(compensator=LAG, bound=1.0, **extra) -> DesignEntry:
    if compensator.is_symmetric():
        network = Realised.of(realize_admittance(compensator.num[0], compensator.den[0],
                                                 units=ELEMENT_UNITS))
    else:
        network = PerChannel.of([Realised.of(realize_admittance(n, d, units=ELEMENT_UNITS))
                                 for n, d in zip(compensator.num, compensator.den)]
                                + [NotRealised(reason="NotPositiveRealError: rounding")])
    return DesignEntry(
        compensator=compensator, pinion_radius=min(bound, 1.0), pinion_radius_bound=bound,
        flap_chord=1.518, conventions=extra.pop("conventions", PAPER),
        evaluation=extra.pop("evaluation", evaluation()),
        certificate=CertificateSummary.of(certify_compensator(compensator)),
        gamma_history=(math.inf, 1.6, 1.45), iterations=2, converged=True,
        diagnostics=Diagnostics(solver_statuses={"optimal": 2}, norm_fallbacks=0),
        network=network, wall_time=1.5, **extra)


def design_study() -> DesignStudyResult:
    springs = SpringSummary(
        spring_stiffness=(1150.8, 1150.8), support_shares=SupportShares(pitch=0.1, heave=0.37),
        max_support_share=0.1, max_spring_stiffness=1150.9, divergence_speed=70.8,
        divergence_speed_exact=None, flutter_speed=None, top_speed=64.0,
        evidence=feasibility(PHYSICAL))
    refined = design_entry(speed_refinement=SpeedRefinement(
        added_speeds=(66.5,), set_index=1.46, agreement=4e-4, rounds=2, converged=True))
    variants = (
        DesignVariant(key=VariantKey(kind="independent", conventions=PAPER),
                      outcome=design_entry(MIXED, warnings=("optimal_inaccurate",))),
        DesignVariant(key=VariantKey(kind="conventions", conventions=PHYSICAL),
                      outcome=VariantFailure(error="NoStabilizingCompensatorError: none",
                                             conventions=PHYSICAL,
                                             feasibility=feasibility(PHYSICAL))),
        DesignVariant(key=VariantKey(kind="springs", conventions=PHYSICAL),
                      outcome=design_entry(conventions=PHYSICAL, springs=springs)),
        DesignVariant(key=VariantKey(kind="speed_refined", conventions=PAPER,
                                     pinion_radius_bound=0.5), outcome=refined))
    entries = tuple(design_entry(bound=b, refinement=Refinement(
        grid_best=Geometry(flap_chord=1.5579, pinion_radius=b), grid_index=math.inf,
        active_bounds={"pinion_radius": "upper", "flap_chord": ""}, solves=12,
        local_optima={"pinion_radius": (LocalOptimum(value=b, index=1.45),),
                      "flap_chord": (LocalOptimum(value=1.516, index=1.45),
                                     LocalOptimum(value=1.533, index=math.inf))}))
        for b in (0.5, 1.0))
    return DesignStudyResult(
        order=1, headline_bound=1.0, baseline_index=1.5085, by_radius_bound=entries,
        geometry_tables=(GeometryTable(pinion_radius_bound=0.5, rows=(TableRow(
            params=Geometry(flap_chord=1.5579, pinion_radius=0.5), index=math.inf,
            stage="grid", error="NoStabilizingCompensatorError: none",
            failure="no_design"),)),),
        feasibility=feasibility(), variants=variants,
        sensitivity=Curves(omega=(0.1, 1.0), sigma=((1.0, math.inf), (1.0, 1.2))),
        locus=Locus.of((5.0, 10.0), [[-0.1 + 1j, -0.2], [-0.05 + 1.1j, -0.1]]))


def top_speed_limit(designed=True, share=0.05) -> TopSpeedLimit:
    trials = (TopSpeedTrial(top_speed=69.0, stabilizes=designed, margin=0.004 if designed
                            else None, failing_speeds=() if designed else (69.0,),
                            wall_time=0.5),)
    if designed:
        trials += (TopSpeedTrial(top_speed=71.0, stabilizes=False, margin=-0.01,
                                 failing_speeds=(71.0,), wall_time=0.7),)
    return TopSpeedLimit(
        top_speed=69.0 if designed else None, first_failure=71.0 if designed else 69.0,
        lower=67.0, upper=71.0, resolution=2.0,
        static_divergence=69.6 if share else math.inf,
        limited_by="phase1", limit="phase 1 found no stabilising compensator above 71",
        design_method="convex_concave" if designed else "", loop_error="", trials=trials,
        wall_time=1.2)


def frontier_row(designed=True, share=0.05) -> FrontierRow:
    return FrontierRow(
        share=share, springs_allowed=share > 0, max_spring_stiffness=578.2 if share else None,
        search=top_speed_limit(designed, share), index=11.6 if designed else math.inf,
        converged=designed, compensator=LAG if designed else None,
        critical=critical(69.6, 0.0) if designed else None,
        spring_stiffness=(578.2, 578.2) if designed else (),
        support_shares=SupportShares(pitch=0.05, heave=0.19) if designed else None,
        support_only_spring_stiffness=(578.2, 578.2),
        support_only=critical(51.6, 0.73), speed_margin=0.0 if designed else None)


def frontier() -> FrontierResult:
    return FrontierResult(
        conventions=PHYSICAL, flap_chord=1.5579, pinion_radius=1.0, order=1,
        search=TopSpeedSearch(window=4.0, resolution=2.0, lowest=4.0, highest=120.0,
                              speed_start=4.0, speed_spacing=10.0, gamma_rtol=0.01,
                              max_iter=10, shape_starts=1, random_starts=1),
        divergence_speed=68.3, no_springs=frontier_row(share=0.0),
        by_share=(frontier_row(), frontier_row(designed=False, share=0.1)),
        paper_coupling=PaperCouplingFrontier(
            conventions=PAPER, no_springs=frontier_row(share=0.0), divergence_speed=68.3,
            divergence_with_rack_spring=(QuarticSpringRow(spring_stiffness=578.2,
                                                          divergence_speed=67.0),)),
        wall_time=8.0)


def baseline() -> BaselineResult:
    return BaselineResult(
        paper=PaperFigures(index=1.4937, critical_speed=70.0), compensator=LAG,
        pinion_radius=0.4868, flap_chord=1.5579, conventions=PAPER, evaluation=evaluation(),
        fig7_elements=Fig7Elements(D1=20936.0, K1=20836.0, D2=77512.0),
        network=Realised.of(realize_admittance(LAG.num[0], LAG.den[0], units=ELEMENT_UNITS)),
        sensitivity=Curves(omega=(0.1,), sigma=((1.2,),)),
        locus=Locus.of((5.0,), [[-0.1 + 1j]]),
        variants=(BaselineVariant(key=VariantKey(kind="conventions", conventions=PHYSICAL),
                                  evaluation=evaluation(math.inf, exact=False)),))


def buffeting() -> BuffetingResult:
    def table(value):
        return RmsTable(heave=(value, None), pitch=(value, None), le_flap=(value, None),
                        te_flap=(None, None), stroke=((value, value), None),
                        network_force=((1.0, 2.0), None), power=((3.0, 4.0), None))
    design = BuffetingDesign(name="first order", critical_speed=45.0, conventions=PAPER,
                             flap_chord=1.5, pinion_radius=1.0, ports=("le", "te"),
                             rms=table(0.1), rms_rational=table(0.1001),
                             rational_deviation=(1e-3, None))
    return BuffetingResult(
        wind_speeds=(30.0, 50.0), designs=(design,),
        turbulence=Turbulence(intensity=0.05, length_scale=20.0, spectrum="von Karman",
                              spanwise="fully correlated"),
        deck=BridgeSection(),
        spectra=Spectra(wind_speed=30.0, omega=(0.1, 1.0), gust=(1.0, 0.5),
                        designs=(DesignSpectra(name="first order", heave=(1e-3, 1e-4),
                                               pitch=(1e-5, 1e-6)),)),
        simulation=Simulation(wind_speed=30.0, duration=2.0, time_step=0.01, seed=0,
                              sample_interval=1.0, confidence=0.95, time=(0.0, 1.0),
                              designs=(SimulatedDesign(
                                  name="first order", heave=(0.0, 0.1), pitch=(0.0, 1e-3),
                                  sample_rms=HeavePitch(heave=0.07, pitch=7e-4),
                                  sample_rms_interval=HeavePitchInterval(
                                      heave=(0.05, 0.09), pitch=(5e-4, 9e-4)),
                                  lyapunov_rms=HeavePitch(heave=0.08, pitch=8e-4),
                                  correlation_time=HeavePitch(heave=4.8, pitch=28.8)),)),
        comparison=(ComparisonRow(wind_speed=30.0, design="first order", heave_ratio=None,
                                  pitch_ratio=0.5, stroke=(0.1, 0.1),
                                  network_force=(1.0, 2.0), power=(3.0, 4.0)),),
        tolerance=BuffetingTolerance(networks=1e-2, open_loop_heave_pitch=1e-2,
                                     open_loop_free_flaps=5e-2),
        wall_time=5.0)


def robustness() -> RobustnessResult:
    quantiles = Quantiles(q05=1.42, q50=1.48, q95=math.inf)
    margins = (MarginRow(name="paper", pinion_radius=0.4868, flap_chord=1.5579, index=1.5,
                         guaranteed=GuaranteedMargins(gain_margin=3.0, lower_gain_margin=0.6,
                                                      phase_margin=0.67),
                         disk=WorstDiskMargin(alpha=1.2, gain_interval=(0.25, math.inf),
                                              phase_margin=1.0, frequency=math.inf,
                                              wind_speed=69.0)),
               MarginRow(name="open loop", pinion_radius=1.0, flap_chord=1.5,
                         index=math.inf, guaranteed=None, disk=None))
    return RobustnessResult(
        geometry=Geometry(flap_chord=1.518, pinion_radius=1.0), conventions=PAPER,
        wind_speeds=SPEEDS,
        lower_bound=tuple(BracketRow(wind_speed=u, lower=1.0, upper=None, rhp_poles=0,
                                     rhp_zeros=1) for u in SPEEDS),
        design_norms=(DesignNorms(name="paper", per_speed_norm=(1.0, 1.2, math.inf)),),
        by_order=(OrderRow(order=1, pinion_radius_bound=1.0, flap_chord=1.518, index=1.46,
                           gap_to_lower=0.4, gap_to_upper=None, converged=True,
                           iterations=10, compensator=LAG),),
        margins=margins,
        monte_carlo=MonteCarloSummary(
            samples=2, seed=0,
            spread=Spread(mass=0.05, inertia=0.05, heave_frequency=0.05, pitch_frequency=0.05,
                          air_density=0.05, flap_frequency=0.1, damping_ratio=(0.0, 0.01)),
            divergence_speed_quantiles=quantiles,
            designs=(MonteCarloDesign(name="paper", pinion_radius=0.4868, flap_chord=1.5579,
                                      conventions=PAPER, critical_speed_quantiles=quantiles,
                                      index_quantiles=quantiles, stable_fraction=0.5,
                                      divergence_fraction=0.0,
                                      critical_speeds=(66.0, math.inf),
                                      indices=(1.5, math.inf)),)),
        robust_design=RobustDesign(
            compensator=LAG, pinion_radius=1.0, flap_chord=1.518, conventions=PAPER,
            index=1.48, certificate=CertificateSummary.of(certify_compensator(LAG)),
            gamma_history=(1.5, 1.48), iterations=1, converged=True,
            diagnostics=Diagnostics(solver_statuses={}, norm_fallbacks=0),
            headline_index=1.46, seed=1, training_samples=8, training_index=math.inf,
            training_index_history=(math.inf, 1.53), rounds=1, plants=16,
            added_plants=(AddedPlant(sample=3, wind_speed=64.0),), wall_time=3.0),
        spring_design=VariantFailure(error="SynthError: none", conventions=PHYSICAL),
        wall_time=40.0)


def open_loop() -> OpenLoopResult:
    bare = CriticalSpeeds(flutter_speed=50.9, flutter_frequency=1.1, flutter_speed_exact=50.8,
                          flutter_frequency_exact=1.1, flutter_speed_agreement=2e-3,
                          flutter_searched_up_to=150.0, divergence_speed=math.inf,
                          divergence_speed_exact=69.3)
    none = CriticalSpeeds(flutter_speed=None, flutter_frequency=None, flutter_speed_exact=None,
                          flutter_frequency_exact=None, flutter_speed_agreement=None,
                          flutter_searched_up_to=150.0, divergence_speed=68.0,
                          divergence_speed_exact=67.9)
    return OpenLoopResult(section=BridgeSection(), quartic_fit_error=3e-3, bare_deck=bare,
                          free_flaps=none, bare_deck_locus=Locus.of((30.0,), [[-0.1 + 1j]]),
                          free_flaps_locus=Locus.of((30.0,), [[-0.1 + 1j, -2.0]]),
                          aerodynamics=None)


def cost() -> CostResult:
    return CostResult(
        config=CostConfig(n_plants=(2,), orders=(1,), family="siso", gamma_rtol=1e-4,
                          max_iter=50, slsqp_starts=8, geometries=((1.5579, 0.4868),)),
        cases=(Case(n_plants=2, order=1, index=1.02, iterations=1, converged=True,
                    iteration_times=(0.04,), total_time=0.4, gamma_history=(1.13, 1.02)),))


BUILDERS = {"design study": design_study, "frontier": frontier, "baseline": baseline,
            "buffeting": buffeting, "robustness": robustness, "open loop": open_loop,
            "cost": cost}


@pytest.fixture(scope="module")
def records():
    return {name: build() for name, build in BUILDERS.items()}


@pytest.mark.parametrize("name", BUILDERS)
def test_every_record_round_trips_and_validates_by_its_schema(records, name):
    round_trip(records[name])


def test_every_study_type_has_a_schema_that_jsonschema_accepts():
    for result_type in set(RESULT_TYPES.values()):
        schema = schema_of(result_type)
        jsonschema.validators.validator_for(schema).check_schema(schema)


def test_inf_is_written_as_null_and_read_back_as_inf(records):
    data = round_trip(records["design study"])
    exact = data["by_radius_bound"][0]["evaluation"]["exact_theodorsen"]
    assert exact["index"] is None and exact["per_speed_norm"][2] is None
    back = DesignStudyResult.model_validate_json(json.dumps(data))
    assert back.headline.evaluation.exact_theodorsen.index == math.inf
    assert back.headline.gamma_history[0] == math.inf


def test_the_headline_is_the_design_of_its_bound(records):
    study = records["design study"]
    assert study.headline is study.by_radius_bound[1]
    assert study.headline.index == study.headline.evaluation.index == 1.45


def test_variant_keys_name_their_files_as_the_studies_did():
    # the labels are the report's rows (inertia and mounting, the conventions' two fields),
    # the slugs the file stems of their network figures ("=" -> "-", "," -> "_")
    cases = [(VariantKey(kind="independent", conventions=PAPER), "independent"),
             (VariantKey(kind="conventions", conventions=PHYSICAL),
              "inertia=physical,mounting=ground"),
             (VariantKey(kind="springs", conventions=Conventions(
                 inertia="physical", mounting="anchor")),
              "inertia=physical,mounting=anchor,springs"),
             (VariantKey(kind="speed_refined", conventions=PAPER), "speed_refined"),
             (VariantKey(kind="speed_refined", conventions=PAPER, pinion_radius_bound=0.5),
              "speed_refined,bound=0.5")]
    for key, label in cases:
        assert key.label == label
        assert key.slug == label.replace("=", "-").replace(",", "_")


def test_a_variant_is_found_by_its_typed_key(records):
    study = records["design study"]
    key = VariantKey(kind="conventions", conventions=PHYSICAL)
    assert isinstance(study.variant(key), VariantFailure)
    with pytest.raises(KeyError, match="inertia=paper,mounting=ground"):
        study.variant(VariantKey(kind="conventions", conventions=Conventions(
            mounting="ground")))
    assert [k.kind for k, _ in study.designs()] == ["independent", "springs", "speed_refined"]


def test_critical_points_say_what_kind_they_are():
    top = 120.0
    assert CriticalPoint.of(None, top).kind == "none"
    assert CriticalPoint.of(FlutterPoint(speed=4.0, frequency=math.nan), top).kind == \
        "unstable_at_lowest"
    assert CriticalPoint.of(FlutterPoint(speed=math.nan, frequency=math.nan), top).kind == \
        "not_found"
    assert CriticalPoint.of(FlutterPoint(speed=68.9, frequency=0.0), top).kind == "divergence"
    assert CriticalPoint.of(FlutterPoint(speed=70.1, frequency=1.4), top).kind == "flutter"


def test_a_graph_network_round_trips():
    adapter = TypeAdapter(NetworkPart)
    part = adapter.validate_json(json.dumps(BRIDGE.to_json_dict()))
    assert json.loads(adapter.dump_json(part)) == BRIDGE.to_json_dict()


def test_a_realised_network_gives_back_synth_s_network():
    record = Realised.of(realize_admittance(LAG.num[0], LAG.den[0], units=ELEMENT_UNITS))
    s = 1j * 0.7
    assert record.to_synth().admittance(s) == realize_admittance(
        LAG.num[0], LAG.den[0]).network.admittance(s)
    assert record.largest.inerter is None and record.largest.damper >= LAG.num[0][0] * 0.999


def test_write_result_writes_the_schema_beside_it(tmp_path, records):
    study = records["frontier"]
    path = write_result(tmp_path / "frontier", study)
    assert read_result(FrontierResult, path) == study
    schema = json.loads((tmp_path / "frontier" / "schema.json").read_text())
    jsonschema.validate(json.loads(path.read_text()), schema)
    assert write_schema(FrontierResult, tmp_path / "s.json").read_text() == \
        (tmp_path / "frontier" / "schema.json").read_text()


# --- what is refused ------------------------------------------------------------------------

@pytest.mark.parametrize("change, match", [
    (lambda d: d.update(extra=1), r"extra\s+Extra inputs are not permitted"),
    (lambda d: d.update(order="1"), r"order\s+Input should be a valid integer"),
    (lambda d: d.update(headline_bound=True), r"headline_bound\s+Input should be a valid "
                                              r"number"),
    (lambda d: d.update(headline_bound=None), r"headline_bound\s+Input should be a valid "
                                              r"number"),
    (lambda d: d.update(headline_bound=2.0), r"headline_bound: expected one of the designs' "
                                             r"bounds \[0.5, 1.0\]"),
    (lambda d: d["variants"].append(d["variants"][0]), r"variants: expected distinct keys"),
    (lambda d: d["by_radius_bound"][0]["evaluation"]["critical"].update(frequency=None),
     r"kind 'flutter': expected speed set and frequency set"),
    (lambda d: d["variants"][0]["key"].update(pinion_radius_bound=0.5),
     r"only a speed_refined variant has one"),
    (lambda d: d["by_radius_bound"][0]["network"].update(status="drawn"),
     r"network\s+Input tag 'drawn' found using 'status' does not match"),
    (lambda d: d["by_radius_bound"][0]["conventions"].update(mounting="grounded"),
     r"mounting\s+Input should be 'paper', 'ground', 'hinge', 'anchor' or 'proof'"),
    (lambda d: d["by_radius_bound"][0]["conventions"].update(coupling="paper"),
     r"coupling\s+Unexpected keyword argument"),
    (lambda d: d["by_radius_bound"][0]["compensator"].update(den=[[0.0, 1.0], [1.0, 1.0]]),
     r"compensator\s+Value error, .*leading coefficient"),
])
def test_a_json_that_does_not_match_is_refused_naming_the_field(records, change, match):
    data = json.loads(records["design study"].model_dump_json())
    change(data)
    with pytest.raises(ValidationError, match=match):
        DesignStudyResult.model_validate_json(json.dumps(data))


def test_the_schema_refuses_what_the_record_refuses(records):
    data = json.loads(records["frontier"].model_dump_json())
    schema = schema_of(FrontierResult)
    for change in (lambda d: d.pop("search"), lambda d: d.update(order=1.5),
                   lambda d: d["by_share"][0].update(critical={"kind": "sideways"})):
        broken = json.loads(json.dumps(data))
        change(broken)
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(broken, schema)


def test_records_are_frozen_strict_and_hold_no_nan():
    key = VariantKey(kind="independent", conventions=PAPER)
    with pytest.raises(ValidationError, match="Instance is frozen"):
        key.kind = "springs"
    with pytest.raises(ValidationError, match="Input should be a valid tuple"):
        Locus(speeds=[1.0], real=((0.0,),), imag=((0.0,),))
    with pytest.raises(ValidationError, match="finite number"):
        SpeedNorm(wind_speed=4.0, norm=1.0, peak_frequency=math.nan)
    with pytest.raises(ValidationError, match="a finite number or \\+inf, found nan"):
        SpeedNorm(wind_speed=4.0, norm=math.nan, peak_frequency=None)
    with pytest.raises(ValidationError, match="expected a synth.PassiveCompensator, found dict"):
        OrderRow(order=1, pinion_radius_bound=1.0, flap_chord=1.5, index=1.4, gap_to_lower=0.1,
                 gap_to_upper=None, converged=True, iterations=1,
                 compensator={"num": [[1.0]], "den": [[1.0]]})


def test_a_flutter_point_is_all_there_or_not_at_all():
    with pytest.raises(ValidationError, match="flutter_\\*: expected all set"):
        CriticalSpeeds(flutter_speed=50.9, flutter_frequency=None, flutter_speed_exact=50.8,
                       flutter_frequency_exact=1.1, flutter_speed_agreement=2e-3,
                       flutter_searched_up_to=150.0, divergence_speed=68.0,
                       divergence_speed_exact=67.9)


def test_conventions_are_checked_where_they_are_built():
    with pytest.raises(InvalidConfigError, match=r"conventions\.mounting: expected one of "
                                                 r"\('paper', 'ground', 'hinge', 'anchor', "
                                                 r"'proof'\), found 'grounded'"):
        Conventions("paper", "grounded")


def test_the_old_contradictory_conventions_cannot_be_built():
    """Conventions("physical", "paper", "compliant") (a torque-only network on a compliant
    anchor) was accepted and failed deep inside models; the mounting is one field now, so
    the pair cannot be written, and the mounting it meant is refused by models.Mounting."""
    with pytest.raises(TypeError, match=r"takes from 1 to 3 positional arguments but 4"):
        Conventions("physical", "paper", "compliant")
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'anchor'"):
        Conventions(inertia="physical", mounting="paper", anchor="compliant")
    with pytest.raises(InvalidParameterError, match=r"^mounting\.deck_reaction: expected True "
                                                    r"with far side 'anchor'"):
        Mounting("anchor", deck_reaction=False, anchor=default_anchor(BridgeSection()))


def test_margins_are_null_exactly_for_an_unstable_design():
    with pytest.raises(ValidationError, match="guaranteed, disk: expected both set"):
        MarginRow(name="x", pinion_radius=1.0, flap_chord=1.5, index=1.5, guaranteed=None,
                  disk=None)


def test_read_result_names_the_file_and_the_field(tmp_path, records):
    path = tmp_path / "result.json"
    data = json.loads(records["open loop"].model_dump_json())
    data["bare_deck"]["flutter_speed"] = "fast"
    path.write_text(json.dumps(data))
    with pytest.raises(InvalidResultError, match=r"result\.json: not a OpenLoopResult: "
                                                 r"bare_deck\.flutter_speed: Input should be "
                                                 r"a valid number"):
        read_result(OpenLoopResult, path)
    del data["free_flaps"]
    path.write_text(json.dumps(data))
    with pytest.raises(InvalidResultError, match=r"; 1 more mismatch"):
        read_result(OpenLoopResult, path)
