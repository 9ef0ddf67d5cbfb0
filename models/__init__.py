"""bridgeflap.models: the aeroelastic bridge-deck section with leading- and trailing-edge flaps.

Physics only: deck parameters -> a linear plant per wind speed (python-control StateSpace).
The plant's inputs are the forces u of the two rack-and-pinion networks, its outputs the rack
velocities y that the networks sense, and a network of admittance Y closes the loop as
u = -Y(s) y (a plain damper, Y = c > 0, adds damping). This is the convention of `synth`.
`closed_loop` holds the loop closed by networks given as a python-control LTI object and
springs to ground (NetworkAdmittance),
with the exact C(k): dynamic stiffness, critical speed and sensitivity peak, and the
quartic-C closed-loop eigenvalues (`closed_loop_poles`, springs to ground as rack stiffness).
Where each network's far side is attached is one validated value, `Mounting` (`FAR_SIDES`):
the inertial ground, with or without the deck reaction (`PAPER_MOUNTING`: without, errata E4),
the deck across the flap hinge, or a mass per rack (`AnchorParameters`) suspended from the
inertial frame (a compliant anchor, far side "anchor") or from the deck at the network's pivot
(a proof mass, "proof"); the same proof masses with no network are tuned mass dampers (`tmd`).
A section carries no mounting: the section with its hardware is one validated value,
`ControlledSection` (the section, its `Mounting`, the pinion radius and the wind's direction),
which every function that builds the plant the networks drive, or closes a loop on it, takes
in place of the bare section.
A deck may give the aerodynamics of its own motion as a table of Scanlan's flutter derivatives
(`flutter_derivatives`, `AerodynamicParameters`): the section is then a hybrid, the table for
the deck's loads due to heave and pitch, thin-aerofoil theory for the flap terms
(`tabulated_aero`, its Roger fit `rational_fit` for the state space).
Decks are read from TOML files (`load_section`); the example decks ship as package data in
models/decks/ and are named by their stems (`shipped_decks`, `load_deck`, `deck_path`). A deck
file's ``[anchor]`` table is the anchor hardware it offers (`load_anchor`, `load_deck_anchor`),
which a mounting of far side "anchor" or "proof" takes.
"""

from .aero import AeroCoefficients, aero_coefficients, aero_matrix
from .analysis import (CriticalSpeedNotFoundError, FlutterPoint, UnstableAtLowerSpeedError,
                       divergence_speed,
                       eigenvalues_vs_wind, first_unstable_speed, flutter_point,
                       flutter_point_exact, flutter_search_upper, is_stable,
                       track_eigenvalues)
from .closed_loop import (NetworkAdmittance, closed_loop_critical_speed_exact, closed_loop_poles,
                          closed_loop_sensitivity_peak, closed_loop_stiffness)
from .controlled import DEFAULT_PINION_RADIUS, ControlledSection
from .exceptions import (InvalidFlutterDerivativesError, InvalidParameterError, ModelError,
                         OutsideTableError)
from .deck_files import deck_path, load_deck, load_deck_anchor, shipped_decks
from .flutter_derivatives import (FlutterDerivativeTable, flat_plate_derivatives,
                                  flat_plate_table, read_flutter_derivatives)
from .mounting import FAR_SIDES, MASS_FAR_SIDES, MOUNTING_NAMES, PAPER_MOUNTING, Mounting
from .parameters import (INERTIA_CONVENTIONS, AerodynamicParameters, AnchorParameters,
                         BridgeSection, DeckParameters, FlapParameters, default_anchor,
                         load_anchor, load_section)
from .plant import (WIND_DEGREE, PlantCoefficients,
                    frequency_response_exact, linearize, open_loop_model, plant_coefficients,
                    state_matrix, state_matrix_coefficients, stiffness_with_rack_springs)
from .rational_fit import RogerFit, fit_roger
from .structure import degrees_of_freedom, mass_matrix, stiffness_matrix
from .tabulated_aero import HYBRID_ASSUMPTION, TabulatedDeckLoads, tabulated_deck_loads
from .theodorsen import (QUARTIC_DENOMINATOR, QUARTIC_NUMERATOR, quartic_realization,
                         theodorsen, theodorsen_quartic)
from .tmd import (TMD_FLAPS, tmd_critical_speed, tmd_divergence_speed, tmd_flutter_point_exact,
                  tmd_model, tmd_state_matrix, tmd_state_matrix_coefficients)
from .thin_aerofoil import TFunctions, YFunctions, t_functions, y_functions
from .gust import GustLoadFit, fit_gust_loads, gust_loads, sears, section_gust_loads
from .turbulence import ShapingFilter, TurbulenceParameters, shaping_filter, von_karman_spectrum

__all__ = [
    "AeroCoefficients", "aero_coefficients", "aero_matrix",
    "CriticalSpeedNotFoundError", "FlutterPoint", "UnstableAtLowerSpeedError",
    "divergence_speed", "eigenvalues_vs_wind",
    "first_unstable_speed", "flutter_point", "flutter_point_exact", "flutter_search_upper",
    "is_stable", "track_eigenvalues",
    "NetworkAdmittance", "closed_loop_critical_speed_exact", "closed_loop_poles",
    "closed_loop_sensitivity_peak", "closed_loop_stiffness", "ControlledSection",
    "InvalidFlutterDerivativesError", "InvalidParameterError", "ModelError", "OutsideTableError",
    "deck_path", "load_deck", "load_deck_anchor", "shipped_decks",
    "FlutterDerivativeTable", "flat_plate_derivatives", "flat_plate_table",
    "read_flutter_derivatives",
    "FAR_SIDES", "MASS_FAR_SIDES", "MOUNTING_NAMES", "PAPER_MOUNTING", "Mounting",
    "INERTIA_CONVENTIONS", "AerodynamicParameters", "AnchorParameters", "BridgeSection",
    "DeckParameters", "FlapParameters", "default_anchor", "load_anchor", "load_section",
    "DEFAULT_PINION_RADIUS", "frequency_response_exact", "linearize",
    "WIND_DEGREE", "PlantCoefficients", "open_loop_model", "plant_coefficients",
    "state_matrix_coefficients", "state_matrix", "stiffness_with_rack_springs",
    "RogerFit", "fit_roger",
    "degrees_of_freedom", "mass_matrix", "stiffness_matrix",
    "HYBRID_ASSUMPTION", "TabulatedDeckLoads", "tabulated_deck_loads",
    "QUARTIC_DENOMINATOR", "QUARTIC_NUMERATOR", "quartic_realization", "theodorsen",
    "theodorsen_quartic",
    "TMD_FLAPS", "tmd_critical_speed", "tmd_divergence_speed", "tmd_flutter_point_exact",
    "tmd_model", "tmd_state_matrix", "tmd_state_matrix_coefficients",
    "TFunctions", "YFunctions", "t_functions", "y_functions",
    "GustLoadFit", "fit_gust_loads", "gust_loads", "sears", "section_gust_loads",
    "ShapingFilter", "TurbulenceParameters", "shaping_filter", "von_karman_spectrum",
]
