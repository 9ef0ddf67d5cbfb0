"""Every study's CLI: bad input gives one line, ``error: <message>`` naming the field and
the value, exit status 2 and no traceback; -v or --debug shows the traceback instead."""

import json
import re
import subprocess
import sys

import pytest

from studies import (baseline, benchmark_synth, buffeting, first_order, frontier, open_loop,
                     reproduce, robustness, second_order)

DECKS = {
    "toml_syntax": ("[deck\nmass = 1\n", r"is not valid TOML"),
    "unknown_key": ("[deck]\nthickness = 1.0\n", r"unknown key 'thickness'"),
    "wrong_type": ("[flaps]\nthickness = \"thin\"\n", r"thickness"),
    "non_finite": ("[deck]\nmass = inf\n", r"mass"),
    "negative": ("[deck]\ninertia = -4.97e6\n", r"inertia"),
    "overlap": ("[flaps]\nleading_edge_chord = 16.0\ntrailing_edge_chord = 16.0\n",
                r"chord"),
    "convention": ("[flaps]\ninertia_convention = \"both\"\n", r"inertia_convention"),
}


@pytest.mark.parametrize("name", sorted(DECKS))
@pytest.mark.parametrize("study", [open_loop, first_order])
def test_bad_deck_files_are_one_line(tmp_path, one_error_line, name, study):
    text, match = DECKS[name]
    deck = tmp_path / "deck.toml"
    deck.write_text(text)
    assert study.main(["--deck", str(deck), "--out", str(tmp_path / "out"), "--quick"]) == 2
    one_error_line(match)


#: Every study CLI that takes --deck (tests/studies/test_shipped_decks.py finds them all).
DECK_STUDIES = [open_loop, first_order, second_order, frontier, buffeting, robustness, reproduce]


@pytest.mark.parametrize("study", DECK_STUDIES, ids=lambda module: module.__name__)
@pytest.mark.parametrize("deck", ["missing.toml", "greatbeltt", "GreatBelt", "."])
def test_a_deck_that_is_neither_shipped_nor_a_file_is_one_line(tmp_path, monkeypatch,
                                                               one_error_line, study, deck):
    """A missing file, a misspelt name (names are exact) or a directory: the parser's error,
    before any work, names the option, every shipped deck and what it was given."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_:
        study.main(["--deck", deck, "--out", "o", "--quick"])
    assert exit_.value.code == 2
    one_error_line(r"^error: --deck: expected a shipped deck \(akashi, akashi_anchored, "
                   r"greatbelt, greatbelt_tabulated\) or the path of an existing deck file, "
                   rf"got '{re.escape(deck)}'$")
    assert not (tmp_path / "o").exists()


def test_missing_and_mismatched_seed_files(tmp_path, one_error_line):
    out = str(tmp_path / "out")
    assert second_order.main(["--seed-from", str(tmp_path / "none.json"), "--out", out]) == 2
    one_error_line(r"none\.json")
    wrong = tmp_path / "open_loop.json"
    wrong.write_text(json.dumps({"order": 1}))
    assert second_order.main(["--seed-from", str(wrong), "--out", out, "--quick"]) == 2
    one_error_line(r"open_loop\.json: not a DesignStudyResult: \w+: Field required")


def test_unwritable_out(tmp_path, one_error_line):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    assert baseline.main(["--out", str(blocker / "sub"), "--quick"]) == 2
    one_error_line(r"a_file")


@pytest.mark.parametrize("study, argv, match", [
    (benchmark_synth, ["--out", "x", "--family", "bridges"], r"--family: invalid choice"),
    (open_loop, ["--out", "x", "--bogus"], r"unrecognized arguments: --bogus"),
    (reproduce, ["--quick"], r"the following arguments are required: --out"),
])
def test_bad_arguments_are_one_line(one_error_line, study, argv, match):
    with pytest.raises(SystemExit) as exit_:
        study.main(argv)
    assert exit_.value.code == 2
    one_error_line(match)


@pytest.mark.parametrize("flag", ["-v", "--debug"])
def test_verbose_or_debug_show_the_traceback(tmp_path, flag):
    deck = tmp_path / "deck.toml"
    deck.write_text(DECKS["negative"][0])
    with pytest.raises(ValueError, match="inertia"):
        open_loop.main(["--deck", str(deck), "--out", str(tmp_path / "o"), flag])


def test_the_module_entry_point_prints_no_traceback(tmp_path):
    deck = tmp_path / "deck.toml"
    deck.write_text(DECKS["unknown_key"][0])
    run = subprocess.run([sys.executable, "-m", "studies.open_loop", "--deck", str(deck),
                          "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.startswith("error: ") and "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("text", ["4,9,x", "4:0:69", "9,4", "-4,9", "4:5:nan", "", "10:5:4"])
def test_bad_speeds_are_one_line(tmp_path, one_error_line, text):
    with pytest.raises(SystemExit) as exit_:
        first_order.main(["--out", str(tmp_path), f"--speeds={text}"])
    assert exit_.value.code == 2
    one_error_line(r"--speeds: expected a comma list or START:STEP:STOP")


def test_speeds_ranges_include_their_stop():
    from studies.common import parse_speeds
    assert parse_speeds("4:5:69") == tuple(float(u) for u in range(4, 70, 5))
    assert parse_speeds("10, 20,35") == (10.0, 20.0, 35.0)
    assert parse_speeds("5:0.5:6") == (5.0, 5.5, 6.0)


@pytest.mark.parametrize("value", ["-0.1", "0", "abc", "inf", "5", "1.01"])
@pytest.mark.parametrize("study", [reproduce, first_order, second_order])
def test_bad_support_share_is_one_line(tmp_path, one_error_line, study, value):
    with pytest.raises(SystemExit) as exit_:
        study.main(["--out", str(tmp_path / "out"), "--quick", f"--max-support-share={value}"])
    assert exit_.value.code == 2
    one_error_line(r"--max-support-share: expected a number in \(0, 1\] \(a fraction of "
                   r"the deck's own pitch stiffness\), got '" + value)
