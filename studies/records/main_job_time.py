"""The main job's wall-time record (studies.main_job_time): the README's main-job command run
several times, each in a fresh folder, as its own process."""

from __future__ import annotations

from pydantic import Field

from .base import Finite, Record

__all__ = ["Machine", "MainJobRun", "MainJobTimeResult"]


class Machine(Record):
    """The machine the runs were timed on."""

    cores: int = Field(ge=1, description="logical CPUs of the machine (os.cpu_count)")
    usable_cores: int = Field(ge=1, description="logical CPUs this process may run on "
                                                "(os.sched_getaffinity; cores where that is "
                                                "not available)")
    platform: str = Field(description="platform.platform()")
    python: str = Field(description="the Python version that ran the command")


class MainJobRun(Record):
    """One run of the main job's command."""

    run: int = Field(ge=1, description="its place in the sequence, from 1")
    folder: str = Field(description="the fresh folder it wrote into, relative to DIR")
    wall_time: Finite = Field(ge=0, description="wall time of the whole command, interpreter "
                                                "start and imports included [s]")
    cpu_seconds: Finite = Field(ge=0, description=(
        "user plus system CPU time of the command's process and of the descendants it waited "
        "for (the change of resource.getrusage(RUSAGE_CHILDREN) over the run; a descendant "
        "left running is not counted) [s]"))
    design_points: int = Field(ge=0, description="design points the run solved and saved "
                                                 "(DIR/<folder>/*/points, as its report.md "
                                                 "counts them; the folder was empty before)")
    job_wall_time: Finite | None = Field(ge=0, description=(
        "the main job's own clock (wall_time of its meta.json: from the start of its studies "
        "to its last result file, without interpreter start and imports) [s]; None if its meta.json "
        "has none"))
    peak_memory_mb: Finite | None = Field(ge=0, description=(
        "the main job's bound on the peak resident memory of its process tree (its "
        "meta.json; the sum of each process's own peak) [MB]; None if its meta.json has "
        "none"))
    load_average: Finite = Field(ge=0, description=(
        "the machine's 1-minute load average just before the run (os.getloadavg): well "
        "below 1 on an idle machine; above it, other processes shared the cores and the "
        "times are upper bounds"))


class MainJobTimeResult(Record):
    """The main job's wall time over several runs, one after another."""

    quick: bool = Field(description="the main job ran with --quick")
    command: tuple[str, ...] = Field(description=(
        "the command of each run after the interpreter (sys.executable), with DIR/<folder> "
        "for its output folder"))
    commit: str = Field(description="git commit of the code that ran (git rev-parse HEAD, "
                                    "'+dirty' if the work tree had changes), or 'unknown'")
    machine: Machine = Field(description="the machine the runs were timed on")
    runs: tuple[MainJobRun, ...] = Field(min_length=1, description="the runs in order")
    median_wall_time: Finite = Field(ge=0, description="median of the runs' wall_time [s]")
    median_cpu_seconds: Finite = Field(ge=0, description="median of the runs' cpu_seconds [s]")
