"""What a given compensator does on given plants, checked without the solver that made it.

* :mod:`~synth.certify.norms`: sensitivity functions, closed-loop poles and H-infinity norms
  (slycot ab13dd and a Hamiltonian bisection);
* :mod:`~synth.certify.family`: the same evaluations on numpy arrays, for the many candidates
  of a search;
* :mod:`~synth.certify.positive_real`: positive-realness certificates of each channel (KYP
  lemma and scattering test);
* :mod:`~synth.certify.margins`: guaranteed and disk stability margins;
* :mod:`~synth.certify.limits`: bounds on the best sensitivity peak any controller reaches;
* :mod:`~synth.certify.design`: the verified design (:class:`~synth.PassiveDesign`), built only
  by re-checking all of the above, and the problem's internal units.

Imports only the root modules of :mod:`synth` (compensator, exceptions, validation,
serialization). The public names are importable from :mod:`synth`.
"""
