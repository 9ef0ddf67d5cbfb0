"""The README stays true: its opening, the CI script's copy of its test command, and its
library example (executed, its printout checked against the README and against checks that
do not use synth)."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import control
import numpy as np
import pytest
import scipy.optimize

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()

#: The HTML comment that precedes the library example's code block, and the one that precedes
#: the block showing what it prints.
EXAMPLE_MARKER = "<!-- readme-example: synth as a library -->"
OUTPUT_MARKER = "<!-- readme-example-output: synth as a library -->"


def fenced_block_after(text: str, marker: str) -> str:
    """The body of the first fenced code block after the line ``marker`` (which must occur once)."""
    assert text.count(marker) == 1, f"expected the marker {marker!r} once in README.md"
    rest = text[text.index(marker) + len(marker):]
    match = re.match(r"\s*```[a-z]*\n(.*?)\n```", rest, re.DOTALL)
    assert match, f"expected a fenced code block right after {marker!r}"
    return match.group(1)


def test_readme_opens_with_its_title_one_sentence_and_the_two_commands():
    title, sentence, commands = README.split("\n\n")[:3]
    assert title == "# bridgeflap"
    assert sentence.count(". ") == 0 and sentence.endswith(".")
    lines = commands.splitlines()
    assert lines[0] == lines[-1] == "```" and len(lines) == 4
    assert lines[1].endswith("python -m studies.reproduce --out results/reproduce")
    assert lines[2].endswith("python -m pytest")


def test_ci_runs_the_readme_test_command_verbatim():
    test_command = README.split("\n\n")[2].splitlines()[2]
    ci_lines = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_command in ci_lines


# --- the library example -----------------------------------------------------------------

def _run_example() -> tuple[dict, str]:
    namespace: dict = {"__name__": "readme_example"}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(fenced_block_after(README, EXAMPLE_MARKER), "README.md:example", "exec"),
             namespace)
    return namespace, out.getvalue()


@pytest.fixture(scope="module")
def example():
    return _run_example()


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+\.\d+(?:e[-+]?\d+)?", text)]


def _words(text: str) -> list[str]:
    return re.sub(r"-?\d+\.\d+(?:e[-+]?\d+)?", "#", text).split()


def test_example_prints_what_the_readme_shows(example):
    """The README's printout is this run's, to the digits it shows."""
    _, printed = example
    shown = fenced_block_after(README, OUTPUT_MARKER)
    assert _words(printed) == _words(shown)
    # The loop's answer is reproducible to its stopping rule (GAMMA_RTOL = 1e-4 relative on
    # the index) and Clarabel's accuracy, not to the last bit: a BLAS that orders sums
    # differently may stop it one step apart. 2e-3 relative (plus half a unit of the
    # printed 4th decimal) covers that and still catches any other design.
    np.testing.assert_allclose(_numbers(printed), _numbers(shown), rtol=2e-3, atol=5e-5)


def _admittance(num, den, s):
    return np.polyval(num, s) / np.polyval(den, s)


def _frequency_response(plant, s):
    """P(s) of a SISO state space by a linear solve per frequency (not synth's code)."""
    A, B, C, D = (np.asarray(M, dtype=float) for M in (plant.A, plant.B, plant.C, plant.D))
    eye = np.eye(A.shape[0])
    return np.array([(C @ np.linalg.solve(si * eye - A, B) + D)[0, 0] for si in s])


def test_example_design_is_passive_by_a_closed_form(example):
    """Y = (b1 s + b0) / (s + a0) is positive real iff a0 > 0, b1 >= 0 and b0 >= 0:
    Re Y(jw) = (a0 b0 + b1 w^2) / (a0^2 + w^2)."""
    namespace, _ = example
    (num, den), = zip(namespace["design"].compensator.num, namespace["design"].compensator.den)
    assert len(den) == 2 and den[0] == 1.0
    b1, b0 = num
    assert den[1] > 0 and b1 >= 0 and b0 >= 0


def test_example_closed_loops_are_stable_by_python_control(example):
    """Eigenvalues of each loop u = -Y y closed by control.feedback, not by synth."""
    namespace, _ = example
    comp = namespace["design"].compensator
    Y = control.tf(comp.num[0], comp.den[0])
    for plant, abscissa in zip(namespace["plants"], namespace["design"].spectral_abscissae):
        assert np.max(np.linalg.eigvals(plant.A).real) > 0  # the example's claim: unstable
        poles = control.poles(control.feedback(plant, Y))
        # The same poles from two realisations: eps times the eigenvalue problem's condition
        # (matrices of order 1, well separated poles) is far below 1e-9 [1/s].
        assert np.max(poles.real) == pytest.approx(abscissa, abs=1e-9)
        assert np.max(poles.real) < 0


def test_example_index_is_the_sensitivity_peak_on_a_grid(example):
    """The index is max_i sup_w |1 / (1 + P_i Y)(jw)|: a dense grid, refined at each plant's
    peak by a bounded scalar search, reaches it from below."""
    namespace, _ = example
    design = namespace["design"]
    comp = design.compensator
    w = np.logspace(-2, 2, 4001)
    for plant, norm in zip(namespace["plants"], design.norms):
        def magnitude(omega, plant=plant):
            s = np.atleast_1d(1j * omega)
            return np.abs(1.0 / (1.0 + _frequency_response(plant, s)
                                 * _admittance(comp.num[0], comp.den[0], s)))
        grid = magnitude(w)
        k = int(np.argmax(grid))
        peak = scipy.optimize.minimize_scalar(lambda x: -magnitude(x)[0], method="bounded",
                                              bounds=(w[max(k - 1, 0)], w[k + 1]),
                                              options={"xatol": 1e-10})
        # A grid value is a lower bound; ab13dd's norm is accurate to ~1e-9 relative
        # (synth.design.NORM_RTOL's note), so 1e-8 leaves rounding room.
        assert grid.max() <= norm * (1 + 1e-8)
        # At the refined peak |S| is flat (its derivative vanishes), so an error of 1e-10 in
        # the frequency moves it by far less than 1e-8 relative.
        assert -peak.fun == pytest.approx(norm, rel=1e-8)
    assert design.index == max(design.norms)


def test_example_network_has_the_compensator_admittance(example):
    """The realised network's own admittance (series and parallel sums of its elements)
    equals Y at frequencies apart from its self-check grid's."""
    namespace, _ = example
    comp, network = namespace["design"].compensator, namespace["network"]
    s = 1j * np.array([0.03, 0.7, 1.3, 20.0])
    # A first-order Y's network has three elements, each a few arithmetic operations on the
    # coefficients (of order 1), so both sides carry a rounding of some eps = 2.2e-16 each.
    np.testing.assert_allclose(network.admittance(s), _admittance(comp.num[0], comp.den[0], s),
                               rtol=1e-12)
