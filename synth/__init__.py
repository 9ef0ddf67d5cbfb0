"""bridgeflap.synth: certified passive compensators for families of square plants.

Bridge-agnostic: plants are m x m python-control ``StateSpace`` objects; a compensator is
K = diag(Y_1, ..., Y_m) with each Y_j a proper positive-real scalar. The loop is closed as
u = -K(s) y (y: what the network senses, u: what it exerts), so a plain damper Y = c > 0 adds
damping; the sensitivity of plant i is S_i = (I + P_i K)^-1 and the design index is
max_i ||S_i||_inf. Every design leaving this package is re-verified without the solver that
made it: positive-realness certificates, closed-loop eigenvalues, two exact norm methods.

Layout (imports run down this list, never up):

* root modules shared by all: :mod:`~synth.compensator` (K = diag(Y_j)),
  :mod:`~synth.exceptions`, :mod:`~synth.validation`, :mod:`~synth.serialization` and
  :mod:`~synth.examples` (bridge-free test plants);
* :mod:`synth.networks`: spring, damper and inerter networks realising an admittance;
* :mod:`synth.certify`: norms, positive-real certificates, margins, limits, the verified design;
* :mod:`synth.start`: a stabilising start (fixed shapes, phase 1);
* :mod:`synth.loop`: the convex-concave loop, its convex step, the geometry search, SLSQP;
* :mod:`synth.parametric`: exact crossings along a family parameter, the largest reach.

Every public name is importable from :mod:`synth` itself.
"""

from .compensator import PassiveCompensator
from .exceptions import (InfeasibleError, InvalidInputError, NoDesignError,
                         NoStabilizingCompensatorError,
                         NotPositiveRealError, NotRealizableError, NotStabilizingError,
                         SolverFailedError, SynthError)
from .networks.realize import (Element, Graph, Network, Realization, network_from_json_dict,
                               realize_admittance)
from .certify.design import PassiveDesign, verify_design
from .certify.limits import sensitivity_lower_bound, sensitivity_upper_estimate
from .certify.margins import DiskMargin, disk_margin, guaranteed_margins
from .certify.norms import (frequency_response_matrices, hinf_norm, hinf_norm_hamiltonian,
                            loop_eigenvalues, sensitivity_norms, sensitivity_response,
                            sensitivity_statespace, spectral_abscissa)
from .certify.positive_real import Certificate, certify_compensator, certify_positive_real
from .start.initial import initial_compensator
from .start.stabilize import StabilizationResult, stabilize, static_obstructions
from .loop.convex_concave import synthesize
from .loop.geometry import (GeometryPoint, GeometryRefinement, GeometrySearchResult,
                            refine_geometry, search_geometry)
from .loop.local_search import local_search
from .parametric.critical import CriticalParameterResult, CriticalTrial, max_stabilized_parameter
from .parametric.crossing import Crossing, CrossingResult, bialternate_sum, find_crossings
from .parametric.polynomial_family import (PolynomialPlant, closed_loop_coefficients,
                                           polynomial_plant)

__all__ = [
    "local_search", "PassiveCompensator", "synthesize", "PassiveDesign", "verify_design",
    "InfeasibleError", "InvalidInputError", "NoDesignError", "NoStabilizingCompensatorError",
    "NotPositiveRealError", "NotRealizableError", "NotStabilizingError", "SolverFailedError",
    "SynthError", "GeometryPoint", "GeometryRefinement", "GeometrySearchResult",
    "refine_geometry", "search_geometry",
    "initial_compensator", "sensitivity_lower_bound", "sensitivity_upper_estimate",
    "DiskMargin", "disk_margin", "guaranteed_margins", "Element", "Graph", "Network", "Realization",
    "network_from_json_dict", "realize_admittance",
    "loop_eigenvalues", "frequency_response_matrices", "hinf_norm", "hinf_norm_hamiltonian",
    "sensitivity_norms", "sensitivity_response", "sensitivity_statespace",
    "spectral_abscissa", "Certificate", "certify_compensator", "certify_positive_real",
    "StabilizationResult", "stabilize", "static_obstructions",
    "CriticalParameterResult", "CriticalTrial", "max_stabilized_parameter",
    "Crossing", "CrossingResult", "bialternate_sum", "find_crossings",
    "PolynomialPlant", "closed_loop_coefficients", "polynomial_plant",
]
