"""What every study shares: the JSON files (studies.jsonfiles, studies.records.io), run
metadata, logging and the CLI skeleton."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import hashlib
import json
import logging
import math
import os
import platform
import subprocess
import sys
from collections.abc import MutableMapping
from importlib import metadata
from pathlib import Path

from .jsonfiles import read_json, to_jsonable, write_json_atomic
from .records import write_result

__all__ = ["write_json_atomic", "read_json", "PointStore", "git_revision", "run_metadata", "write_study", "base_parser", "progress_bar",
           "configure_logging", "to_jsonable", "cli"]

_PACKAGES = ("numpy", "scipy", "cvxpy", "clarabel", "control", "slycot", "matplotlib",
             "joblib", "dask", "distributed", "bridgeflap")


class PointStore(MutableMapping):
    """A directory of JSON files, one per key, each written atomically.

    Long sweeps hand it to the search as its checkpoint: every finished design point is on
    disk the moment it is done, and a rerun after an interruption reads it back instead of
    solving it again. Keys are strings; values JSON-ready dicts.
    """

    def __init__(self, directory: Path):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)

    def _path(self, key: str) -> Path:
        digest = hashlib.sha256(key.encode()).hexdigest()[:24]
        return self.directory / f"{digest}.json"

    def __getitem__(self, key: str):
        path = self._path(key)
        if not path.exists():
            raise KeyError(key)
        entry = read_json(path)
        if entry.get("key") != key:  # a hash collision: treat as absent
            raise KeyError(key)
        return entry["value"]

    def __setitem__(self, key: str, value) -> None:
        write_json_atomic(self._path(key), {"key": key, "value": value})

    def __delitem__(self, key: str) -> None:
        self._path(key).unlink()

    def __iter__(self):
        for path in sorted(self.directory.glob("*.json")):
            yield read_json(path)["key"]

    def __len__(self) -> int:
        return sum(1 for _ in self.directory.glob("*.json"))


def git_revision() -> str:
    """The git commit of this checkout (``git rev-parse HEAD``), "+dirty" appended if its
    work tree has changes, or "unknown" where git or the repository is not there."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=10, check=False)
        dirty = subprocess.run(["git", "status", "--porcelain"], capture_output=True,
                               text=True, cwd=Path(__file__).resolve().parent, timeout=10,
                               check=False)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    revision = out.stdout.strip() or "unknown"
    return revision + ("+dirty" if dirty.stdout.strip() else "")


def run_metadata(config: dict, **extra) -> dict:
    """Package versions, git revision, Python and platform, the config, and `extra`."""
    versions = {}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"packages": versions, "git_revision": git_revision(),
            "python": sys.version.split()[0], "platform": platform.platform(),
            "command": sys.argv, "config": config, **extra}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, ``error: <message>``, exit status 2."""

    def error(self, message: str):
        self.exit(2, f"error: {message}\n")


def base_parser(description: str) -> argparse.ArgumentParser:
    """The options every study takes: --out DIR, --quick, -v, --debug."""
    parser = _Parser(description=description)
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument("--quick", action="store_true",
                        help="a reduced run (coarser sweeps) for CI and tests")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log progress (-v info, -vv debug); errors show their traceback")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an error instead of one line")
    return parser


def parse_speeds(text: str) -> tuple[float, ...]:
    """``--speeds``: a comma list ("4,9,14") or START:STEP:STOP with STOP included ("4:5:69").

    Raises
    ------
    argparse.ArgumentTypeError
        Not numbers, not positive and finite, not strictly increasing, or an empty range
        (the parser turns it into its one-line error).
    """
    rule = "expected a comma list or START:STEP:STOP of increasing positive speeds (m/s)"
    try:
        if ":" in text:
            start, step, stop = (float(v) for v in text.split(":"))
            if not step > 0:
                raise ValueError
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            speeds = tuple(start + step * k for k in range(max(count, 0)))
        else:
            speeds = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{rule}, got {text!r}") from None
    if (not speeds or not all(math.isfinite(u) and u > 0 for u in speeds)
            or any(b <= a for a, b in zip(speeds, speeds[1:]))):
        raise argparse.ArgumentTypeError(f"{rule}, got {text!r}")
    return speeds


def add_speeds_argument(parser: argparse.ArgumentParser) -> None:
    """``--speeds``: the design speeds U_i; default: the deck's (studies.designs.design_speeds)."""
    parser.add_argument("--speeds", type=parse_speeds, default=None,
                        help="design wind speeds U_i [m/s]: a comma list or START:STEP:STOP "
                             "(STOP included); default 4, 9, ... below the bare deck's "
                             "static divergence speed")


class _DeckAction(argparse.Action):
    """``--deck``: kept as given once models.deck_path finds it (a shipped deck's name or an
    existing file), else the parser's one-line error naming the option and the shipped decks."""

    def __call__(self, parser, namespace, value, option_string=None):
        from models import InvalidParameterError, deck_path

        try:
            deck_path(value, argument=option_string)
        except InvalidParameterError as error:
            parser.error(str(error))
        setattr(namespace, self.dest, value)


def add_deck_argument(parser: argparse.ArgumentParser) -> None:
    """``--deck``: a shipped deck's name (models.shipped_decks) or a TOML deck file; default
    the Akashi-Kaikyo deck of the paper (the built-in defaults)."""
    from models import shipped_decks

    parser.add_argument("--deck", action=_DeckAction, default=None, metavar="NAME|FILE",
                        help=f"a shipped deck ({', '.join(shipped_decks())}) or a TOML deck "
                             f"file; default the paper's Akashi-Kaikyo deck")


def _package_errors() -> tuple:
    """The packages' typed errors (a result file that does not match its type is a
    StudyError: studies.exceptions.InvalidResultError)."""
    from models.exceptions import ModelError
    from synth import SynthError

    from .exceptions import StudyError

    return ModelError, SynthError, StudyError


#: Exit status of bad input (a bad argument, deck or file, a specification no design meets).
EXIT_BAD_INPUT = 2
#: Exit status of a failure of the tool on good input (a solver without a usable answer,
#: two norm methods that disagree, an iteration that did not converge).
EXIT_TOOL_FAILURE = 1


def exit_status(error: BaseException) -> int | None:
    """How a CLI reports ``error`` (see `cli`): EXIT_BAD_INPUT, EXIT_TOOL_FAILURE, or None
    for an error that is neither (a bug: it keeps its traceback).

    Bad input: files that cannot be read or written (OSError, malformed JSON), the
    packages' errors that are also ValueErrors (a bad argument, deck, configuration or
    result file; a specification that no design can meet, shown before any design), and
    synth's "no design" verdict (NoDesignError: the specification, not the tool). Every
    other error of the packages is a failure of the tool on good input.
    """
    from synth import NoDesignError

    if isinstance(error, (OSError, json.JSONDecodeError, NoDesignError)):
        return EXIT_BAD_INPUT
    if isinstance(error, _package_errors()):
        return EXIT_BAD_INPUT if isinstance(error, ValueError) else EXIT_TOOL_FAILURE
    return None


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def cli(main):
    """Decorator of a study's ``main(argv)``: a reported error becomes one line on stderr.

    Bad input (`exit_status`) is ``error: <message>``, exit status 2; a failure of the tool
    is ``error: the computation failed (a failure of the tool, not of the input): <type>:
    <message>``, exit status 1. With ``-v`` or ``--debug`` either is raised with its
    traceback instead; any other exception (a bug) always keeps its traceback.
    """
    @functools.wraps(main)
    def wrapper(argv=None, **kwargs):
        words = sys.argv[1:] if argv is None else [str(a) for a in argv]
        try:
            return main(argv, **kwargs)
        except (*_package_errors(), OSError) as error:
            status = exit_status(error)
            if status is None or "--debug" in words or "--verbose" in words or any(
                    w.startswith("-v") and set(w[1:]) == {"v"} for w in words):
                raise
            if status == EXIT_BAD_INPUT:
                print(f"error: {_one_line(error)}", file=sys.stderr)
            else:
                print(f"error: the computation failed (a failure of the tool, not of the "
                      f"input): {type(error).__name__}: {_one_line(error)} (--debug shows "
                      f"the traceback)", file=sys.stderr)
            return status
    return wrapper


@contextlib.contextmanager
def progress_bar(description: str):
    """A tqdm bar on stderr, yielded as the ``progress(done, total)`` callback of a sweep."""
    from tqdm import tqdm

    bar = tqdm(desc=description, unit="pt", disable=None, file=sys.stderr)

    def progress(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    try:
        yield progress
    finally:
        bar.close()


def write_study(directory: Path, result, plot, config, **extra) -> list:
    """A study's files: DIR/result.json and DIR/schema.json (studies.records.write_result
    of the record ``result``), the figures ``plot(DIR)`` draws, DIR/meta.json.

    The result is written first, so the figures can always be redrawn from it; `extra`
    (e.g. wall_time) goes into the metadata beside the configuration dataclass; the
    metadata's ``figures`` are their paths relative to DIR (networks/... included). On a deck
    with a flutter-derivative table the metadata's ``aerodynamics`` states the hybrid model's
    assumption (models.tabulated_aero), so that every study's report on such a deck does.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    write_result(directory, result)
    figures = list(plot(directory))
    statement = _aerodynamics_statement(config)
    write_json_atomic(directory / "meta.json", run_metadata(
        dataclasses.asdict(config),
        figures=[Path(p).resolve().relative_to(directory.resolve()).as_posix()
                 for p in figures], **extra,
        **({} if statement is None else {"aerodynamics": statement})))
    return figures


def _aerodynamics_statement(config) -> str | None:
    """The hybrid model's assumption if the study's deck (``config.deck_file``) has a
    flutter-derivative table, else None."""
    from models import load_deck
    from models.tabulated_aero import HYBRID_ASSUMPTION

    deck_file = getattr(config, "deck_file", None)
    if not deck_file or load_deck(deck_file).aerodynamics is None:
        return None
    return HYBRID_ASSUMPTION


def configure_logging(verbosity: int) -> None:
    level = logging.WARNING if verbosity <= 0 else (logging.INFO if verbosity == 1
                                                    else logging.DEBUG)
    logging.basicConfig(level=level, format="%(asctime)s %(name)s %(levelname)s %(message)s")


# Sweeps on a dask.distributed cluster: the studies' joblib sweeps run there instead of in
# local processes when a scheduler address is given (joblib's dask backend).

__all__ += ["add_deck_argument", "add_sweep_arguments", "sweep_backend", "exit_status",
            "check_support_share"]

#: Seconds to wait for a dask scheduler to answer: enough for one across a network, short
#: enough that a wrong address fails at once (dask's own default is 30 s).
SCHEDULER_CONNECT_TIMEOUT = 10.0

#: Seconds to wait for the first worker of a scheduler that has none yet: workers started
#: by a batch system may come up a little after the scheduler.
SCHEDULER_WORKER_TIMEOUT = 60.0

#: Environment variable read for the default of --scheduler.
SCHEDULER_VARIABLE = "BRIDGEFLAP_SCHEDULER"


def _finite_number(unit: str, accept, expected: str):
    """An argparse type: a finite number for which ``accept`` holds; the error says
    ``expected`` and names ``unit``."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and accept(value)):
            raise argparse.ArgumentTypeError(f"expected {expected} ({unit}), got {text!r}")
        return value
    return parse


def positive_number(unit: str):
    """An argparse type: a finite number > 0 (``unit`` names it in the error)."""
    return _finite_number(unit, lambda value: value > 0, "a positive number")


def nonnegative_number(unit: str):
    """An argparse type: a finite number >= 0 (``unit`` names it in the error)."""
    return _finite_number(unit, lambda value: value >= 0, "a finite number >= 0")


def positive_integer(text: str) -> int:
    """An argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


#: The admissible bounds on the springs' pitch support share, (0, 1]: a share is the pitch
#: stiffness the springs to ground add over the deck's own. Above 1 the springs would carry
#: more of the deck's pitch stiffness than the deck itself, a support structure rather than
#: a flutter device; 0 allows no spring, which is what the designs without springs are.
SUPPORT_SHARE_RANGE = (0.0, 1.0)


def check_support_share(value, name: str) -> float:
    """``value`` as a float if it is a finite number in SUPPORT_SHARE_RANGE, excluding 0.

    Raises
    ------
    studies.exceptions.InvalidConfigError
        Not such a number; the message names ``name``.
    """
    from .exceptions import InvalidConfigError

    low, high = SUPPORT_SHARE_RANGE
    if (isinstance(value, bool) or not isinstance(value, (int, float))
            or not (math.isfinite(value) and low < value <= high)):
        raise InvalidConfigError(
            f"{name}: expected a pitch support share in ({low:g}, {high:g}] (a fraction of "
            f"the deck's own pitch stiffness: 0.1 is 10 %), got {value!r}")
    return float(value)


def add_support_share_argument(parser: argparse.ArgumentParser) -> None:
    """--max-support-share: the bound on the springs' pitch support share of the designs
    with springs to ground (studies.passive_design.Config.max_support_share), in (0, 1]."""
    low, high = SUPPORT_SHARE_RANGE
    parser.add_argument("--max-support-share",
                        type=_finite_number("a fraction of the deck's own pitch stiffness",
                                            lambda value: low < value <= high,
                                            f"a number in ({low:g}, {high:g}]"),
                        default=None, metavar="F",
                        help="bound on the pitch stiffness the springs to ground may add, as "
                             "a fraction in (0, 1] of the deck's own (default 0.1)")


def add_speed_margin_argument(parser: argparse.ArgumentParser) -> None:
    """--speed-margin: every design stable up to (1 + M) max U_i
    (studies.passive_design.Config.speed_margin; default 0, as in the paper)."""
    parser.add_argument("--speed-margin", type=nonnegative_number("a fraction of max U_i"),
                        default=None, metavar="M",
                        help="keep every design stable up to (1 + M) times the top design "
                             "speed; the index stays the one over the U_i (default 0)")


def add_device_spacing_argument(parser: argparse.ArgumentParser) -> None:
    """--device-spacing: the span L [m] between two devices, for the per-device element
    values of the networks (studies.passive_design.Config.device_spacing; default 1 m)."""
    parser.add_argument("--device-spacing", type=positive_number("metres"), default=None,
                        metavar="L",
                        help="span between two devices [m]: the report gives each network's "
                             "element values for one device every L m of span (default 1)")


def _jobs(text: str) -> int:
    """--jobs: an integer >= 1, or -1 for one process per core (as in joblib)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1 and value != -1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1 or -1 (one per core), "
                                         f"got {text!r}")
    return value


def add_sweep_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of a study that sweeps design points: --jobs N, --scheduler ADDRESS.

    The default of --scheduler is the environment variable BRIDGEFLAP_SCHEDULER; without
    either the sweeps run locally in --jobs processes.
    """
    parser.add_argument("--jobs", type=_jobs, default=2, metavar="N",
                        help="local processes of the sweeps (default 2; -1: one per core); "
                             "with --scheduler every worker thread of the cluster is used")
    parser.add_argument("--scheduler", default=os.environ.get(SCHEDULER_VARIABLE) or None,
                        metavar="ADDRESS",
                        help="address of a dask.distributed scheduler (e.g. "
                             "tcp://HOST:8786) on whose workers the sweeps run (default: "
                             f"${SCHEDULER_VARIABLE}, else local processes)")
    return parser


@contextlib.contextmanager
def sweep_backend(scheduler: str | None, *, connect_timeout: float | None = None,
                  worker_timeout: float | None = None):
    """Run the joblib sweeps of the body on the dask.distributed cluster of ``scheduler``.

    With an address, a ``distributed.Client`` is connected to it, at least one worker is
    waited for, and ``joblib.parallel_config(backend="dask")`` holds for the body (every
    ``joblib.Parallel`` of the sweeps submits its tasks to the cluster, whatever its
    n_jobs); the client is closed after. With None, nothing changes (local processes).

    Parameters
    ----------
    scheduler : str or None
        A scheduler address such as "tcp://HOST:8786", or None.
    connect_timeout, worker_timeout : float, optional
        Seconds to wait for the scheduler and for its first worker (default
        SCHEDULER_CONNECT_TIMEOUT and SCHEDULER_WORKER_TIMEOUT).

    Yields
    ------
    distributed.Client or None

    Raises
    ------
    ConnectionError
        (an OSError, so the CLIs report it in one line) the address is malformed, no
        scheduler answers there in time, or it has no worker in time; the message names
        the address.

    Notes
    -----
    The workers import bridgeflap themselves: they need the same version installed.
    """
    if scheduler is None:
        yield None
        return
    import distributed
    import joblib

    connect = SCHEDULER_CONNECT_TIMEOUT if connect_timeout is None else connect_timeout
    wait = SCHEDULER_WORKER_TIMEOUT if worker_timeout is None else worker_timeout
    try:
        client = distributed.Client(scheduler, timeout=connect, set_as_default=False)
    except (OSError, ValueError) as error:   # unreachable (OSError) or malformed (ValueError)
        raise ConnectionError(f"cannot connect to the dask scheduler {scheduler!r} within "
                              f"{connect:g} s: {error}") from error
    try:
        try:
            client.wait_for_workers(1, timeout=wait)
        except TimeoutError as error:
            raise ConnectionError(f"the dask scheduler {scheduler!r} has no worker after "
                                  f"{wait:g} s (start one with: dask worker {scheduler})"
                                  ) from error
        logging.getLogger(__name__).info("sweeps on the dask scheduler %s (%d worker threads)",
                                         scheduler, sum(client.nthreads().values()))
        with joblib.parallel_config(backend="dask", client=client):
            yield client
    finally:
        client.close()
