"""The studies' results as typed records (pydantic v2): one module per study, the shared
parts beside them, and their one JSON form.

Every record is frozen and strict and refuses unknown keys; its fields' descriptions carry
the units and meanings, and ``model_json_schema()`` gives the JSON Schema that each study
writes beside its result.json (studies.records.io). The JSON policy is in
studies.records.base.
"""

from .base import Compensator, Finite, FloatOrInf, Record, Section
from .baseline import BaselineResult, BaselineVariant, Fig7Elements, PaperFigures
from .buffeting import (RMS_FIELDS, BuffetingDesign, BuffetingResult, BuffetingTolerance,
                        ComparisonRow, DesignSpectra, HeavePitch, HeavePitchInterval, RmsTable,
                        SimulatedDesign, Simulation, Spectra, Turbulence)
from .certificate import CertificateSummary, ChannelCertificate, Diagnostics
from .cost import Case, Comparison, CostConfig, CostResult, CriticalCase, PhaseOneCase, Profile
from .design import (DesignEntry, DesignOrFailure, DesignStudyResult, DesignVariant,
                     DivergenceRow, Feasibility, GeometryTable, LocalOptimum, Refinement,
                     SpeedRefinement, SpringRow, SpringSummary, TableRow, VariantFailure,
                     local_optima_of)
from .evaluation import (DIVERGENCE_FREQUENCY, ContinuousIndex, CriticalKind, CriticalPoint,
                         Evaluation, ExactTheodorsen, Reverse, SpeedNorm, critical_kind)
from .frontier import (FrontierResult, FrontierRow, PaperCouplingFrontier,
                       QuarticSpringRow, TopSpeedSearch)
from .io import (RESULT_FILE, SCHEMA_FILE, TABLE_FILE, read_result, schema_of, write_result,
                 write_schema)
from .main_job_cost import MainJobCostResult, PartCost
from .main_job_time import Machine, MainJobRun, MainJobTimeResult
from .mounting import (AnchorTuning, FlapMounting, MassMotion, MountingResult, MountingRow,
                       RoundedDesign, TmdRow, TuningCandidate, TuningGrid)
from .network import (ELEMENT_UNITS, Alternative, DesignNetwork, ElementCounts, ElementPart,
                      GraphBody, GraphEdge, GraphPart, LargestValues, NetworkPart, NotRealised,
                      PerChannel, Realised, SeriesParallel, largest_values)
from .open_loop import (CriticalSpeeds, FlutterReducedVelocity, OpenLoopResult,
                        TabulatedAerodynamics)
from .robustness import (AddedPlant, BracketRow, DesignNorms, GuaranteedMargins, MarginRow,
                         MonteCarloDesign, MonteCarloSummary, OrderRow, Quantiles,
                         RobustDesign, RobustnessResult, Spread, WorstDiskMargin)
from .shared import (Conventions, Curves, Geometry, Inertia, Locus, MountingName,
                     SupportShares, VariantKey, VariantKind)
from .top_speed import LimitedBy, TopSpeedLimit, TopSpeedTrial

#: Each study's result type, by the folder the main job writes it into.
RESULT_TYPES = {"open_loop": OpenLoopResult, "baseline": BaselineResult,
                "first_order": DesignStudyResult, "second_order": DesignStudyResult,
                "cost": CostResult, "frontier": FrontierResult, "buffeting": BuffetingResult,
                "limits": RobustnessResult, "robustness": RobustnessResult,
                "mounting": MountingResult}

__all__ = [
    "Record", "Finite", "FloatOrInf", "Compensator", "Section",
    "Inertia", "MountingName", "Conventions", "Geometry", "SupportShares", "Curves",
    "Locus", "VariantKind", "VariantKey",
    "ChannelCertificate", "CertificateSummary", "Diagnostics",
    "ElementCounts", "LargestValues", "ElementPart", "SeriesParallel", "GraphEdge",
    "GraphBody", "GraphPart", "NetworkPart", "Alternative", "Realised", "NotRealised",
    "ELEMENT_UNITS", "PerChannel", "DesignNetwork", "largest_values",
    "CriticalKind", "DIVERGENCE_FREQUENCY", "critical_kind", "CriticalPoint", "SpeedNorm",
    "Reverse", "ExactTheodorsen", "ContinuousIndex", "Evaluation",
    "LocalOptimum", "local_optima_of", "Refinement", "SpeedRefinement", "SpringRow",
    "DivergenceRow", "Feasibility",
    "SpringSummary", "DesignEntry", "VariantFailure", "DesignOrFailure", "DesignVariant",
    "TableRow", "GeometryTable", "DesignStudyResult",
    "PaperFigures", "Fig7Elements", "BaselineVariant", "BaselineResult",
    "TopSpeedSearch", "FrontierRow", "QuarticSpringRow",
    "PaperCouplingFrontier", "FrontierResult", "TopSpeedTrial", "LimitedBy", "TopSpeedLimit",
    "RMS_FIELDS", "RmsTable", "BuffetingDesign", "Turbulence", "HeavePitch",
    "HeavePitchInterval", "DesignSpectra",
    "Spectra", "SimulatedDesign", "Simulation", "ComparisonRow", "BuffetingTolerance",
    "BuffetingResult",
    "BracketRow", "DesignNorms", "OrderRow", "GuaranteedMargins", "WorstDiskMargin",
    "MarginRow", "Quantiles", "Spread", "MonteCarloDesign", "MonteCarloSummary",
    "AddedPlant", "RobustDesign", "RobustnessResult",
    "CriticalSpeeds", "FlutterReducedVelocity", "TabulatedAerodynamics", "OpenLoopResult",
    "CostConfig", "Case", "Profile", "Comparison", "PhaseOneCase", "CriticalCase", "CostResult",
    "PartCost", "MainJobCostResult", "Machine", "MainJobRun", "MainJobTimeResult",
    "FlapMounting", "AnchorTuning", "MassMotion", "RoundedDesign", "MountingRow", "TmdRow", "TuningGrid",
    "TuningCandidate",
    "MountingResult",
    "RESULT_TYPES", "RESULT_FILE", "SCHEMA_FILE", "TABLE_FILE", "schema_of", "write_schema",
    "write_result", "read_result",
]
