"""Every design's network in the main job: per-device values, the report's Networks table,
the drawings it links, and the --device-spacing option."""

import dataclasses
import json
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose
from pydantic import TypeAdapter

from studies import first_order, passive_design, reproduce, second_order
from studies.passive_design import (network_anchor, network_designs, network_per_device,
                                    network_record)
from studies.passive_design import study as design_study
from studies.records import (ELEMENT_UNITS, Conventions, DesignStudyResult, DesignVariant,
                             ElementCounts, NetworkPart, PerChannel, Realised, SpringSummary,
                             SupportShares, VariantFailure, VariantKey, largest_values,
                             read_result)
from synth.compensator import PassiveCompensator
from synth.networks.elements import with_units
from synth.networks.realize import Element, Graph, Network, network_from_json_dict
from synth.networks.rational import evaluate

#: Admittances [N s/m per m] realised in different forms: the paper's lag (Foster), a
#: minimum biquadratic (Bott-Duffin, one Richards step: tests/synth/networks/test_realize.py) and a
#: spring to ground plus a PR biquadratic (Foster preamble).
ADMITTANCES = {
    "lag": ([20936.0141, 20936.0141 * 1.2639], [1.0, 0.2687]),
    "minimum biquadratic": ([1.0e4, 1.0e4, 1.0e4], [1.0, 1.0, 4.0]),
    "spring and biquadratic": (list(np.polyadd(np.polymul([1.0, 0.0], [1.0, 1.0, 1.0]),
                                               [1.0, 1.0, 4.0])),
                               list(np.polymul([1.0, 0.0], [1.0, 1.0, 4.0]))),
}

#: Complex frequencies [rad/s] of the admittance checks (the imaginary axis and beside it).
S = np.concatenate([1j * np.logspace(-3, 3, 61), [0.3 + 2.0j, 5.0 - 1.0j, 2.0]])


@pytest.mark.parametrize("spacing", [0.25, 1.0, 7.5, 40.0])
@pytest.mark.parametrize("name", sorted(ADMITTANCES))
def test_a_device_every_l_metres_has_l_times_the_admittance(name, spacing):
    """Scaling every element value by L gives the network of admittance L Y (Notes of
    network_per_device); the relative error bound is the realisation's own self-check."""
    num, den = ADMITTANCES[name]
    record = network_record(PassiveCompensator.symmetric(num, den, 2))
    device = network_per_device(record, spacing)
    assert isinstance(device, Realised)
    y_device = device.to_synth().admittance(S)
    # the realisation's self-check bounds its error by its check_tolerance, the rounding
    # floor of its conditioning (< 1e-10 for these small networks, asserted); scaling by L
    # adds a rounding per element
    assert record.check_tolerance < 1e-10
    assert_allclose(y_device, spacing * evaluate(np.asarray(num), np.asarray(den), S),
                    rtol=1e-8)
    assert device.elements == record.elements
    assert device.description == device.to_synth().describe()
    for kind, value in record.largest.model_dump().items():
        # the largest of the scaled values is the scaled largest: the same one product
        assert getattr(device.largest, kind) == (None if value is None else
                                                 pytest.approx(spacing * value, rel=1e-15))
    # the per-metre record is left unchanged (its check_tolerance, as above)
    assert_allclose(record.to_synth().admittance(S),
                    evaluate(np.asarray(num), np.asarray(den), S), rtol=1e-8)


def test_a_bridge_graph_and_independent_channels_scale_by_l():
    """Nodal analysis of a Wheatstone bridge: the Laplacian, and so its Schur complement, is
    linear in the edge admittances; each channel of an independent design scales alike."""
    bridge = with_units(
        Graph(4, (0, 1), (((0, 2), Element("spring", 3.0)), ((0, 3), Element("damper", 2.0)),
                          ((2, 1), Element("damper", 5.0)),
                          ((3, 1), Network("series", (Element("inerter", 0.5),
                                                      Element("damper", 1.0)))),
                          ((2, 3), Element("damper", 0.7)))),
        ELEMENT_UNITS)
    part = TypeAdapter(NetworkPart).validate_json(json.dumps(bridge.to_json_dict()))
    graph = Realised(network=part, description=bridge.describe(),
                     elements=ElementCounts(**bridge.count()), form="bridge", richards_steps=0,
                     check_error=0.0, check_tolerance=0.0, alternatives=(),
                     largest=largest_values([part]))
    device = network_per_device(graph, 3.0)
    # the same Schur complement of element values each rounded once more: its forward error
    # is eps times the cancellation (|L_aa| + |L_aI L_II^-1 L_Ia|) / |Y| <= 1.2e3 times
    # cond(L_II) <= 1.2e3 on S, 3e-10 normwise; 1e-9
    assert_allclose(device.to_synth().admittance(S), 3.0 * bridge.admittance(S), rtol=1e-9)
    assert "spring 9 N/m" in device.description
    (n1, d1), (n2, d2) = ADMITTANCES["lag"], ADMITTANCES["minimum biquadratic"]
    record = network_record(PassiveCompensator(num=(tuple(n1), tuple(n2)),
                                               den=(tuple(d1), tuple(d2))))
    assert isinstance(record, PerChannel) and len(record.channels) == 2
    assert record.elements.model_dump() == {
        kind: sum(getattr(c.elements, kind) for c in record.channels)
        for kind in ("spring", "damper", "inerter")}
    scaled = network_per_device(record, 2.0)
    for (n, d), channel in zip(((n1, d1), (n2, d2)), scaled.channels):
        # each channel's check_tolerance (< 1e-10, as above)
        assert_allclose(channel.to_synth().admittance(S),
                        2.0 * evaluate(np.asarray(n), np.asarray(d), S), rtol=1e-8)


def test_each_record_carries_its_counts_and_largest_values():
    num, den = ADMITTANCES["lag"]
    record = network_record(PassiveCompensator.symmetric(num, den, 2))
    network = record.to_synth()
    values = {}
    stack = [network]
    while stack:
        node = stack.pop()
        if isinstance(node, Element):
            values.setdefault(node.kind, []).append(node.value)
        else:
            stack += [p for p in getattr(node, "parts", ())] + [p for _, p in
                                                                 getattr(node, "edges", ())]
    # exact: counts, and the largest values copied from the elements
    assert record.elements.model_dump() == network.count() == {"spring": 1, "damper": 2,
                                                                "inerter": 0}
    assert record.largest.model_dump() == {"spring": max(values["spring"]),
                                           "damper": max(values["damper"]), "inerter": None}
    assert network_from_json_dict(json.loads(record.model_dump_json())["network"]).count() == \
        network.count()


@pytest.mark.parametrize("conventions, anchor", [
    (Conventions(), "ground"), (Conventions("physical", "ground"), "ground"),
    (Conventions("physical", "anchor"), "anchor"), (Conventions("physical", "proof"), "proof mass"),
    (Conventions("physical", "hinge"), "deck")])
def test_network_anchor(conventions, anchor):
    assert network_anchor(conventions) == anchor


SPACING = 12.5


@pytest.fixture(scope="module")
def quick(main_job_quick_result, tmp_path_factory):
    """The session's quick main job written and reported with a device every 12.5 m (only
    the per-device values depend on the spacing: passive_design.Config.device_spacing), its
    first-order study given variants built from its own designs: independent channels (two
    different admittances), spring variants mounted on a compliant anchor and on the deck
    (with a made-up spring summary: only their networks are under test) and a failed
    variant."""
    cfg = reproduce.Config(quick=True, device_spacing=SPACING)
    result = main_job_quick_result
    first = result.first_order
    entry = first.headline
    independent = PassiveCompensator(num=(entry.compensator.num[0],
                                          result.second_order.headline.compensator.num[0]),
                                      den=(entry.compensator.den[0],
                                           result.second_order.headline.compensator.den[0]))
    springs = SpringSummary(spring_stiffness=(1.0e3, 1.0e3),
                            support_shares=SupportShares(pitch=0.05, heave=0.01),
                            max_support_share=0.1, max_spring_stiffness=2.0e3,
                            divergence_speed=70.0, divergence_speed_exact=69.5,
                            flutter_speed=None, top_speed=69.0, evidence=None)
    compliant = Conventions("physical", "anchor")
    deck = Conventions("physical", "hinge")
    variants = (
        DesignVariant(key=VariantKey(kind="independent", conventions=Conventions()),
                      outcome=entry.model_copy(update={
                          "compensator": independent,
                          "network": network_record(independent)})),
        DesignVariant(key=VariantKey(kind="springs", conventions=compliant),
                      outcome=entry.model_copy(update={"conventions": compliant,
                                                       "springs": springs})),
        DesignVariant(key=VariantKey(kind="springs", conventions=deck),
                      outcome=entry.model_copy(update={"conventions": deck,
                                                       "springs": springs})),
        DesignVariant(key=VariantKey(kind="springs", conventions=Conventions()),
                      outcome=VariantFailure(error="SynthError: none")),
    )
    result = dataclasses.replace(result, first_order=first.model_copy(
        update={"variants": variants}))
    out = tmp_path_factory.mktemp("quick")
    reproduce.write(result, cfg, out)
    text = reproduce.report(result, cfg, wall_time=1.0, peak_memory_mb=1.0, points_solved=0,
                            points_reused=0)
    (out / "report.md").write_text(text)
    return result, cfg, out, text


def _networks_table(text):
    section = text.split("## Networks", 1)[1].split("\n## ", 1)[0]
    return [line for line in section.splitlines() if line.startswith("| ")
            and not line.startswith("| design") and not line.startswith("|---")]


def test_the_report_lists_every_design_and_links_drawings_that_exist(quick):
    result, _, out, text = quick
    rows = _networks_table(text)
    labels = [row.split(" | ")[0].removeprefix("| ") for row in rows]
    expected = ["paper's design (baseline)"]
    for name, study in (("first order", result.first_order),
                        ("second order", result.second_order)):
        for _, label, entry in network_designs(study):
            if isinstance(entry.network, PerChannel):
                expected += [f"{name}, {label}, {c}-edge channel" for c in ("leading", "trailing")]
            else:
                expected.append(f"{name}, {label}")
    assert labels == expected
    assert sum("springs" in label for label in labels) == 2   # the failure has no row
    links = re.findall(r"\]\(([^)]+\.png)\)", "\n".join(rows))
    assert len(links) == len(rows) and len(set(links)) == len(links)
    for link in links:
        assert (out / link).stat().st_size > 5_000, link
    drawn = {str(p.relative_to(out)) for p in out.glob("*/networks/*.png")}
    assert drawn == set(links)


def test_the_report_gives_values_per_metre_and_per_device(quick):
    result, _, _, text = quick
    assert f"L = {SPACING:g} m" in text
    row = next(r for r in _networks_table(text) if r.startswith("| first order, r <= 1 m |"))
    largest = result.first_order.headline.network.largest.model_dump()
    cells = row.split(" | ")
    assert cells[1] == "Foster (Y)" and cells[2] == "1 / 2 / 0"
    for cell, kind in zip(cells[3:6], ("spring", "damper", "inerter")):
        if largest[kind] is None:
            assert cell == "-"
        else:
            per_metre, per_device = (float(v) for v in cell.split(" / "))
            # printed to 4 significant digits: half a unit is at most 5e-4 relative
            assert per_metre == pytest.approx(largest[kind], rel=1e-3)
            assert per_device == pytest.approx(SPACING * largest[kind], rel=1e-3)


def test_results_carry_the_networks_and_the_configs_the_spacing(quick):
    _, _, out, _ = quick
    for study in ("first_order", "second_order"):
        data = json.loads((out / study / "result.json").read_text())
        reloaded = read_result(DesignStudyResult, out / study / "result.json")
        networks = [entry["network"] for entry in data["by_radius_bound"]] + [
            v["outcome"]["network"] for v in data["variants"] if "network" in v["outcome"]]
        assert len(networks) >= len(network_designs(reloaded))
        for network in networks:
            assert set(network["elements"]) == set(network["largest"]) == {
                "spring", "damper", "inerter"}
            assert network["status"] == "per_channel" or (
                network["status"] == "realised" and {"form", "description", "alternatives",
                                                     "check_error", "check_tolerance",
                                                     "network"} <= set(network))
        meta = json.loads((out / study / "meta.json").read_text())
        assert meta["config"]["device_spacing"] == SPACING
    baseline = json.loads((out / "baseline" / "result.json").read_text())
    assert baseline["network"]["largest"]["damper"] > 0
    assert set(baseline["fig7_elements"]) == {"D1", "K1", "D2"}


def test_spring_variants_are_drawn_to_their_anchor(quick, tmp_path, monkeypatch):
    """The far terminal follows the conventions: compliant anchor -> "anchor", the deck's
    hinge network -> "deck", else "ground"."""
    import studies.figures

    result = quick[0]
    anchors = {}

    def record(network, title, path, *, anchor="ground"):
        anchors[path.name] = anchor
        path.write_bytes(b"png")
        return path

    monkeypatch.setattr(studies.figures, "plot_network", record)
    passive_design.plot(result.first_order, tmp_path)
    assert anchors == {"r_le_0.5m.png": "ground", "r_le_1m.png": "ground",
                       "independent_leading.png": "ground",
                       "independent_trailing.png": "ground",
                       "inertia-physical_mounting-anchor_springs.png": "anchor",
                       "inertia-physical_mounting-hinge_springs.png": "deck"}


@pytest.mark.parametrize("value", ["-2", "0", "abc", "inf", "nan"])
@pytest.mark.parametrize("study", [reproduce, first_order, second_order])
def test_bad_device_spacing_is_one_line(tmp_path, one_error_line, study, value):
    with pytest.raises(SystemExit) as exit_:
        study.main(["--out", str(tmp_path / "out"), "--quick", f"--device-spacing={value}"])
    assert exit_.value.code == 2
    one_error_line(r"--device-spacing: expected a positive number \(metres\)")


class _Stop(OSError):
    """Raised by a stubbed run: the CLI reports it in one line (an OSError)."""


@pytest.mark.parametrize("study, target", [(reproduce, reproduce), (first_order, design_study),
                                           (second_order, design_study)])
def test_device_spacing_reaches_the_config(tmp_path, capsys, monkeypatch, study, target):
    seen = []

    def stub(cfg, **_):
        seen.append(cfg)
        raise _Stop("stopped")

    monkeypatch.setattr(target, "run", stub)
    assert study.main(["--out", str(tmp_path / "out"), "--quick",
                       "--device-spacing", "25"]) == 2
    assert seen[0].device_spacing == 25.0
    assert study.main(["--out", str(tmp_path / "out"), "--quick"]) == 2
    assert seen[1].device_spacing == 1.0
    capsys.readouterr()
