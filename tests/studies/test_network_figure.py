"""Tests of the network figure (studies.figures.plot_network) on every kind of network the
synth tests build: Foster, Cauer, plain and searched Bott-Duffin of a biquadratic and a
bicubic, a biquartic, a bridge, a lossless one, a single element and a graph with a nested
network on an edge."""

import numpy as np
import pytest

from studies.figures import _network_size, plot_network
from synth.networks.realize import Element, Graph, Network, realize_admittance

BRIDGE = Graph(4, (0, 1), (((0, 2), Element("spring", 2.0)), ((0, 3), Element("damper", 1.0)),
                           ((2, 1), Element("damper", 3.0)), ((3, 1), Element("damper", 0.5)),
                           ((2, 3), Element("inerter", 0.7))))
BICUBIC = (np.polyadd(np.polymul([1.0, 0.0], [1.0, 1.0, 1.0]), [1.0, 1.0, 4.0]),
           np.polymul([1.0, 0.0], [1.0, 1.0, 4.0]))
BIQUARTIC = (np.polyadd(np.polymul([1.0, 1.0, 1.0], [1.0, 0.5, 4.0]),  # two minimum
                        np.polymul([1.0, 2.0, 9.0], [1.0, 1.0, 4.0])),  # biquadratics in
             np.polymul([1.0, 1.0, 4.0], [1.0, 0.5, 4.0]))              # parallel
MINIMUM_BIQUADRATIC = ([1.0, 1.0, 1.0], [1.0, 1.0, 4.0])

NETWORKS = {
    "foster": realize_admittance([1.0, 6.0, 8.0], [1.0, 4.0, 3.0], method="foster Y"),
    "cauer": realize_admittance([1.0, 4.0, 3.0], [1.0, 6.0, 8.0],
                                method="cauer inerter-damper about zero"),
    "bott-duffin biquadratic": realize_admittance(*MINIMUM_BIQUADRATIC, method="bott-duffin"),
    "smallest biquadratic": realize_admittance(*MINIMUM_BIQUADRATIC),
    "bott-duffin bicubic": realize_admittance(*BICUBIC, method="bott-duffin"),
    "bott-duffin biquartic": realize_admittance(*BIQUARTIC, method="bott-duffin"),
    "lossless": realize_admittance([1.0, 0.0, 1.0], [1.0, 0.0, 3.0, 0.0]),
    "damper": realize_admittance([3.0], [1.0]),
}


@pytest.mark.parametrize("name", sorted(NETWORKS) + ["bridge", "graph with nested edge"])
def test_every_network_renders(name, tmp_path):
    if name == "bridge":
        data = BRIDGE.to_json_dict()
    elif name == "graph with nested edge":
        data = Graph(3, (0, 2), (((0, 1), Element("damper", 1.0)), ((1, 2), Network(
            "parallel", (Element("spring", 1.0), Element("inerter", 2.0)))))).to_json_dict()
    else:
        data = NETWORKS[name].to_json_dict()
    path = plot_network(data, name, tmp_path / "network.png", anchor="deck")
    assert path.exists() and path.stat().st_size > 1000


def test_bott_duffin_networks_are_deep_and_the_drawing_grows_with_them():
    assert NETWORKS["bott-duffin biquartic"].richards_steps >= 2
    widths = [_network_size(NETWORKS[k].to_json_dict())[0]
              for k in ("damper", "foster", "bott-duffin biquartic")]
    assert widths == sorted(widths) and widths[0] < widths[-1]
