"""A stabilising passive compensator to start the design loop from.

* :mod:`~synth.start.initial`: a search over fixed passive shapes (dampers, lags, springs);
* :mod:`~synth.start.stabilize`: phase 1, the worst closed-loop decay rate maximised over
  compensators positive real by construction (:mod:`~synth.start.port_hamiltonian`) by
  nonsmooth optimisation (:mod:`~synth.start.nonsmooth`), where no fixed shape stabilises.

Imports :mod:`synth.certify` and the root modules. The public names are importable from
:mod:`synth`.
"""
