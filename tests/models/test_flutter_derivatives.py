"""Flutter-derivative tables: the flat plate's closed form, the CSV reader, PCHIP, bad tables."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from models import deck_path
from models.aero import aero_coefficients, aero_matrix
from models.exceptions import InvalidFlutterDerivativesError, OutsideTableError
from models.flutter_derivatives import (DERIVATIVE_NAMES, FLUTTER_DERIVATIVE_COLUMNS,
                                        FlutterDerivativeTable, deck_motion_matrix,
                                        flat_plate_derivatives, flat_plate_table,
                                        matrix_derivatives, read_flutter_derivatives)
from models.theodorsen import theodorsen



@pytest.mark.parametrize("wind_speed, omega", [(30.0, 0.7), (60.0, 2.0), (10.0, 5.0),
                                               (80.0, 0.05)])
def test_flat_plate_derivatives_are_the_thin_aerofoil_deck_block(wind_speed, omega):
    """Eq. (1) with the closed forms equals the (h, alpha) block of models.aero.aero_matrix (the
    paper's eqs (5)-(7), themselves checked by quadrature in test_aero.py): the sign
    conversion and the K = 2 k factor both enter, so a slip in either fails here."""
    b, rho = 15.0, 1.23
    k = omega * b / wind_speed
    G = aero_matrix(aero_coefficients(b, rho, -1.0, 1.0), wind_speed, omega, theodorsen(k))
    v = math.pi / k  # V_r = U / (f B) = pi U / (omega b)
    D = np.diag([1.0, 2.0 * b])
    ours = 0.5 * rho * wind_speed**2 * D @ deck_motion_matrix(flat_plate_derivatives([v]),
                                                             [v])[0] @ D
    # the same algebra in two arrangements: rounding of a few dozen operations on O(1) terms,
    # a few dozen eps of the largest entry; 1e-12 is 4500 eps
    np.testing.assert_allclose(ours, G[:2, :2], rtol=1e-12, atol=1e-12 * np.abs(G).max())


def test_flat_plate_derivatives_from_the_textbook_theodorsen_values():
    """C(0.5) = 0.5979 - 0.1507j (4 digits, errata E1 / Theodorsen's tables) at K = 1
    (V_r = 2 pi): H1 = -2 pi F, A1 = pi F / 2, A4 = -pi G / 2, H4 = pi/2 (1 + 4 G)."""
    F, G = 0.5979, -0.1507
    H1, _, _, H4, A1, _, _, A4 = flat_plate_derivatives(2.0 * math.pi)
    # 4 digits of F and G: |dF|, |dG| <= 5e-5, times the factors 2 pi, pi/2, 2 pi
    assert H1 == pytest.approx(-2 * math.pi * F, abs=2 * math.pi * 5e-5)
    assert A1 == pytest.approx(math.pi * F / 2, abs=math.pi / 2 * 5e-5)
    assert A4 == pytest.approx(-math.pi * G / 2, abs=math.pi / 2 * 5e-5)
    assert H4 == pytest.approx(math.pi / 2 * (1 + 4 * G), abs=2 * math.pi * 5e-5)


def test_quasi_steady_limit_is_the_lift_slope_and_the_quarter_chord_moment():
    """V_r -> inf: lift slope 2 pi (up, for nose up: K^2 H3 -> -2 pi) acting at the quarter
    chord (K^2 A3 -> pi/2 about mid-chord), classical thin-aerofoil theory."""
    v = 1e6
    K2 = (2 * math.pi / v)**2
    d = dict(zip(DERIVATIVE_NAMES, flat_plate_derivatives(v)))
    # |C(k) - 1| ~ k |ln k| ~ 4e-5 at k = pi / V_r = 3e-6
    assert K2 * d["H3"] == pytest.approx(-2 * math.pi, rel=1e-4)
    assert K2 * d["A3"] == pytest.approx(math.pi / 2, rel=1e-4)


def test_matrix_derivatives_inverts_deck_motion_matrix():
    v = np.geomspace(1.0, 30.0, 7)
    d = flat_plate_derivatives(v)
    # Q = K^2 d and back: one multiplication and one division by K^2 each, <= 3 eps with
    # K^2's own rounding; 1e-14 is 45 eps
    np.testing.assert_allclose(matrix_derivatives(deck_motion_matrix(d, v), v), d, rtol=1e-14)


def test_shipped_example_table_is_the_flat_plate_to_its_printed_digits():
    """The shipped greatbelt_tabulated.csv is labelled flat-plate data; every value is the closed
    form at its row's V_r, to the 10 significant digits printed."""
    table = read_flutter_derivatives(deck_path("greatbelt_tabulated").parent
                                     / "greatbelt_tabulated.csv")
    expected = flat_plate_derivatives(table.reduced_velocity)
    # 10 significant digits printed: 5e-10 relative, and an absolute floor near zero crossings
    np.testing.assert_allclose(table.values, expected, rtol=1e-9,
                               atol=1e-9 * np.abs(expected).max())


def test_pchip_interpolant_is_exact_at_rows_and_scipys_between_them():
    table = flat_plate_table(np.geomspace(1.0, 20.0, 12))
    # at the rows the interpolant returns the data (Hermite interpolation): rounding only,
    # exact at a left breakpoint (dx = 0), a few eps of the O(1) coefficients at the last row
    np.testing.assert_allclose(table.derivatives(table.reduced_velocity), table.values,
                               rtol=1e-13, atol=1e-13)
    v = np.linspace(1.5, 19.5, 9)
    reference = PchipInterpolator(table.reduced_velocity, table.values, axis=0)(v)
    # exact: the same scipy interpolant built again, identical arithmetic
    np.testing.assert_allclose(table.derivatives(v), reference, rtol=0, atol=0)


def test_interpolant_refuses_outside_the_table():
    table = flat_plate_table(np.geomspace(2.0, 20.0, 8))
    assert table.covers([2.0, 20.0]).all() and not table.covers([1.99, 20.01]).any()
    with pytest.raises(OutsideTableError, match=r"reduced velocity 25.0 is outside .*\[2.0, 20.0"):
        table.derivatives([5.0, 25.0])


def test_json_round_trip():
    table = flat_plate_table(np.geomspace(2.0, 20.0, 6), source="plate")
    again = FlutterDerivativeTable.from_json_dict(table.to_json_dict())
    assert again == table and again.source == "plate"
    with pytest.raises(InvalidFlutterDerivativesError, match="unknown key 'H5'"):
        FlutterDerivativeTable.from_json_dict({**table.to_json_dict(), "H5": [0.0] * 6})


# -- bad tables --------------------------------------------------------------------------------

def _write(path: Path, header: str, rows) -> Path:
    path.write_text("# a comment line\n" + header + "\n"
                    + "\n".join(",".join(str(x) for x in row) for row in rows) + "\n")
    return path


GOOD_HEADER = ",".join(FLUTTER_DERIVATIVE_COLUMNS)


def _rows(n=5):
    v = np.geomspace(2.0, 12.0, n)
    return [[x, *d] for x, d in zip(v, flat_plate_derivatives(v))]


def test_reader_reads_a_good_file_with_columns_in_any_order(tmp_path):
    rows = _rows()
    order = list(reversed(FLUTTER_DERIVATIVE_COLUMNS))
    permuted = [[dict(zip(FLUTTER_DERIVATIVE_COLUMNS, r))[c] for c in order] for r in rows]
    table = read_flutter_derivatives(_write(tmp_path / "t.csv", ",".join(order), permuted))
    np.testing.assert_array_equal(table.values, np.array(rows)[:, 1:])
    assert table.source == str(tmp_path / "t.csv")


def test_reduced_velocities_not_strictly_increasing_name_the_row(tmp_path):
    rows = _rows()
    rows[2][0] = rows[1][0]
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"t.csv.*row 3, column reduced_velocity: expected values strictly "
                             r"increasing"):
        read_flutter_derivatives(_write(tmp_path / "t.csv", GOOD_HEADER, rows))


def test_a_nan_names_row_and_column(tmp_path):
    rows = _rows()
    rows[3][6] = "nan"  # A2
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"row 4, column A2: expected a finite number, found nan"):
        read_flutter_derivatives(_write(tmp_path / "t.csv", GOOD_HEADER, rows))


def test_a_field_that_is_not_a_number_names_row_and_column(tmp_path):
    rows = _rows()
    rows[0][2] = "abc"  # H2
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"row 1, column H2: expected a number, found 'abc'"):
        read_flutter_derivatives(_write(tmp_path / "t.csv", GOOD_HEADER, rows))


def test_a_missing_column_is_named(tmp_path):
    rows = [r[:-1] for r in _rows()]
    with pytest.raises(InvalidFlutterDerivativesError, match=r"missing column 'A4'"):
        read_flutter_derivatives(_write(tmp_path / "t.csv", GOOD_HEADER.rsplit(",", 1)[0],
                                        rows))


def test_an_unknown_column_is_named_with_the_nearest_spelling(tmp_path):
    header = GOOD_HEADER.replace("H3", "H3*")
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"unknown column 'H3\*' \(did you mean 'H3'\?\)"):
        read_flutter_derivatives(_write(tmp_path / "t.csv", header, _rows()))


def test_fewer_than_four_rows(tmp_path):
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"expected at least 4 rows, found 3"):
        read_flutter_derivatives(_write(tmp_path / "t.csv", GOOD_HEADER, _rows(3)))


def test_a_row_with_the_wrong_number_of_fields(tmp_path):
    rows = _rows()
    rows[1] = rows[1][:-2]
    with pytest.raises(InvalidFlutterDerivativesError, match=r"row 2: expected 9 fields, found 7"):
        read_flutter_derivatives(_write(tmp_path / "t.csv", GOOD_HEADER, rows))


def test_a_missing_file(tmp_path):
    with pytest.raises(InvalidFlutterDerivativesError, match=r"nowhere.csv: cannot be read"):
        read_flutter_derivatives(tmp_path / "nowhere.csv")


def test_a_non_positive_reduced_velocity():
    rows = np.array(_rows())
    rows[0, 0] = 0.0
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"row 1, column reduced_velocity: expected a value > 0"):
        FlutterDerivativeTable(**{name: rows[:, j]
                                  for j, name in enumerate(FLUTTER_DERIVATIVE_COLUMNS)})
