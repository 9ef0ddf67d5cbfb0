"""Spring, damper and inerter networks that realise a positive-real admittance.

* :mod:`~synth.networks.realize`: :func:`~synth.realize_admittance`, the entry point;
* :mod:`~synth.networks.elements`: elements, series-parallel nests and graphs;
* :mod:`~synth.networks.rational`: the rational-function steps (axis poles, minimum real
  part, the positive-real test);
* :mod:`~synth.networks.synthesis`: Foster, Cauer and Bott-Duffin constructions;
* :mod:`~synth.networks.bridge`: five-element bridges for non-regular biquadratics;
* :mod:`~synth.networks.check`: the self-check of a realised network against Y.

Imports only the root modules of :mod:`synth`. The public names are importable from
:mod:`synth`.
"""
