"""Along a family parameter p (e.g. a wind speed): exact crossings and the largest reach.

* :mod:`~synth.parametric.polynomial_family`: plants whose state matrix is polynomial in p,
  and their closed loops;
* :mod:`~synth.parametric.crossing`: every p at which such a matrix has an eigenvalue on the
  imaginary axis;
* :mod:`~synth.parametric.critical`: the largest top parameter a certified compensator
  stabilises, by bisection with phase 1, then the loop's design there.

Imports :mod:`synth.loop`, :mod:`synth.start`, :mod:`synth.certify` and the root modules.
The public names are importable from :mod:`synth`.
"""
