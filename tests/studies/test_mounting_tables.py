"""studies.mounting_tables writes the README's mounting tables from a result alone, and
studies.readme_tables takes a full mounting run (and refuses a reduced one). The records are
the quick main job's reduced mounting rows, copied to every mass, order and mounting of the
full run: the tool formats numbers, it does not compute them."""

import pytest

from studies import mounting, mounting_tables, readme_tables
from studies.exceptions import InvalidResultError
from studies.mounting_tables import README_COMMAND
from studies.records import write_result

FULL_MASS_RATIOS, FULL_ORDERS = mounting.Config().mass_ratios, mounting.Config().orders


def _full(result):
    """``result`` (one proof-mass row, its two TMD rows) copied to the full run's keys."""
    row = result.mountings[0]
    rows, tmd = [], []
    for ratio in FULL_MASS_RATIOS:
        tmd += [t.model_copy(update={"mass_ratio": ratio}) for t in result.tmd]
        rows += [row.model_copy(update={"mounting": name, "mass_ratio": ratio, "order": order})
                 for name in ("proof", "anchor") for order in FULL_ORDERS]
    rows += [row.model_copy(update={"mounting": name, "mass_ratio": None, "order": order,
                                    "anchor": None, "tmd_benefit": None, "motion": ()})
             for name in ("ground", "hinge") for order in FULL_ORDERS]
    return result.model_copy(update={"mountings": tuple(rows), "tmd": tuple(tmd)})


@pytest.fixture(scope="module")
def reduced(main_job_quick_result):
    return main_job_quick_result.mounting


def test_the_tables_have_a_line_per_mass_and_mounting_with_the_records_numbers(reduced):
    full = _full(reduced)
    tables = mounting_tables.markdown_tables(full).split("\n\n")
    assert len(tables) == 5                       # the head line and four tables
    proof, other, rounded, motion = (t.splitlines()[2:] for t in tables[1:])
    assert len(proof) == len(motion) == len(FULL_MASS_RATIOS)
    assert len(other) == 2 + len(FULL_MASS_RATIOS)    # ground, hinge, an anchor per mass
    assert len(rounded) == 2 + 2 * len(FULL_MASS_RATIOS)
    row = reduced.mountings[0]
    pair = f"{row.critical_speed_margin:.2f} / {row.critical_speed:.2f}"
    assert all(line.count(pair) == len(FULL_ORDERS) for line in proof)
    assert all(f"{row.tmd_benefit:+.2f}" in line for line in proof)
    free = next(t for t in reduced.tmd if t.flaps == "free")
    assert all(f"{free.critical_speed_margin:.2f} / {free.critical_speed:.2f}" in line
               for line in proof)
    assert all(f"{row.index:.4g}" in line for line in other)


def test_only_the_full_run_fills_the_readme(reduced, tmp_path):
    with pytest.raises(InvalidResultError, match="mass ratios: expected"):
        readme_tables.tables_of(reduced, "reduced")
    full = _full(reduced)
    assert readme_tables.tables_of(full) == {
        README_COMMAND: mounting_tables.markdown_tables(full)}
    write_result(tmp_path / "run", full)
    readme = tmp_path / "README.md"
    readme.write_text(f"before\n{readme_tables.BEGIN.format(README_COMMAND)}\nold\n"
                      f"{readme_tables.END}\nafter\n")
    assert readme_tables.main(["--from", str(tmp_path / "run"), "--readme", str(readme)]) == 0
    text = readme.read_text()
    assert "old" not in text and mounting_tables.markdown_tables(full) in text
    assert text.startswith("before\n") and text.endswith("after\n")


def test_a_run_without_a_mounting_is_refused(reduced):
    full = _full(reduced)
    fewer = full.model_copy(update={"mountings": tuple(
        r for r in full.mountings if r.mounting != "hinge")})
    with pytest.raises(InvalidResultError, match="mountings: expected"):
        readme_tables.tables_of(fewer, "fewer")
