"""Buffeting study: the response of the deck to vertical turbulence, flaps free and with networks.

    python -m studies.buffeting --out DIR [--deck NAME|FILE] [--intensity I] [--length-scale L]
                                [--speeds LIST] [--designs RESULT.json ...] [--quick] [-v]

Configurations: the open loop (flaps free, no networks), the paper's lag design (paper
conventions: inertia "paper", mounting "paper", chord 1.5579 m, r = 0.4868 m), and the headline
design of every design-study result.json given (its own chord, r and conventions). A deck
without flaps has the open loop only. Wind speeds: by default 5, 10, ... m/s below the highest
critical speed; each configuration is null at and above its own. Per metre of span, the gust
fully correlated along the span (models.buffeting says what a coherence would change).

Writes DIR/result.json (studies.records.BuffetingResult: ``wind_speeds``, ``designs`` with
``name``, ``critical_speed``, ``rms``; ``turbulence``; and the spectra, simulation, comparison
table and stated tolerance), its JSON Schema DIR/schema.json, DIR/rms.png, DIR/spectra.png,
DIR/simulation.png, DIR/meta.json.
"""
from __future__ import annotations

import dataclasses
import logging
import math
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from models import (PAPER_MOUNTING, BridgeSection, ControlledSection, CriticalSpeedNotFoundError,
                    InvalidParameterError, Mounting, divergence_speed, flutter_point_exact,
                    flutter_search_upper)
from models.buffeting import (buffeting_frequency_response, buffeting_rms_exact,
                              buffeting_rms_rational, buffeting_state_space,
                              simulate_buffeting)
from models.turbulence import TurbulenceParameters, von_karman_spectrum

from .common import (add_deck_argument, add_speeds_argument, base_parser, cli, configure_logging,
                     write_study)
from .designs import (PAPER_DESIGN, base_section, closed_loop_critical_speed, design_mounting,
                      design_section, lag_compensator, network_admittance, open_loop_flutter)
from .records import (RMS_FIELDS, BuffetingDesign, BuffetingResult, BuffetingTolerance,
                      ComparisonRow, Conventions, DesignSpectra, DesignStudyResult, HeavePitch,
                      HeavePitchInterval, RmsTable, SimulatedDesign, Simulation, Spectra,
                      Turbulence, read_result)

logger = logging.getLogger(__name__)

#: Stated agreement of the rational (quartic C, fitted gust loads, shaping filter; Lyapunov)
#: and exact RMS: every output of a loop with networks within 2%; the open loop's heave and
#: pitch within 2%, its free-flap angles within 15% (their 30 rad/s modes have damping ratios
#: ~1e-5, all aerodynamic, set by C(k) at k ~ 10 where the quartic is off by ~10%).
RATIONAL_RTOL = 0.02
FREE_FLAP_RTOL = 0.15

#: Confidence level of the simulation's sample-RMS intervals (`sample_rms_interval`).
CONFIDENCE = 0.95

#: The simulated outputs that get a sample RMS: (name, row of the coordinates' outputs).
SIMULATED = (("heave", 0), ("pitch", 1))


@dataclass(frozen=True)
class Config:
    """Every knob of the study (defaults: the issue's set-up).

    deck_file: deck name or file (None: Akashi-Kaikyo); intensity, length_scale: von Karman I_w [-]
    and L_w [m] (models.turbulence defaults); speeds: None = 5, 10, ... below the highest
    critical speed; designs: design-study result.json paths; spectra_speed, simulation_speed
    [m/s]; duration, time_step [s] and seed of the simulation (its sample RMS are known to
    within `sample_rms_interval`, which narrows as 1/sqrt(duration)); sample_interval [s]
    of the stored histories; speed_step [m/s] of the default speeds.
    """

    deck_file: str | None = None
    intensity: float = TurbulenceParameters().intensity
    length_scale: float = TurbulenceParameters().length_scale
    speeds: tuple | None = None
    designs: tuple = ()
    spectra_speed: float = 40.0
    simulation_speed: float = 45.0
    duration: float = 600.0
    time_step: float = 0.02
    seed: int = 20261215
    sample_interval: float = 0.2
    speed_step: float = 5.0
    comparison_speeds: tuple = (30.0, 40.0)

    def turbulence(self) -> TurbulenceParameters:
        return TurbulenceParameters(self.intensity, self.length_scale)


def quick_config(deck_file: str | None = None, designs: tuple = ()) -> Config:
    """A reduced run: speeds 10, 30, 40, 50 m/s (those below each critical speed), 120 s."""
    return Config(deck_file=deck_file, designs=tuple(designs), speeds=(10.0, 30.0, 40.0, 50.0),
                  duration=120.0)


#: Record length [s] of the main job's simulation (`reduced_config`). At 45 m/s the heave
#: of the open loop and of the designs has a correlation time (`sample_rms_interval`) of
#: about 5 s, so a record of T s gives 95% intervals of about +-1.96 sqrt(5 / (2 T)): +-28%
#: for 120 s, which cannot tell the open loop's 1.31 m (Lyapunov) from the designs' 1.08 m;
#: +-5% for 3600 s, which keeps the intervals apart.
REDUCED_DURATION = 3600.0

#: Time step [s] of the main job's simulation. Each step is exact (the Van Loan
#: discretisation of models.buffeting.simulate_buffeting) for any step, so the step only
#: sets the sampling: 0.1 s is far below the 6-15 s periods of heave and pitch and the ~5 s
#: correlation time, so the mean square of the samples varies as the record's would, at a
#: fifth of the study's 0.02 s steps (about 0.3 s per configuration for 3600 s).
REDUCED_TIME_STEP = 0.1


def reduced_config(deck_file: str | None = None, designs: tuple = ()) -> Config:
    """The main job's section: 30, 40, 50 m/s and a REDUCED_DURATION record at 45 m/s in
    steps of REDUCED_TIME_STEP (stored every 1 s: enough to draw heave and pitch)."""
    return Config(deck_file=deck_file, designs=tuple(designs), speeds=(30.0, 40.0, 50.0),
                  duration=REDUCED_DURATION, time_step=REDUCED_TIME_STEP, sample_interval=1.0)


@dataclass(frozen=True)
class _Setup:
    name: str
    section: BridgeSection
    network: object
    pinion_radius: float | None
    conventions: Conventions
    mounting: Mounting
    flap_chord: float
    critical_speed: float | None


def _lower(*speeds):
    found = [s for s in speeds if s is not None and math.isfinite(s)]
    return min(found) if found else None


def _open_loop_critical(section: BridgeSection) -> float | None:
    quartic = open_loop_flutter(section, upper=flutter_search_upper(section))
    flutter = None
    if quartic is not None:
        flutter = _lower(quartic.speed, flutter_point_exact(section, initial=quartic).speed)
    divergence = []
    for approximation in ("quartic", "exact"):
        try:
            divergence.append(divergence_speed(ControlledSection(section),
                                               approximation=approximation))
        except CriticalSpeedNotFoundError:
            pass
    return _lower(flutter, *divergence)


def _headline_setup(name: str, entry, base: BridgeSection, deck_file: str | None) -> _Setup:
    """A design study's headline design (a DesignEntry) as a configuration of the study."""
    section = design_section(base, entry.flap_chord, entry.conventions)
    mounting = design_mounting(entry.conventions, section, deck_file)
    exact = entry.evaluation.exact_theodorsen
    critical = _lower(entry.evaluation.critical.speed,
                      None if exact is None else exact.critical.speed)
    order = len(entry.compensator.den[0]) - 1
    return _Setup(f"{name}: order {order}, r = {entry.pinion_radius:g} m", section,
                  network_admittance(entry.compensator), entry.pinion_radius,
                  entry.conventions, mounting, entry.flap_chord, critical)


def _configurations(cfg: Config, headlines=()) -> list[_Setup]:
    base = base_section(cfg.deck_file)
    setups = [_Setup("open loop (flaps free)", base, None, None, Conventions(), PAPER_MOUNTING,
                     base.flaps.leading_edge_chord if base.has_le_flap else 0.0,
                     _open_loop_critical(base))]
    if not (base.has_le_flap or base.has_te_flap):
        if cfg.designs:
            logger.warning("the deck has no flaps: the designs %s are skipped", cfg.designs)
        return setups
    paper = Conventions(inertia="paper", mounting="paper")
    section = design_section(base, PAPER_DESIGN["flap_chord"], paper)
    comp = lag_compensator()
    point = closed_loop_critical_speed(section, comp, PAPER_DESIGN["pinion_radius"],
                                       PAPER_MOUNTING)
    setups.append(_Setup("paper's lag design", section, network_admittance(comp),
                         PAPER_DESIGN["pinion_radius"], paper, PAPER_MOUNTING,
                         PAPER_DESIGN["flap_chord"], None if point is None else point.speed))
    for path in cfg.designs:
        entry = read_result(DesignStudyResult, Path(path)).headline
        setups.append(_headline_setup(Path(path).parent.name or str(path), entry, base,
                                      cfg.deck_file))
    setups += [_headline_setup(name, entry, base, cfg.deck_file) for name, entry in headlines]
    return setups


def _speeds(cfg: Config, setups) -> tuple:
    criticals = [s.critical_speed for s in setups]
    top = math.inf if any(c is None for c in criticals) else max(criticals)
    if cfg.speeds is None:
        limit = top if math.isfinite(top) else 70.0
        count = int(math.ceil(limit / cfg.speed_step)) - 1
        return tuple(cfg.speed_step * (i + 1) for i in range(max(count, 1)))
    bad = [u for u in cfg.speeds if u >= top]
    if bad:
        raise InvalidParameterError(
            f"speeds: {bad} m/s at or above every configuration's critical speed (the highest "
            f"is {top:.3f} m/s); no stationary response exists there")
    return tuple(float(u) for u in cfg.speeds)


def _controlled(setup: _Setup) -> ControlledSection:
    """The section with its hardware; the bare section (the paper's mounting) without a
    network."""
    if setup.network is None:
        return ControlledSection(setup.section)
    return ControlledSection(setup.section, pinion_radius=setup.pinion_radius,
                             mounting=setup.mounting)


def _kwargs(setup: _Setup) -> dict:
    return {} if setup.network is None else {"network": setup.network}


def _stable(setup: _Setup, speed: float) -> bool:
    return setup.critical_speed is None or speed < setup.critical_speed


def _empty_table(count: int) -> dict:
    return {name: [None] * count for name in RMS_FIELDS}


def _table(columns: dict) -> RmsTable:
    """The RmsTable of per-field lists over the speeds (None where unstable)."""
    def entry(value):
        if value is None:
            return None
        if isinstance(value, (list, tuple)):
            return tuple(float(v) for v in value)
        return float(value)
    return RmsTable(**{name: tuple(entry(v) for v in values)
                       for name, values in columns.items()})


def _design(setup: _Setup, speeds, turbulence) -> BuffetingDesign:
    rms, rational = _empty_table(len(speeds)), _empty_table(len(speeds))
    deviation = []
    for i, speed in enumerate(speeds):
        if not _stable(setup, speed):
            deviation.append(None)
            continue
        exact = buffeting_rms_exact(_controlled(setup), speed, turbulence, **_kwargs(setup))
        approx = buffeting_rms_rational(_controlled(setup), speed, turbulence, **_kwargs(setup))
        for table, value in ((rms, exact), (rational, approx)):
            for name, v in value.to_json_dict().items():
                table[name][i] = v
        deviation.append(float(np.max(np.abs(approx.values() / exact.values() - 1.0))))
        logger.info("%s at %g m/s: heave %.4g m, pitch %.4g rad", setup.name, speed,
                    exact.heave, exact.pitch)
    ports = () if setup.network is None else ("le", "te")[:setup.network.n_channels]
    return BuffetingDesign(name=setup.name, critical_speed=_finite_or_none(setup.critical_speed),
                           conventions=setup.conventions, flap_chord=float(setup.flap_chord),
                           pinion_radius=(None if setup.pinion_radius is None
                                          else float(setup.pinion_radius)),
                           ports=ports, rms=_table(rms), rms_rational=_table(rational),
                           rational_deviation=tuple(deviation))


def _finite_or_none(value) -> float | None:
    return float(value) if value is not None and math.isfinite(value) else None


def _spectra(setups, speed: float, turbulence) -> Spectra | None:
    omega = np.geomspace(0.01, 60.0, 500)
    S = von_karman_spectrum(omega, speed, turbulence)
    designs = []
    for setup in setups:
        if not _stable(setup, speed):
            continue
        response = buffeting_frequency_response(_controlled(setup), speed, omega, **_kwargs(setup))
        q = response["coordinates"]
        designs.append(DesignSpectra(name=setup.name,
                                     heave=tuple((np.abs(q[:, 0]) ** 2 * S).tolist()),
                                     pitch=tuple((np.abs(q[:, 1]) ** 2 * S).tolist())))
    if not designs:
        return None
    return Spectra(wind_speed=float(speed), omega=tuple(omega.tolist()),
                   gust=tuple(S.tolist()), designs=tuple(designs))


def stationary_statistics(A, B, intensity: float, output) -> tuple[float, float]:
    """(sigma^2, T_c) of a scalar output y = c x of x' = A x + B n in its stationary state.

    Parameters
    ----------
    A, B : ndarray (N, N), (N, m)
        A stable state matrix and the noise input (models.buffeting.buffeting_state_space).
    intensity : float
        Two-sided intensity of the white noise n (pi there).
    output : ndarray (N,)
        The row c.

    Returns
    -------
    variance : float
        sigma^2 = c X c^T, X the Lyapunov covariance: A X + X A^T + intensity B B^T = 0.
    correlation_time : float
        T_c = int_{-inf}^{inf} R(tau)^2 dtau / sigma^4 [s], R the autocorrelation of y.

    Notes
    -----
    R(tau) = c e^{A |tau|} X c^T, so R(tau)^2 = c e^{A tau} v v^T e^{A^T tau} c^T with
    v = X c^T, and int_0^inf R^2 dtau = c M c^T where A M + M A^T + v v^T = 0. T_c sets
    how well a record of length T >> T_c knows sigma: for a stationary Gaussian process the
    sample mean square (1/T) int_0^T y^2 dt has variance (2/T) int R^2 dtau = 2 sigma^4
    T_c / T (Bendat and Piersol, Random Data, 4th ed., 2010, Sec. 8.2), so its RMS has
    standard deviation sigma sqrt(T_c / (2 T)) (to first order in it). The exact variance
    for a record of length T weights R^2 by (1 - |tau| / T) over |tau| < T, so this is an
    upper bound, close for T >> T_c.
    """
    c = np.asarray(output, dtype=float)
    X = solve_continuous_lyapunov(A, -intensity * B @ B.T)
    X = 0.5 * (X + X.T)
    variance = float(c @ X @ c)
    v = X @ c
    M = solve_continuous_lyapunov(A, -np.outer(v, v))
    return variance, float(2.0 * (c @ M @ c)) / variance ** 2


def sample_rms_interval(sample_rms: float, rms: float, correlation_time: float,
                        duration: float, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The interval [m or rad] that holds the sample RMS of a record of ``duration`` [s]
    with probability ``confidence``, centred on the ``sample_rms`` found: +- z sigma
    sqrt(T_c / (2 T)) (`stationary_statistics`), with sigma = ``rms`` the Lyapunov RMS of the
    same model and z the two-sided normal quantile. It contains ``rms`` itself with that
    probability, and two configurations whose intervals are apart are ranked by the record.
    """
    z = statistics.NormalDist().inv_cdf(0.5 + confidence / 2.0)
    half = z * rms * math.sqrt(correlation_time / (2.0 * duration))
    return sample_rms - half, sample_rms + half


def _simulation(setups, cfg: Config, turbulence) -> Simulation | None:
    speed = cfg.simulation_speed
    keep = max(1, int(round(cfg.sample_interval / cfg.time_step)))
    histories = []
    time_axis = None
    for setup in setups:
        if not _stable(setup, speed):
            continue
        run = simulate_buffeting(_controlled(setup), speed, turbulence, duration=cfg.duration,
                                 time_step=cfg.time_step, seed=cfg.seed, **_kwargs(setup))
        A, B, outputs, intensity = buffeting_state_space(_controlled(setup), speed, turbulence,
                                                         **_kwargs(setup))
        q = run["coordinates"]
        time_axis = run["time"][::keep]
        statistics_of = {key: {} for key in ("sample_rms", "sample_rms_interval",
                                             "lyapunov_rms", "correlation_time")}
        for name, row in SIMULATED:
            variance, correlation = stationary_statistics(A, B, intensity,
                                                          outputs["coordinates"][row])
            sample = float(np.sqrt(np.mean(q[:, row] ** 2)))
            statistics_of["sample_rms"][name] = sample
            statistics_of["sample_rms_interval"][name] = sample_rms_interval(
                sample, math.sqrt(variance), correlation, cfg.duration)
            statistics_of["lyapunov_rms"][name] = math.sqrt(variance)
            statistics_of["correlation_time"][name] = correlation
        histories.append(SimulatedDesign(
            name=setup.name, **{name: tuple(q[::keep, row].tolist()) for name, row in SIMULATED},
            sample_rms=HeavePitch(**statistics_of["sample_rms"]),
            sample_rms_interval=HeavePitchInterval(**statistics_of["sample_rms_interval"]),
            lyapunov_rms=HeavePitch(**statistics_of["lyapunov_rms"]),
            correlation_time=HeavePitch(**statistics_of["correlation_time"])))
    if not histories:
        return None
    return Simulation(wind_speed=float(speed), duration=float(cfg.duration),
                      time_step=float(cfg.time_step), seed=cfg.seed,
                      sample_interval=keep * cfg.time_step, confidence=CONFIDENCE,
                      time=tuple(time_axis.tolist()), designs=tuple(histories))


def _comparison(designs, speeds, cfg: Config) -> tuple:
    """Rows at 30, 40 m/s and the highest speed where every configuration is stable."""
    common = [u for i, u in enumerate(speeds) if all(d.rms.heave[i] is not None
                                                     for d in designs)]
    picks = sorted({u for u in cfg.comparison_speeds if u in speeds}
                   | ({max(common)} if common else set()))
    rows = []
    open_loop = designs[0]
    for u in picks:
        i = speeds.index(u)
        for d in designs[1:]:
            if d.rms.heave[i] is None:
                continue
            ref_h, ref_p = open_loop.rms.heave[i], open_loop.rms.pitch[i]
            rows.append(ComparisonRow(
                wind_speed=float(u), design=d.name,
                heave_ratio=None if ref_h is None else d.rms.heave[i] / ref_h,
                pitch_ratio=None if ref_p is None else d.rms.pitch[i] / ref_p,
                stroke=d.rms.stroke[i], network_force=d.rms.network_force[i],
                power=d.rms.power[i]))
    return tuple(rows)


def run(cfg: Config, *, headlines=()) -> BuffetingResult:
    """RMS (exact and rational), spectra, simulation and the comparison table.

    ``headlines``: (name, DesignEntry) pairs studied besides those of ``cfg.designs`` (the
    main job passes its design studies' headline designs without writing files first).
    """
    start = time.perf_counter()
    turbulence = cfg.turbulence()
    setups = _configurations(cfg, headlines)
    speeds = _speeds(cfg, setups)
    designs = tuple(_design(s, speeds, turbulence) for s in setups)
    base = setups[0].section
    return BuffetingResult(
        wind_speeds=speeds, designs=designs,
        turbulence=Turbulence(**turbulence.to_json_dict(),
                              spanwise="fully correlated along the span (per metre of span)"),
        deck=base, spectra=_spectra(setups, cfg.spectra_speed, turbulence),
        simulation=_simulation(setups, cfg, turbulence),
        comparison=_comparison(designs, list(speeds), cfg),
        tolerance=BuffetingTolerance(networks=RATIONAL_RTOL,
                                     open_loop_heave_pitch=RATIONAL_RTOL,
                                     open_loop_free_flaps=FREE_FLAP_RTOL),
        wall_time=time.perf_counter() - start)


def check_agreement(result: BuffetingResult) -> list[str]:
    """Where the rational RMS leave the stated tolerance (empty when every one agrees)."""
    problems = []
    for d in result.designs:
        for i, u in enumerate(result.wind_speeds):
            if d.rms.heave[i] is None:
                continue
            for name in RMS_FIELDS:
                exact, approx = getattr(d.rms, name)[i], getattr(d.rms_rational, name)[i]
                if exact is None:
                    continue
                for e, a in zip(np.atleast_1d(exact), np.atleast_1d(approx)):
                    free_flap = not d.ports and name in ("le_flap", "te_flap")
                    tol = FREE_FLAP_RTOL if free_flap else RATIONAL_RTOL
                    if abs(a / e - 1.0) > tol:
                        problems.append(f"{d.name} at {u:g} m/s: {name} rational {a:.4g} vs "
                                        f"exact {e:.4g}")
    return problems


def plot(result: BuffetingResult, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    paths = []
    speeds = result.wind_speeds
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for d in result.designs:
        for ax, name, unit in ((axes[0], "heave", "m"), (axes[1], "pitch", "rad")):
            values = [np.nan if v is None else v for v in getattr(d.rms, name)]
            ax.plot(speeds, values, "o-", label=d.name)
            ax.set_xlabel("U [m/s]")
            ax.set_ylabel(f"RMS {name} [{unit}]")
            ax.set_yscale("log")
    axes[0].legend(fontsize=7)
    figure.suptitle(f"Buffeting RMS (I_w = {result.turbulence.intensity:g}, "
                    f"L_w = {result.turbulence.length_scale:g} m, exact C(k))")
    figure.tight_layout()
    paths.append(out / "rms.png")
    figure.savefig(paths[-1], dpi=120)
    plt.close(figure)
    if result.spectra is not None:
        figure, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        omega = result.spectra.omega
        for spectra in result.spectra.designs:
            for ax, key in zip(axes, ("heave", "pitch")):
                ax.loglog(omega, getattr(spectra, key), label=spectra.name)
                ax.set_xlabel("omega [rad/s]")
                ax.set_ylabel(f"S_{key} [unit^2 s/rad]")
        axes[0].legend(fontsize=7)
        figure.suptitle(f"Response spectra at {result.spectra.wind_speed:g} m/s")
        figure.tight_layout()
        paths.append(out / "spectra.png")
        figure.savefig(paths[-1], dpi=120)
        plt.close(figure)
    if result.simulation is not None:
        sim = result.simulation
        figure, axes = plt.subplots(2, 1, figsize=(11, 5.5), sharex=True)
        for history in sim.designs:
            axes[0].plot(sim.time, history.heave, lw=0.7, label=history.name)
            axes[1].plot(sim.time, history.pitch, lw=0.7)
        axes[0].set_ylabel("heave [m]")
        axes[1].set_ylabel("pitch [rad]")
        axes[1].set_xlabel("t [s]")
        axes[0].legend(fontsize=7)
        figure.suptitle(f"{sim.duration:g} s in turbulence at {sim.wind_speed:g} m/s "
                        f"(seed {sim.seed})")
        figure.tight_layout()
        paths.append(out / "simulation.png")
        figure.savefig(paths[-1], dpi=120)
        plt.close(figure)
    return paths


def _fmt(value, digits=3):
    if value is None:
        return "-"
    if isinstance(value, (list, tuple)):
        return " / ".join(_fmt(v, digits) for v in value) if value else "-"
    return f"{value:.{digits}g}"


def report_section(result: BuffetingResult) -> list[str]:
    """Markdown lines of the main job's buffeting section."""
    t = result.turbulence
    lines = ["## Buffeting", "",
             f"Vertical von Karman turbulence, I_w = {t.intensity:g}, L_w = "
             f"{t.length_scale:g} m, {t.spanwise}; exact C(k) and exact gust loads "
             f"(every generalised gust force is a multiple of the Sears function). RMS per "
             f"wind speed [m/s] ({', '.join(f'{u:g}' for u in result.wind_speeds)}):", "",
             "| configuration | critical [m/s] | U [m/s] | heave [m] | pitch [rad] | LE / TE flap "
             "[rad] | stroke [m] | force [N/m] | power [W/m] | rational vs exact |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for d in result.designs:
        for i, u in enumerate(result.wind_speeds):
            rms = d.rms
            if rms.heave[i] is None:
                continue
            lines.append(
                f"| {d.name} | {_fmt(d.critical_speed, 4)} | {u:g} | {_fmt(rms.heave[i])} | "
                f"{_fmt(rms.pitch[i])} | {_fmt([rms.le_flap[i], rms.te_flap[i]])}"
                f" | {_fmt(rms.stroke[i])} | {_fmt(rms.network_force[i])} | "
                f"{_fmt(rms.power[i])} | {100 * d.rational_deviation[i]:.2f}% |")
    lines += ["", "Against the open loop (ratio of RMS; < 1: the design lowers the response):",
              "", "| U [m/s] | design | heave ratio | pitch ratio | stroke [m] | force [N/m] |",
              "|---|---|---|---|---|---|"]
    for row in result.comparison:
        lines.append(f"| {row.wind_speed:g} | {row.design} | {_fmt(row.heave_ratio)} | "
                     f"{_fmt(row.pitch_ratio)} | {_fmt(row.stroke)} | "
                     f"{_fmt(row.network_force)} |")
    tol = result.tolerance
    lines += ["", f"The rational model (quartic C, fitted gust loads, shaping filter; Lyapunov) "
                  f"agrees with the exact integral within {100 * tol.networks:g}% on every "
                  f"output with networks and on the open loop's heave and pitch, within "
                  f"{100 * tol.open_loop_free_flaps:g}% on the free flaps' angles (their "
                  f"modes' damping ratio is ~1e-5, set by C(k) at k ~ 10)."]
    if result.simulation is not None:
        lines += ["", _simulation_sentence(result.simulation)]
    return lines + [""]


def _simulation_sentence(sim: Simulation) -> str:
    """The simulation's sample RMS with their intervals, and which designs it ranks."""
    designs = sim.designs

    def said(h: SimulatedDesign, name, unit):
        lo, hi = getattr(h.sample_rms_interval, name)
        return (f"{name} {getattr(h.sample_rms, name):.3g} {unit} ({lo:.3g}-{hi:.3g}; "
                f"Lyapunov {getattr(h.lyapunov_rms, name):.3g}, T_c "
                f"{getattr(h.correlation_time, name):.3g} s)")

    parts = [f"{h.name}: {said(h, 'heave', 'm')}, {said(h, 'pitch', 'rad')}" for h in designs]
    text = (f"Time simulation of the rational model, {sim.duration:g} s at "
            f"{sim.wind_speed:g} m/s (seed {sim.seed}), sample RMS with their "
            f"{100 * sim.confidence:g}% intervals (from the record length and each "
            f"response's correlation time T_c = int R^2 dtau / sigma^4: "
            f"+-{statistics.NormalDist().inv_cdf(0.5 + sim.confidence / 2):.2f} sigma "
            f"sqrt(T_c / 2T)): " + "; ".join(parts) + ".")
    if len(designs) < 2:
        return text
    reference, low = designs[0].name, designs[0].sample_rms_interval.heave[0]
    apart = [h.name for h in designs[1:] if h.sample_rms_interval.heave[1] < low]
    close = [h.name for h in designs[1:] if h.name not in apart]
    if apart:
        text += (f" The record ranks these below the {reference} in heave (intervals "
                 f"apart): {', '.join(apart)}.")
    if close:
        text += (f" Heave intervals that overlap the {reference}'s (not ranked by this "
                 f"record): {', '.join(close)}.")
    return text


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    add_deck_argument(parser)
    parser.add_argument("--intensity", type=float, default=TurbulenceParameters().intensity,
                        help="vertical turbulence intensity I_w (default 0.05)")
    parser.add_argument("--length-scale", type=float,
                        default=TurbulenceParameters().length_scale,
                        help="integral length scale L_w [m] (default 20)")
    add_speeds_argument(parser)
    parser.add_argument("--designs", nargs="*", default=(), metavar="RESULT.json",
                        help="design-study result.json files whose headline designs to add")
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    TurbulenceParameters(args.intensity, args.length_scale)  # a bad value: one-line error
    base = quick_config if args.quick else (lambda deck, designs: Config(deck_file=deck,
                                                                         designs=designs))
    cfg = base(args.deck, tuple(args.designs))
    if args.speeds is not None:
        cfg = dataclasses.replace(cfg, speeds=tuple(args.speeds))
    cfg = dataclasses.replace(cfg, intensity=args.intensity, length_scale=args.length_scale)
    result = run(cfg)
    write_study(args.out, result, lambda d: plot(result, d), cfg, wall_time=result.wall_time)
    for line in report_section(result):
        print(line)
    problems = check_agreement(result)
    if problems:
        logger.warning("rational and exact RMS disagree beyond the stated tolerance: %s",
                       "; ".join(problems))
    return 0


if __name__ == "__main__":
    sys.exit(main())
