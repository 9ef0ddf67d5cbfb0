"""Our symmetric passive designs with the geometry searched: the engine of first_order/second_order.

For each bound on the pinion radius r, `synth.search_geometry` runs the convex-concave loop
(`synth.synthesize`) on a grid of (flap chord, r <= bound), both flaps with the same chord,
under the paper's constraints: closed loop stable at every U_i, Y positive real (certified),
chord in (0, 2] m. `synth.refine_geometry` then refines each bound's best grid point in
chord and r to 1 mm (or shows the optimum on a bound: r on its bound, the chord on its lower
limit, where the open-loop divergence speed reaches max U_i, since no network with finite
Y(0) can move divergence); the refinements of the bounds run in parallel. The refined design
per bound is evaluated like the paper's (studies.designs):
index by exact norms, closed-loop critical speed, wind from the other side, exact C(k). At the
headline geometry the study also designs independent compensators (Y_l != Y_t) and repeats the
design under the other conventions of errata E3/E4.

With a speed margin M (``--speed-margin M``, Config.speed_margin; 0 by default, as in the
paper) every design must also be stable up to U_m = (1 + M) max U_i: the plant at U_m joins
every synthesis's plant set (grid, refinement, variants with springs), while the index that
is reported stays the one over the U_i; each design's closed-loop critical speed is then
checked against U_m (a warning in its entry when it falls short). Without springs the chord
alone sets divergence, so a margin whose U_m no chord up to 2 m can reach is rejected before
any design (InfeasibleSpecificationError; on the paper's deck only margins below about
0.18 % are feasible): springs to ground raise divergence, and `python -m studies.frontier`
shows the margins they make possible.

Every solved grid point is written atomically to DIR/points (studies.common.PointStore), so an
interrupted run resumes from what it saved and ends with the same result.

The study's parts, one concern per module, each importing only those above it:
`config` (Config, quick_config and the checks of the speeds and the speed margin),
`search` (the plants of a geometry, the saved points, the grid search, the refinement and
the static feasibility evidence), `networks` (the realised network of a design, its drawings
and per-device values), `entry` (the records a synthesis becomes), `springs` (the designs
with springs to ground and their top-speed search), `variants` (the headline's variants) and
`study` (`run`, `plot` and the CLI). Every name of ``__all__`` is importable from here.
"""

from .config import (Config, design_speeds_of, largest_divergence, margin_speed_of,
                     meets_speed_margin, quick_config)
from .networks import (CHANNELS, network_anchor, network_designs, network_drawings,
                       network_form, network_per_device, network_record, plot_networks)
from .search import POINT_SCHEMA, chord_lower_limit, make_plants
from .springs import spring_variant
from .study import main, paper_index, plot, run, seeds_from, tool_failures
from .variants import SPEED_REFINED_RTOL, SPRING_VARIANTS, speed_refined_key

__all__ = ["Config", "run", "plot", "main", "make_plants", "quick_config", "seeds_from",
           "tool_failures", "paper_index", "POINT_SCHEMA", "chord_lower_limit",
           "margin_speed_of", "design_speeds_of", "largest_divergence", "meets_speed_margin",
           "CHANNELS", "network_record", "network_per_device", "network_anchor",
           "network_designs", "network_drawings", "network_form", "plot_networks",
           "spring_variant", "SPRING_VARIANTS", "speed_refined_key", "SPEED_REFINED_RTOL"]
