"""The design loop and the searches built on it.

* :mod:`~synth.loop.convex_concave`: the multi-plant convex-concave loop (:func:`~synth.synthesize`);
* :mod:`~synth.loop.step`: its convex step, a conic program for Clarabel, whose exact
  positive-real constraints are the polynomial LMIs of :mod:`~synth.loop.polynomial_lmi`;
* :mod:`~synth.loop.geometry`: the loop over a grid of fixed parameters, then refined;
* :mod:`~synth.loop.local_search`: multi-start SLSQP on the same index, for comparison.

Imports :mod:`synth.start`, :mod:`synth.certify` and the root modules. The public names are
importable from :mod:`synth`.
"""
