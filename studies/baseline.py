"""The paper's first-order lag design evaluated on our model (paper Section 4, Figs. 7-8).

    python -m studies.baseline --out DIR [--quick] [-v]

Y(s) = k (s + z0)/(s + p0) on both flaps, k = 20936.0141 N s/m per metre of span, z0 = 1.2639 rad/s,
p0 = 0.2687 rad/s, r = 0.4868 m, both flap chords 1.5579 m. DIR/result.json
(studies.records.BaselineResult, its JSON Schema in DIR/schema.json) holds the
``evaluation`` (``index``: max_i ||(I + G_i)^-1||_inf over U_i = 4, 9, ..., 69 m/s, exact
norms; ``per_speed_norm``; ``critical``), ``fig7_elements`` (Fig. 7: ``D1``, ``K1``,
``D2``, per metre of span), ``network`` (the same network as synth realises it, with its
element count and largest values: studies.passive_design.network_record), the conventions
used, and ``variants``: the same design under the other conventions of errata E3/E4.
"""

from __future__ import annotations

import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from synth import PassiveCompensator, sensitivity_response

from .common import base_parser, cli, configure_logging, write_study
from .designs import (PAPER_DESIGN, PAPER_SPEEDS, Conventions, base_section,
                      closed_loop_locus, design_mounting, design_section, evaluate,
                      first_order_network, lag_compensator, plant_family)
from .figures import plot_root_locus, plot_sensitivity
from .passive_design import network_anchor, network_record, plot_networks
from .records import (BaselineResult, BaselineVariant, Curves, Locus, PaperFigures,
                      VariantKey)

logger = logging.getLogger(__name__)

VARIANTS = (Conventions("physical", "paper"), Conventions("paper", "ground"),
            Conventions("physical", "ground"))

#: The paper's closed-loop critical speed of its design [m/s] (Section 4: 70 m/s).
PAPER_CRITICAL_SPEED = 70.0


@dataclass(frozen=True)
class Config:
    """The paper's design (Section 4) and the evaluation set-up."""

    deck_file: str | None = None
    k: float = PAPER_DESIGN["k"]
    z0: float = PAPER_DESIGN["z0"]
    p0: float = PAPER_DESIGN["p0"]
    pinion_radius: float = PAPER_DESIGN["pinion_radius"]
    flap_chord: float = PAPER_DESIGN["flap_chord"]
    speeds: tuple = PAPER_SPEEDS
    locus_speeds: tuple = tuple(np.arange(5.0, 70.01, 0.5))  # Fig. 8: 5 -> 70 m/s
    exact: bool = True
    variants: bool = True

    def compensator(self) -> PassiveCompensator:
        return lag_compensator(self.k, self.z0, self.p0)


def quick_config(deck_file: str | None = None) -> Config:
    """A reduced run for CI and tests: no exact-C or convention variants, a coarse locus."""
    return Config(deck_file=deck_file, exact=False, variants=False,
                  locus_speeds=tuple(np.arange(5.0, 70.01, 5.0)))


def run(cfg: Config) -> BaselineResult:
    """Evaluate the paper's design."""
    base = base_section(cfg.deck_file)
    comp = cfg.compensator()
    conventions = Conventions()
    section = design_section(base, cfg.flap_chord, conventions)
    mounting = design_mounting(conventions, section, cfg.deck_file)
    evaluation = evaluate(section, comp, cfg.pinion_radius, mounting,
                          speeds=cfg.speeds, exact=cfg.exact)
    omega = np.logspace(-2, 2, 600)
    plants = plant_family(section, cfg.speeds, cfg.pinion_radius, mounting)
    sigma = sensitivity_response(plants, comp, omega)
    locus = closed_loop_locus(section, comp, cfg.pinion_radius, mounting, cfg.locus_speeds)
    variants = []
    if cfg.variants:
        for variant in VARIANTS:
            logger.info("variant %s", variant)
            other = design_section(base, cfg.flap_chord, variant)
            variants.append(BaselineVariant(
                key=VariantKey(kind="conventions", conventions=variant),
                evaluation=evaluate(other, comp, cfg.pinion_radius,
                                    design_mounting(variant, other, cfg.deck_file),
                                    speeds=cfg.speeds, exact=cfg.exact)))
    return BaselineResult(
        paper=PaperFigures(index=PAPER_DESIGN["index"], critical_speed=PAPER_CRITICAL_SPEED),
        compensator=comp, pinion_radius=float(cfg.pinion_radius),
        flap_chord=float(cfg.flap_chord), conventions=conventions, evaluation=evaluation,
        fig7_elements=first_order_network(cfg.k, cfg.z0, cfg.p0),
        network=network_record(comp),
        sensitivity=Curves(omega=tuple(omega.tolist()),
                           sigma=tuple(tuple(row) for row in sigma.tolist())),
        locus=Locus.of(cfg.locus_speeds, locus), variants=tuple(variants))


def plot(result: BaselineResult, out: Path) -> list[Path]:
    """Closed-loop root locus (Fig. 8), sigma_max(S) versus frequency for every U_i, and the
    network (Fig. 7) drawn into networks/baseline.png."""
    out = Path(out)
    paths = [plot_root_locus(result.locus.speeds, result.locus.eigenvalues(),
                             "Closed loop, paper's design (Fig. 8)",
                             out / "closed_loop_root_locus.png")]
    paths.append(plot_sensitivity(result.sensitivity, result.evaluation.per_speed_norm,
                                  f"Paper's design: index {result.index:.4f}",
                                  out / "sensitivity.png"))
    paths += plot_networks([("baseline", "Paper's design (Fig. 7)", result.network,
                             network_anchor(result.conventions))], out)
    return paths


@cli
def main(argv=None) -> int:
    args = base_parser(__doc__.splitlines()[0]).parse_args(argv)
    configure_logging(args.verbose)
    cfg = quick_config() if args.quick else Config()
    start = time.perf_counter()
    result = run(cfg)
    write_study(args.out, result, lambda d: plot(result, d), cfg,
                wall_time=time.perf_counter() - start)
    critical = result.evaluation.critical
    print(f"paper's design on our model: index {result.index:.4f} (paper 1.4937, "
          f"{100 * result.index_relative_to_paper:+.2f}%), stable on U_i: "
          f"{result.evaluation.stable}, "
          "closed-loop critical speed "
          + (f"none up to {critical.searched_up_to:.4g} m/s" if critical.speed is None
             else f"{critical.speed:.3f} m/s"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
