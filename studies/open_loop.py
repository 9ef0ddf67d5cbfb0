"""Open-loop study: flutter and divergence of the uncontrolled section (paper Fig. 6).

    python -m studies.open_loop [--deck NAME|FILE] --out DIR

writes DIR/result.json (studies.records.OpenLoopResult, its JSON Schema in DIR/schema.json)
with two objects, ``bare_deck`` (flaps absent) and ``free_flaps`` (flaps present, no
controller), each with ``flutter_speed`` [m/s], ``flutter_frequency`` [rad/s],
``divergence_speed`` [m/s] (quartic C), ``flutter_speed_exact`` and
``divergence_speed_exact`` (exact C(k)), and ``flutter_speed_agreement`` (their flutter speeds'
relative difference), and their root loci; DIR/root_locus.png (wind 30 -> 80 m/s) and
DIR/meta.json.

On a deck with a flutter-derivative table (``[aerodynamics]``, `models.tabulated_aero`) the
deck's own loads are the table's: ``flutter_speed`` is then the state space's (the rational
fit), ``flutter_speed_exact`` the frequency-domain determinant iteration with the tabulated
derivatives (structural damping included), and ``aerodynamics`` states the hybrid model's
assumption, the fit and its error, and the reduced velocity of each flutter point.
"""

from __future__ import annotations

import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from models import (BridgeSection, ControlledSection, divergence_speed, eigenvalues_vs_wind,
                    flutter_point_exact, flutter_search_upper, theodorsen, theodorsen_quartic)
from models.plant import aeroelastic_model
from models.tabulated_aero import HYBRID_ASSUMPTION

from .common import add_deck_argument, base_parser, cli, configure_logging, write_study
from .designs import base_section, open_loop_flutter
from .records import (CriticalSpeeds, FlutterReducedVelocity, Locus, OpenLoopResult,
                      TabulatedAerodynamics)

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Config:
    """Every knob of the study; defaults reproduce the paper's Fig. 6 set-up.

    deck_file : optional shipped deck name or TOML file (models.load_deck); None = Akashi-Kaikyo
        defaults.
    locus_start, locus_stop, locus_step : the root-locus sweep [m/s] (Fig. 6: 30 -> 80).
    search_upper : end of the flutter search [m/s] (the exact crossing test,
        studies.designs.open_loop_flutter, from 1 m/s); None: twice each configuration's
        static divergence speed (models.flutter_search_upper), so that the end follows
        from the deck.
    """

    deck_file: str | None = None
    locus_start: float = 30.0
    locus_stop: float = 80.0
    locus_step: float = 0.25
    search_upper: float | None = None
    fit_points: int = 4001

    def section(self) -> BridgeSection:
        return base_section(self.deck_file)


def quick_config(deck_file: str | None = None) -> Config:
    """A reduced run for CI and tests: a 1 m/s root-locus step."""
    return Config(deck_file=deck_file, locus_step=1.0)


def critical_speeds(section: BridgeSection, cfg: Config) -> CriticalSpeeds:
    """Flutter (quartic and exact C) and divergence (C(0) of either) of `section`; the
    flutter fields None when no oscillatory mode becomes unstable up to the sweep's end."""
    upper = (flutter_search_upper(section) if cfg.search_upper is None
             else float(cfg.search_upper))
    statics = {"divergence_speed": float(divergence_speed(ControlledSection(section),
                                                          approximation="quartic")),
               "divergence_speed_exact": float(divergence_speed(ControlledSection(section),
                                                                approximation="exact")),
               "flutter_searched_up_to": float(upper)}
    quartic = open_loop_flutter(section, upper=upper)
    if quartic is None:
        logger.info("no flutter up to %.4g m/s", upper)
        return CriticalSpeeds(flutter_speed=None, flutter_frequency=None,
                              flutter_speed_exact=None, flutter_frequency_exact=None,
                              flutter_speed_agreement=None, **statics)
    exact = flutter_point_exact(section, initial=quartic)
    return CriticalSpeeds(
        flutter_speed=float(quartic.speed), flutter_frequency=float(quartic.frequency),
        flutter_speed_exact=float(exact.speed), flutter_frequency_exact=float(exact.frequency),
        flutter_speed_agreement=float(abs(quartic.speed / exact.speed - 1.0)), **statics)


def tabulated_aerodynamics(section: BridgeSection, bare: CriticalSpeeds,
                           flaps: CriticalSpeeds) -> TabulatedAerodynamics | None:
    """The table, its fit and the flutter points' V_r on a deck with a table, else None."""
    loads = aeroelastic_model(ControlledSection(section)).deck_loads
    if loads is None:
        return None
    def reduced_velocity(speeds: CriticalSpeeds) -> float | None:
        if speeds.flutter_speed_exact is None:
            return None
        return float(loads.reduced_velocity(speeds.flutter_speed_exact,
                                            speeds.flutter_frequency_exact))

    return TabulatedAerodynamics(
        assumption=HYBRID_ASSUMPTION, source=str(loads.table.source),
        reduced_velocity_range=tuple(float(v) for v in loads.table.reduced_velocity_range),
        lag_terms=int(loads.lag_terms), lags=tuple(loads.fit.lags.tolist()),
        fit_error=float(loads.fit_error),
        fit_errors={name: float(v) for name, v in loads.fit_errors.items()},
        flutter_reduced_velocity=FlutterReducedVelocity(bare_deck=reduced_velocity(bare),
                                                        free_flaps=reduced_velocity(flaps)))


def run(cfg: Config) -> OpenLoopResult:
    """Critical speeds and root loci of the bare deck and of the deck with free flaps."""
    section = cfg.section()
    bare = section.without_flaps()
    speeds = np.arange(cfg.locus_start, cfg.locus_stop + 0.5 * cfg.locus_step, cfg.locus_step)
    logger.info("bare deck")
    bare_speeds = critical_speeds(bare, cfg)
    logger.info("free flaps")
    flap_speeds = critical_speeds(section, cfg)
    k = np.logspace(-2, np.log10(5.0), cfg.fit_points)
    fit_error = float(np.max(np.abs(theodorsen(k) - theodorsen_quartic(k))))
    return OpenLoopResult(section=section, quartic_fit_error=fit_error,
                          bare_deck=bare_speeds, free_flaps=flap_speeds,
                          bare_deck_locus=Locus.of(speeds, eigenvalues_vs_wind(bare, speeds)),
                          free_flaps_locus=Locus.of(speeds, eigenvalues_vs_wind(section, speeds)),
                          aerodynamics=tabulated_aerodynamics(section, bare_speeds, flap_speeds))


def plot(result: OpenLoopResult, out: Path) -> list[Path]:
    """Root loci like the paper's Fig. 6: low-speed ends diamonds, high-speed ends hexagons."""
    import matplotlib.pyplot as plt

    from .figures import draw_root_locus

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    draw_root_locus(axes[0], result.bare_deck_locus.speeds, result.bare_deck_locus.eigenvalues(),
                    "bare deck")
    draw_root_locus(axes[1], result.free_flaps_locus.speeds,
                    result.free_flaps_locus.eigenvalues(),
                    "deck with free flaps (structural modes)", xlim=(-0.6, 0.3),
                    ylim=(-1.0, 1.6))
    bare = result.bare_deck
    flutter = (f"flutter {bare.flutter_speed:.2f} m/s" if bare.flutter_speed is not None
               else f"no flutter up to {bare.flutter_searched_up_to:.4g} m/s")
    figure.suptitle(f"Open-loop root loci ({flutter}, divergence "
                    f"{bare.divergence_speed:.2f} m/s, bare deck)")
    figure.tight_layout()
    path = Path(out) / "root_locus.png"
    figure.savefig(path, dpi=130)
    plt.close(figure)
    return [path]


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    add_deck_argument(parser)
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    cfg = quick_config(args.deck) if args.quick else Config(deck_file=args.deck)
    start = time.perf_counter()
    result = run(cfg)
    write_study(args.out, result, lambda d: plot(result, d), cfg,
                wall_time=time.perf_counter() - start)
    print(f"max |C - C_quartic| on k in [0.01, 5]: {result.quartic_fit_error:.5f}")
    tabulated = result.aerodynamics
    if tabulated is not None:
        print(f"{tabulated.assumption}.\ntable {tabulated.source}: V_r "
              f"{tabulated.reduced_velocity_range[0]:g}..{tabulated.reduced_velocity_range[1]:g}"
              f"; Roger fit with {tabulated.lag_terms} lag"
              f"{'s' if tabulated.lag_terms != 1 else ''}, error {tabulated.fit_error:.2e} of "
              f"each derivative's scale")
    exact = "frequency domain, table" if tabulated is not None else "exact C"
    for name in ("bare_deck", "free_flaps"):
        speeds = getattr(result, name)
        if speeds.flutter_speed is None:
            print(f"{name}: no flutter up to {speeds.flutter_searched_up_to:.4g} m/s, "
                  f"divergence {speeds.divergence_speed:.3f} m/s (exact C: "
                  f"{speeds.divergence_speed_exact:.3f} m/s)")
            continue
        print(f"{name}: flutter {speeds.flutter_speed:.3f} m/s at "
              f"{speeds.flutter_frequency:.4f} rad/s ({exact}: {speeds.flutter_speed_exact:.3f}"
              f" m/s at {speeds.flutter_frequency_exact:.4f} rad/s, agreement "
              f"{speeds.flutter_speed_agreement:.1e}), divergence {speeds.divergence_speed:.3f} "
              f"m/s (exact C: {speeds.divergence_speed_exact:.3f} m/s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
