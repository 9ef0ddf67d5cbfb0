"""The main job's wall time, measured as a user runs it, several times over.

    python -m studies.main_job_time --out DIR [--runs N] [--quick] [-v]

Runs the README's main-job command, ``python -m studies.reproduce --out DIR/run-K``
(``--quick`` passed on), N times (default 3) one after another, each as its own process
(this interpreter, sys.executable; the environment without BRIDGEFLAP_SCHEDULER, so that
the sweeps run in local processes, as the README's command does by default) into a fresh
folder, and records per run the command's wall time, the CPU time of its process tree, the
design points it solved, the main job's own clock and peak memory (its meta.json) and the
load average before it; then the commit, the machine and the medians. Writes DIR/result.json
(studies.records.MainJobTimeResult, its JSON Schema in DIR/schema.json), DIR/table.md (the
table of the runs, :func:`report`, from the result alone; it is also printed, and the README
quotes it: ``python -m studies.readme_tables --from DIR``), DIR/meta.json (with the thread
variables of the environment, which change the times) and each run's folder and log
(DIR/run-K, DIR/run-K.log). No figure: three numbers need none.

The times are the machine's: on a machine that other work shares (a load average above
about 1 before a run) they are upper bounds. The median of three is not moved by one run
that something else disturbed.
"""

from __future__ import annotations

import dataclasses
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .common import (SCHEDULER_VARIABLE, base_parser, cli, configure_logging, git_revision,
                     positive_integer, read_json, run_metadata, write_json_atomic)
from .exceptions import InvalidConfigError, SubprocessFailedError
from .records import TABLE_FILE, Machine, MainJobRun, MainJobTimeResult, write_result

__all__ = ["COMMAND", "README_COMMAND", "Config", "run", "report", "main"]

#: The README's main-job command after the interpreter; "--out FOLDER" (and "--quick") follow.
COMMAND = ("-m", "studies.reproduce")

#: The command of the full run, as the README's generated block names it
#: (studies.readme_tables).
README_COMMAND = "python -m studies.main_job_time --out DIR"

#: Each run's folder under DIR ({} is the run's number from 1); its log is FOLDER.log.
RUN_FOLDER = "run-{}"

#: Environment variables that set how many threads BLAS and OpenMP use, recorded in
#: meta.json: they change the times.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

#: Lines of a failed run's log quoted in the error.
LOG_TAIL_LINES = 5


@dataclass(frozen=True)
class Config:
    """The timing's knobs."""

    #: Runs, one after another: three, so that the median is not moved by one run that
    #: something else on the machine disturbed.
    runs: int = 3
    #: Pass --quick to the main job (a reduced run: for tests, never quoted in the README).
    quick: bool = False


def _check(cfg: Config) -> None:
    """Raises InvalidConfigError if ``cfg.runs`` is not an integer >= 1 or ``cfg.quick`` not
    a bool."""
    if isinstance(cfg.runs, bool) or not isinstance(cfg.runs, int) or cfg.runs < 1:
        raise InvalidConfigError(f"runs: expected an integer >= 1 (how often the main job "
                                 f"runs), found {cfg.runs!r}")
    if not isinstance(cfg.quick, bool):
        raise InvalidConfigError(f"quick: expected True or False, found {cfg.quick!r}")


def _folders(out: Path, runs: int) -> list[Path]:
    """The runs' fresh folders DIR/run-K; raises InvalidConfigError if one exists (the main
    job would resume from its saved points, and the run would not be a fresh one)."""
    folders = [out / RUN_FOLDER.format(k) for k in range(1, runs + 1)]
    used = [str(f) for f in folders if f.exists() or f.with_suffix(".log").exists()]
    if used:
        raise InvalidConfigError(f"--out: expected a folder without the runs' folders "
                                 f"{RUN_FOLDER.format('K')} (each run starts in a fresh one, "
                                 f"else the main job resumes from its saved points), found "
                                 f"{', '.join(used)}")
    return folders


def _machine() -> Machine:
    cores = os.cpu_count() or 1
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else cores
    return Machine(cores=cores, usable_cores=usable, platform=platform.platform(),
                   python=platform.python_version())


def _children_cpu() -> float:
    """User plus system CPU seconds of this process's waited-for descendants so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _time_one(number: int, folder: Path, out: Path, arguments: list[str]) -> MainJobRun:
    """One run of the main job's command into the fresh ``folder`` (see the module)."""
    from .reproduce import saved_points   # the count its report.md gives, not a copy of it

    env = {k: v for k, v in os.environ.items() if k != SCHEDULER_VARIABLE}
    log = folder.with_suffix(".log")
    command = [sys.executable, *COMMAND, "--out", str(folder), *arguments]
    load = os.getloadavg()[0]
    with log.open("w") as stream:
        cpu, start = _children_cpu(), time.perf_counter()
        done = subprocess.run(command, stdout=stream, stderr=subprocess.STDOUT, env=env,
                              check=False)
        wall, cpu = time.perf_counter() - start, _children_cpu() - cpu
    if done.returncode != 0:
        tail = " | ".join(log.read_text().strip().splitlines()[-LOG_TAIL_LINES:])
        raise SubprocessFailedError(f"run {number}: `{' '.join(command)}` ended with exit "
                                    f"status {done.returncode}; its log {log} ends: {tail}")
    meta = read_json(folder / "meta.json") if (folder / "meta.json").exists() else {}
    return MainJobRun(run=number, folder=folder.relative_to(out).as_posix(), wall_time=wall,
                      cpu_seconds=cpu, design_points=saved_points(folder),
                      job_wall_time=meta.get("wall_time"),
                      peak_memory_mb=meta.get("peak_memory_mb"), load_average=load)


def run(cfg: Config, out: Path) -> MainJobTimeResult:
    """Time ``cfg.runs`` runs of the main job, each into a fresh folder DIR/run-K of ``out``.

    Parameters
    ----------
    cfg : Config
    out : Path
        DIR: the runs' folders and logs go there (created if needed).

    Returns
    -------
    MainJobTimeResult

    Raises
    ------
    InvalidConfigError
        ``cfg`` out of range, or a run's folder already there (names it).
    SubprocessFailedError
        A run ended with a non-zero exit status (names it and quotes its log's last lines);
        the runs before it are lost with it, their folders stay.
    """
    _check(cfg)
    out = Path(out)
    folders = _folders(out, cfg.runs)
    out.mkdir(parents=True, exist_ok=True)
    arguments = ["--quick"] if cfg.quick else []
    runs = tuple(_time_one(k, folder, out, arguments) for k, folder in enumerate(folders, 1))
    return MainJobTimeResult(
        quick=cfg.quick, command=(*COMMAND, "--out", f"DIR/{RUN_FOLDER.format('K')}",
                                  *arguments),
        commit=git_revision(), machine=_machine(), runs=runs,
        median_wall_time=statistics.median(r.wall_time for r in runs),
        median_cpu_seconds=statistics.median(r.cpu_seconds for r in runs))


def _optional(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _short(commit: str) -> str:
    """A commit's hash to 10 digits, "+dirty" kept ("unknown" as it is)."""
    revision, plus, dirty = commit.partition("+")
    return revision[:10] + plus + dirty


def report(result: MainJobTimeResult) -> str:
    """The table of the runs and a line saying what was run where (markdown)."""
    lines = ["| run | wall [s] | main job's clock [s] | CPU [s] | design points | "
             "peak memory [MB] | load before |", "|---|---|---|---|---|---|---|"]
    lines += [f"| {r.run} | {r.wall_time:.1f} | {_optional(r.job_wall_time, 1)} | "
              f"{r.cpu_seconds:.0f} | {r.design_points} | {_optional(r.peak_memory_mb, 0)} | "
              f"{r.load_average:.2f} |" for r in result.runs]
    lines.append(f"| median | {result.median_wall_time:.1f} | | "
                 f"{result.median_cpu_seconds:.0f} | | | |")
    machine = result.machine
    return "\n".join(lines) + (
        f"\n\n`python {' '.join(result.command)}`, {len(result.runs)} run(s) one after "
        f"another, each into a fresh folder, at {_short(result.commit)} on {machine.usable_cores} "
        f"of {machine.cores} cores ({machine.platform}, Python {machine.python}); wall: the "
        "whole command; CPU: its process tree; main job's clock and peak memory: its "
        "meta.json's, as in its report.md.")


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    parser.add_argument("--runs", type=positive_integer, default=Config.runs, metavar="N",
                        help=f"runs of the main job, one after another (default {Config.runs})")
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    cfg = Config(runs=args.runs, quick=args.quick)
    result = run(cfg, args.out)
    write_result(args.out, result)
    table = report(result)
    (args.out / TABLE_FILE).write_text(table + "\n")
    write_json_atomic(args.out / "meta.json", run_metadata(
        dataclasses.asdict(cfg), environment={name: os.environ.get(name)
                                              for name in THREAD_VARIABLES}))
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
