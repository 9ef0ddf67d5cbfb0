"""What the design studies share: the paper's set-up, plant families and the evaluation of a design.

A design is a passive compensator K = diag(Y_l, Y_t) (synth.PassiveCompensator, admittances in
N s/m) on a section with both flap chords equal to `flap_chord` and pinions of radius
`pinion_radius`. It closes the loop u = -K y on the rack-force -> rack-velocity plant of
models.linearize. The evaluation reports the paper's index (11) over U_i = 4, 9, ..., 69 m/s by
exact norms, closed-loop stability, the closed-loop critical speed (the first instability by
the exact crossing test of synth.find_crossings on the loop's state matrix, a polynomial in U
with the quartic C, up to `sweep_end`: a deck-derived speed past the loop's static
divergence), the same with the wind from the other side, and with the exact C(k) (the
neutral point det Z_cl = 0 iterated from the quartic crossing:
models.closed_loop_critical_speed_exact).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from models.plant import aeroelastic_model
from models import (MASS_FAR_SIDES, PAPER_MOUNTING, AnchorParameters, BridgeSection,
                    ControlledSection, CriticalSpeedNotFoundError, FlutterPoint, Mounting,
                    NetworkAdmittance, UnstableAtLowerSpeedError, closed_loop_critical_speed_exact,
                    default_anchor, closed_loop_sensitivity_peak, divergence_speed, is_stable,
                    linearize, load_deck, load_deck_anchor, plant_coefficients,
                    state_matrix_coefficients, track_eigenvalues)
from synth import (PassiveCompensator, PolynomialPlant, closed_loop_coefficients,
                   find_crossings, loop_eigenvalues, sensitivity_norms)
from synth.certify.family import PlantFamily
from synth.certify.norms import STABILITY_BOUNDARY

from .records import (ContinuousIndex, Conventions, CriticalPoint, Evaluation, ExactTheodorsen,
                      Fig7Elements, Reverse, SpeedNorm)

__all__ = ["PAPER_SPEEDS", "PAPER_DESIGN", "lag_compensator", "base_section", "Conventions",
           "design_section", "deck_anchor", "design_mounting", "plant_family",
           "Evaluation", "evaluate", "closed_loop_critical_speed", "closed_loop_locus",
           "first_order_network", "network_admittance", "design_speeds", "quick_speeds",
           "is_paper_deck", "support_shares", "max_spring_for_share",
           "closed_loop_flutter_speed", "divergence_or_none", "first_instability",
           "loop_coefficients", "open_loop_flutter", "continuous_index", "sweep_end",
           "SEARCH_LOWER", "OPEN_LOOP_LOWER", "SWEEP_DIVERGENCE_FACTOR"]

#: The wind speeds U_i of the paper's index (11): 4 to 69 m/s in steps of 5 (Section 4).
PAPER_SPEEDS = tuple(float(u) for u in range(4, 70, 5))

#: The paper's first-order lag design (Section 4, eq. (12)).
PAPER_DESIGN = {"k": 20936.0141, "z0": 1.2639, "p0": 0.2687, "pinion_radius": 0.4868,
                "flap_chord": 1.5579, "index": 1.4937}

#: Where every closed-loop critical-speed search starts [m/s]: the paper's lowest U_i. Where
#: it ends follows from the deck and the network (`sweep_end`), not from a fixed speed; in
#: between, the crossing test (`first_instability`) finds every crossing, with no step.
SEARCH_LOWER = 4.0
#: Where the open-loop flutter search starts [m/s] (models.flutter_point's default).
OPEN_LOOP_LOWER = 1.0

#: A critical-speed search ends at this multiple of the static divergence speed of the loop
#: (`sweep_end`; the name is from the sweeps the crossing test replaced).
#: A network acts statically only through its springs to ground, so at that speed (the
#: deck's own with the network's springs, quartic C) a real closed-loop pole crosses 0 (the
#: product of the poles, det A, changes sign with the static stiffness) and the loop is
#: unstable just past it: a search for the first instability of any kind stops there at the
#: latest. The margin beyond is for the searches of the oscillatory poles alone
#: (`closed_loop_flutter_speed`), which may cross above divergence: 1.75 ends at 120.8 m/s
#: on the paper's deck, where the sweep used to end at a fixed 120 m/s.
SWEEP_DIVERGENCE_FACTOR = 1.75


def lag_compensator(k: float = PAPER_DESIGN["k"], z0: float = PAPER_DESIGN["z0"],
                    p0: float = PAPER_DESIGN["p0"]) -> PassiveCompensator:
    """Y = k (s + z0)/(s + p0) on both flaps (eq. (12)); the paper's design by default."""
    return PassiveCompensator.symmetric((k, k * z0), (1.0, p0), 2)


def base_section(deck_file: str | None) -> BridgeSection:
    """The deck named by `deck_file` (a shipped deck's name or a TOML file: models.load_deck),
    or the Akashi-Kaikyo default when none is given."""
    return load_deck(deck_file) if deck_file else BridgeSection()


def is_paper_deck(section: BridgeSection) -> bool:
    """True for the paper's Akashi-Kaikyo section (parameters equal to the defaults): the
    only deck whose numbers are compared with the paper's."""
    return section == BridgeSection()


#: The first design speed and the spacing of the default design speeds [m/s]: the paper's
#: U_i = 4, 9, ..., 69 (Section 4).
SPEED_START, SPEED_STEP = 4.0, 5.0


def design_speeds(section: BridgeSection) -> tuple[float, ...]:
    """The default U_i of a deck [m/s]: 4, 9, 14, ... up to the largest value strictly below
    the static divergence speed of the bare deck (no flaps, quartic C).

    The rule depends on neither the flap chord nor the inertia convention, and gives the
    paper's 4..69 m/s for the paper's deck (bare-deck divergence 69.47 m/s): beyond the
    divergence of the bare deck no network with finite Y(0) can keep the loop stable.
    """
    top = divergence_speed(ControlledSection(section.without_flaps()))
    count = int(math.ceil((top - SPEED_START) / SPEED_STEP))
    return tuple(SPEED_START + SPEED_STEP * k for k in range(max(count, 1)))


def quick_speeds(speeds) -> tuple[float, ...]:
    """Four of ``speeds`` for a quick run: the first, the last and two evenly between."""
    speeds = tuple(float(u) for u in speeds)
    picks = np.unique(np.round(np.linspace(0, len(speeds) - 1, 4)).astype(int))
    return tuple(speeds[i] for i in picks)



def design_section(base: BridgeSection, flap_chord: float, conventions: Conventions) -> BridgeSection:
    """`base` with both flap chords set to `flap_chord` [m] and the inertia convention
    applied (where its networks are attached is `design_mounting`)."""
    return base.with_flaps(leading_edge_chord=flap_chord, trailing_edge_chord=flap_chord,
                           inertia_convention=conventions.inertia)


def deck_anchor(deck_file: str | None) -> AnchorParameters | None:
    """The anchor hardware of the deck named by `deck_file` (its ``[anchor]`` table,
    models.load_deck_anchor), or None: no deck file, or a deck without one."""
    return load_deck_anchor(deck_file) if deck_file else None


def design_mounting(conventions: Conventions, section: BridgeSection,
                    deck_file: str | None = None) -> Mounting:
    """The models.Mounting that ``conventions.mounting`` names, on `section`.

    "paper": the inertial ground without the deck reaction (errata E4, the paper's);
    "ground": the same ground with it; "hinge": across the flap hinge; "anchor" and "proof":
    a mass per rack hung from the inertial frame or from the deck, the deck file's
    ``[anchor]`` if it has one (`deck_anchor`), otherwise the study's default
    (models.default_anchor). So every design of every study is defined on every deck, and a
    deck's anchor hardware changes only the designs mounted on a mass.
    """
    name = conventions.mounting
    if name == "paper":
        return PAPER_MOUNTING
    if name in MASS_FAR_SIDES:
        return Mounting(name, anchor=deck_anchor(deck_file) or default_anchor(section))
    return Mounting(name)


def plant_family(section: BridgeSection, speeds, pinion_radius: float, mounting: Mounting, *,
                 reverse_wind: bool = False) -> list:
    """One models.linearize plant per wind speed (quartic C)."""
    return [linearize(ControlledSection(section, pinion_radius=pinion_radius, mounting=mounting,
                                        reverse_wind=reverse_wind), float(u)) for u in speeds]


def sweep_end(section: BridgeSection, springs, pinion_radius: float,
              mounting: Mounting) -> float:
    """Where the critical-speed searches of a loop end [m/s]: SWEEP_DIVERGENCE_FACTOR times the
    static divergence speed of ``section`` with rack springs ``springs`` (quartic C;
    models.divergence_speed), or of its bare deck if the loop never diverges.

    Parameters
    ----------
    springs : sequence of float or None
        The network's springs to ground K_j [N/m per metre of span] (PassiveCompensator.
        springs; zeros or None: none).

    Raises
    ------
    models.CriticalSpeedNotFoundError
        Neither the loop nor the bare deck ever diverges: nothing to derive the end from.
    """
    speed = divergence_or_none(section, approximation="quartic",
                               rack_stiffness=None if springs is None else list(springs),
                               pinion_radius=pinion_radius, mounting=mounting)
    if speed is None:
        speed = divergence_speed(ControlledSection(section.without_flaps()))
    return SWEEP_DIVERGENCE_FACTOR * speed


def first_instability(coefficients, *, upper: float, lower: float = SEARCH_LOWER,
                      oscillatory: bool = False) -> FlutterPoint | None:
    """The first speed in [lower, upper] [m/s] at which A(U) = sum_k U^k A_k is unstable,
    by the guardian-map crossing test (synth.find_crossings), with no sweep.

    Parameters
    ----------
    coefficients : sequence of ndarray
        A_0, A_1, ... of the loop's state matrix in U (quartic C: models.plant_coefficients,
        closed by `loop_coefficients`).
    upper : float
        The search's end (e.g. `sweep_end`).
    lower : float
        Its start; stability there is decided by the eigenvalues of A(lower)
        (models.is_stable).
    oscillatory : bool
        Only a complex pair crossing into the right half-plane counts (flutter; a real
        eigenvalue through 0 is ignored), as for the flutter speed of a loop that diverges
        first.

    Returns
    -------
    models.FlutterPoint or None
        The crossing's speed and frequency (0 for a divergence: a real eigenvalue through 0);
        frequency nan, speed ``lower``, if A(lower) is unstable (``oscillatory``: only when
        a complex pair is unstable there); None if stable up to ``upper``.

    Notes
    -----
    Every eigenvalue crossing of the imaginary axis in the interval is a real root of
    det A(U) (divergence) or of the bialternate sum 2 A(U) (.) I (flutter), two polynomial
    eigenproblems solved once (Saydy, Tits & Abed 1990; synth.parametric.crossing). Between two
    successive crossings the stability cannot change, so the first instability is the
    first crossing after which A(U) is unstable at the midpoint of the piece up to the next
    crossing (eigenvalues), however narrow the stable window before it. A tangency (an
    eigenvalue that touches the axis and turns back) is not an instability.
    """
    if not _stable_at(coefficients, lower, oscillatory):
        return FlutterPoint(speed=float(lower), frequency=math.nan)
    result = find_crossings(list(coefficients), (float(lower), float(upper)))
    # The pieces between crossings decide, by the eigenvalues at their midpoints: a listed
    # crossing that is a tangency within its eigenvalue's error bound (synth.find_crossings
    # lists a near miss below that bound) only adds a cut between two pieces of the same
    # stability.
    for crossing in result.crossings:
        following = [c.parameter for c in result.crossings if c.parameter > crossing.parameter]
        end = following[0] if following else float(upper)
        if (end > crossing.parameter
                and not _stable_at(coefficients, 0.5 * (crossing.parameter + end), oscillatory)
                and not (oscillatory and crossing.kind != "flutter")):
            return FlutterPoint(speed=float(crossing.parameter),
                                frequency=float(crossing.frequency))
    return None


def _stable_at(coefficients, speed: float, oscillatory: bool) -> bool:
    """models.is_stable of A(speed); with ``oscillatory``, of its complex eigenvalues only
    (LAPACK's real solver returns |Im| = 0 exactly for a real one)."""
    values = np.linalg.eigvals(_horner(coefficients, speed))
    return is_stable(values[values.imag != 0.0] if oscillatory else values)


def _horner(coefficients, speed: float) -> np.ndarray:
    out = np.zeros_like(coefficients[-1])
    for A in reversed(coefficients):
        out = out * speed + A
    return out


def loop_coefficients(section, comp: PassiveCompensator, pinion_radius: float,
                      mounting: Mounting,
                      *, reverse_wind: bool = False) -> tuple[np.ndarray, ...]:
    """The closed loop u = -K(s) y of ``comp`` on the plant of models.linearize (quartic C)
    as exact coefficients of its state matrix in U: A_cl(U) = A_0 + U A_1 + U^2 A_2.

    The plant's coefficients come from the model's assembly (models.plant_coefficients);
    the loop adds a constant to A_0 (synth.closed_loop_coefficients; springs to ground act
    on the rack displacement, without an integrator state, as in synth.loop_eigenvalues).
    """
    poly = plant_coefficients(ControlledSection(section, pinion_radius=pinion_radius,
                                                mounting=mounting, reverse_wind=reverse_wind))
    plant = PolynomialPlant(A=poly.A, B=poly.B, C=poly.C, D=np.zeros((poly.C.shape[0],) * 2),
                            displacement=poly.displacement, interval=(0.0, math.inf))
    return closed_loop_coefficients(plant, comp)


def closed_loop_critical_speed(section, comp, pinion_radius, mounting, *, reverse_wind=False):
    """First wind speed at which the closed loop (quartic C) is unstable, or None if none up
    to `sweep_end` (which the closed loop of a network with a static divergence always
    reaches first): `first_instability` of `loop_coefficients`, from SEARCH_LOWER.

    A loop already unstable at SEARCH_LOWER gives that speed with frequency nan.
    The search's end is the forward wind's: with the wind from the other side the deck is
    mirrored, which leaves the divergence of equal flaps with equal springs unchanged.
    """
    return first_instability(
        loop_coefficients(section, comp, pinion_radius, mounting, reverse_wind=reverse_wind),
        upper=sweep_end(section, comp.springs, pinion_radius, mounting))


def closed_loop_flutter_speed(section, comp, pinion_radius, mounting) -> float | None:
    """First wind speed [m/s] at which an oscillatory closed-loop mode (quartic C) becomes
    unstable, or None if none up to `sweep_end`: `first_instability` with
    ``oscillatory=True`` (a divergence before it is passed over)."""
    point = first_instability(loop_coefficients(section, comp, pinion_radius, mounting),
                              upper=sweep_end(section, comp.springs, pinion_radius, mounting),
                              oscillatory=True)
    return None if point is None else point.speed


def open_loop_flutter(section: BridgeSection, *, upper: float,
                      lower: float = OPEN_LOOP_LOWER) -> FlutterPoint | None:
    """The lowest speed [m/s] in [lower, upper] at which an oscillatory mode of the
    uncontrolled section (quartic C, models.state_matrix) becomes unstable, with its
    frequency; None if none does (`first_instability` with ``oscillatory=True`` on
    models.state_matrix_coefficients).

    Raises
    ------
    models.UnstableAtLowerSpeedError
        A complex pair is already unstable at ``lower``.
    """
    point = first_instability(state_matrix_coefficients(section), upper=upper, lower=lower,
                              oscillatory=True)
    if point is not None and math.isnan(point.frequency):
        raise UnstableAtLowerSpeedError(f"already unstable at the lower speed {lower} m/s")
    return point


def divergence_or_none(section, *, approximation: str, rack_stiffness, pinion_radius: float,
                       mounting: Mounting) -> float | None:
    """models.divergence_speed [m/s], or None where the static stiffness never turns singular."""
    try:
        return divergence_speed(ControlledSection(section, pinion_radius=pinion_radius,
                                                  mounting=mounting), approximation=approximation,
                                rack_stiffness=rack_stiffness)
    except CriticalSpeedNotFoundError:
        return None


def closed_loop_locus(section, comp, pinion_radius, mounting, speeds) -> np.ndarray:
    """Tracked closed-loop eigenvalues (len(speeds), n) for a root locus like Fig. 8."""
    return track_eigenvalues([loop_eigenvalues(
        linearize(ControlledSection(section, pinion_radius=pinion_radius, mounting=mounting),
                  float(u)), comp)
        for u in speeds])


def network_admittance(comp: PassiveCompensator) -> NetworkAdmittance:
    """The compensator as models.closed_loop takes it: its springs to ground apart, the rest
    (Y_j - K_j / s, exact in the coefficients) as a python-control state space."""
    return NetworkAdmittance(comp.remainder().to_statespace(), springs=comp.springs)


#: Spacing [m/s] of the dense sweep of :func:`continuous_index` (the robustness issue's
#: 0.5 m/s); the maximum is then polished between its grid neighbours to CONTINUOUS_XTOL.
CONTINUOUS_STEP = 0.5
CONTINUOUS_XTOL = 1e-3


def continuous_index(section, comp, pinion_radius, mounting, speeds) -> ContinuousIndex:
    """max over U in [min U_i, max U_i] of ||S(U)||_inf (quartic C, slycot ab13dd), and where.

    The paper's index (11) takes the U_i only, and a design can exploit the gaps. A sweep
    every CONTINUOUS_STEP m/s (the U_i included) finds the worst grid speed; a bounded scalar
    search between its neighbours (scipy, xatol CONTINUOUS_XTOL) then refines it. A local
    peak narrower than the step can be missed; an unstable loop anywhere on the sweep gives
    inf at that speed. The norms are slycot ab13dd alone (synth.certify.family), without the
    Hamiltonian cross-check of synth.certify.norms.hinf_norm, which doubles the cost of the ~140
    evaluations: a diagnostic beside the index, which is verified by two methods.
    """
    lo, hi = min(speeds), max(speeds)
    grid = np.unique(np.concatenate([np.arange(lo, hi, CONTINUOUS_STEP), [hi], speeds]))

    def norms(us) -> np.ndarray:
        # synth's numpy family: ab13dd on balanced arrays, the sweep's bulk at low cost
        loops = PlantFamily(plant_family(section, us, pinion_radius, mounting)).loops(comp)
        return np.array([loop.norm()[0] if loop.abscissa < STABILITY_BOUNDARY else math.inf
                         for loop in loops])

    def norm(u: float) -> float:
        return float(norms([u])[0])

    values = norms(grid)
    k = int(np.argmax(values))
    if not np.isfinite(values[k]):
        return ContinuousIndex(index=math.inf, wind_speed=float(grid[k]))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    best = minimize_scalar(lambda u: -norm(u), bounds=(a, b), method="bounded",
                           options={"xatol": CONTINUOUS_XTOL})
    if best.success and -best.fun > values[k]:
        return ContinuousIndex(index=float(-best.fun), wind_speed=float(best.x))
    return ContinuousIndex(index=float(values[k]), wind_speed=float(grid[k]))


def _index(section, comp, pinion_radius, mounting, speeds, reverse_wind=False):
    plants = plant_family(section, speeds, pinion_radius, mounting, reverse_wind=reverse_wind)
    norms, peaks = sensitivity_norms(plants, comp, method="exact")
    rows = tuple(SpeedNorm(wind_speed=float(u), norm=float(n),
                           peak_frequency=float(w) if np.isfinite(w) else None)
                 for u, n, w in zip(speeds, norms, peaks))
    return float(np.max(norms)), rows


def evaluate(section: BridgeSection, comp: PassiveCompensator, pinion_radius: float,
             mounting: Mounting, *, speeds=PAPER_SPEEDS, exact: bool = True) -> Evaluation:
    """Evaluate `comp` on `section` (see the module docstring).

    The quartic-C critical speeds (forward and reverse wind) are `closed_loop_critical_speed`:
    the exact crossing test, no sweep. The exact C(k) gives the loop no finite state space,
    hence no polynomial in U and no crossing test: its critical speed is the neutral point
    det Z_cl(j omega; U) = 0 iterated from the quartic crossing
    (models.closed_loop_critical_speed_exact) and accepted only within 5% of it in speed and
    frequency (models.closed_loop.EXACT_SPEED_RTOL). The bracket holds because the quartic is within 0.0022 of
    C(k) (Table 1's fit), which moves a crossing of the paper's deck by 0.004 m/s (flutter)
    to 0.14 m/s (divergence, C(0) = 0.99592 against 1), far inside 5%. An exact-C
    instability with no quartic crossing within 5% is not searched for.
    """
    index, rows = _index(section, comp, pinion_radius, mounting, speeds)
    critical = closed_loop_critical_speed(section, comp, pinion_radius, mounting)
    end = sweep_end(section, comp.springs, pinion_radius, mounting)
    reverse_index, _ = _index(section, comp, pinion_radius, mounting, speeds, reverse_wind=True)
    reverse_critical = closed_loop_critical_speed(section, comp, pinion_radius, mounting,
                                                  reverse_wind=True)
    exact_result = None
    unstable_at_lower = critical is not None and math.isnan(critical.frequency)
    if exact and unstable_at_lower:
        exact_result = ExactTheodorsen(index=math.inf, stable=False,
                                       critical=CriticalPoint.of(critical, end),
                                       per_speed_norm=(), index_stable_speeds=None)
    elif exact:
        network = network_admittance(comp)
        peaks = [closed_loop_sensitivity_peak(ControlledSection(section,
                                                                 pinion_radius=pinion_radius,
                                                                 mounting=mounting), network,
                                               u)[0] for u in speeds]
        point = None
        if critical is not None:
            point = closed_loop_critical_speed_exact(
                ControlledSection(section, pinion_radius=pinion_radius, mounting=mounting), network,
                start_speed=critical.speed, start_frequency=critical.frequency)
        stable_exact = point is None or point.speed > max(speeds)
        # Where the exact-C loop is unstable at some U_i, the index over the stable ones.
        limit = math.inf if point is None else point.speed
        stable_peaks = [p for u, p in zip(speeds, peaks) if u < limit]
        exact_result = ExactTheodorsen(
            index=float(max(peaks)) if stable_exact else math.inf, stable=bool(stable_exact),
            critical=CriticalPoint.of(point, end), per_speed_norm=tuple(map(float, peaks)),
            index_stable_speeds=float(max(stable_peaks)) if stable_peaks else None)
    return Evaluation(
        index_continuous=(continuous_index(section, comp, pinion_radius, mounting, speeds)
                          if np.isfinite(index) else None),
        index=index, per_speed_norm=rows, critical=CriticalPoint.of(critical, end),
        reverse=Reverse(index=reverse_index,
                        critical_speed=None if reverse_critical is None
                        else float(reverse_critical.speed)),
        exact_theodorsen=exact_result)


def support_shares(section: BridgeSection, springs, pinion_radius: float,
                   mounting: Mounting) -> dict:
    """How much of a design's effect is support: the deck stiffness its rack springs add.

    A spring K_j on rack j (far side on the inertial frame) adds B_u diag(K) G to the
    structural stiffness (models.stiffness_with_rack_springs). Returned as fractions of the
    deck's own stiffnesses: ``pitch`` = added K_alpha,alpha / (J_d omega_alpha^2) (with the
    mounting "ground" sum_j K_j (c_j b)^2), ``heave`` = added K_hh / (m_d omega_h^2)
    (sum_j K_j); both 0 on the paper's mounting (the flap torque only), where a spring supports
    nothing.

    Parameters
    ----------
    springs : sequence of float
        K_j [N/m per metre of span], one per port.
    """
    model = aeroelastic_model(ControlledSection(section, pinion_radius=pinion_radius,
                                                mounting=mounting))
    added = model.port_force @ np.diag(np.asarray(springs, dtype=float)) @ model.port_velocity
    h, alpha = model.dofs.index("h"), model.dofs.index("alpha")
    deck = section.deck
    return {"pitch": float(added[alpha, alpha] / (deck.inertia * deck.pitch_frequency**2)),
            "heave": float(added[h, h] / (deck.mass * deck.heave_frequency**2))}


def max_spring_for_share(section: BridgeSection, share: float, pinion_radius: float,
                         mounting: Mounting) -> float | None:
    """The equal rack spring [N/m per metre] whose pitch support share is ``share``.

    None when springs add no pitch support (the paper's mounting): there the share does
    not bound them.
    """
    ports = aeroelastic_model(ControlledSection(section, pinion_radius=pinion_radius,
                                                mounting=mounting)).ports
    per_unit = support_shares(section, np.ones(len(ports)), pinion_radius, mounting)["pitch"]
    return None if per_unit <= 0.0 else float(share / per_unit)


def first_order_network(k: float, z0: float, p0: float) -> Fig7Elements:
    """Element values of the paper's Fig. 7 realisation of Y = k (s + z0)/(s + p0), z0 > p0.

    Damper D1 in parallel with a spring K1 in series with a damper D2:
    Y = D1 + K1 D2 / (D2 s + K1), so D1 = k, K1 = k (z0 - p0), D2 = k (z0/p0 - 1).
    (synth.realize_admittance builds the same network for any lag; the tests compare them.)
    """
    if not (k > 0.0 and z0 > p0 > 0.0):
        raise ValueError(f"Fig. 7 needs k > 0 and z0 > p0 > 0 (a lag), got {k}, {z0}, {p0}")
    return Fig7Elements(D1=float(k), K1=float(k * (z0 - p0)), D2=float(k * (z0 / p0 - 1.0)))
