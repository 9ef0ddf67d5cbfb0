"""Where the main job's time goes: its CPU time and design points by part.

    python -m studies.main_job_cost --out DIR [--quick] [-v]

Runs the main job (studies.reproduce) into DIR/main_job in this one process (``--jobs 1``:
every sweep serial, so that nothing runs elsewhere) with a clock on each of its parts
(PARTS). Each moment of CPU time (time.process_time) is charged to the innermost part
running then, so the parts add up to the run's total; a part's design points are the
syntheses (synth.synthesize calls) made inside it. Writes DIR/result.json
(studies.records.MainJobCostResult, its JSON Schema in DIR/schema.json: ``parts`` with
part, calls, design points, CPU seconds; the total and the wall time) and DIR/table.md,
the table of the parts (:func:`report`, from the result alone), which it also prints and
which the README quotes (``python -m studies.readme_tables --from DIR``). No figure: the
table is the study's output. Serial CPU seconds are what the job costs; the main job itself runs its sweeps in two
processes and the studies that do not need both designs in a third beside them
(studies.reproduce.run), so its wall time is less than their sum.
"""

from __future__ import annotations

import functools
import importlib
import sys
import time
from collections import Counter
from pathlib import Path

from .common import base_parser, cli, configure_logging, run_metadata, write_json_atomic
from .records import TABLE_FILE, MainJobCostResult, PartCost, write_result

#: The parts, innermost last where they nest: (label, module, function). Every reference
#: to the function in the loaded modules of models, synth and studies is wrapped, so
#: ``from x import f`` copies are clocked too.
PARTS = (
    ("designs: grid search", "studies.passive_design.search", "_search"),
    ("designs: refinements in chord and r", "studies.passive_design.search", "_refine"),
    ("variants: independent channels, other conventions", "studies.passive_design.variants",
     "_variant"),
    ("variants: speed-refined", "studies.passive_design.variants", "_speed_refined"),
    ("variants: springs to ground", "studies.passive_design.springs", "spring_variant"),
    ("evaluations: index, reverse wind, critical speeds, network",
     "studies.passive_design.entry", "_design_entry"),
    ("evaluations: continuous index", "studies.designs", "continuous_index"),
    ("evaluations: exact C(k) sensitivity peaks", "models.closed_loop",
     "closed_loop_sensitivity_peak"),
    ("limits (reduced robustness)", "studies.robustness", "run"),
    ("frontier (reduced)", "studies.frontier", "run"),
    ("buffeting (reduced)", "studies.buffeting", "run"),
    ("mountings (reduced)", "studies.mounting", "run"),
    ("paper's design (baseline)", "studies.baseline", "run"),
    ("open loop", "studies.open_loop", "run"),
    ("cost benchmark", "studies.benchmark_synth", "run_profile"),
    ("files, figures and report", "studies.reproduce", "write"),
)

#: The command of the full run, as the README's generated block names it
#: (studies.readme_tables).
README_COMMAND = "python -m studies.main_job_cost --out DIR"

#: The label of CPU time outside every part (configuration, imports, the report).
OTHER = "other"


class _Clock:
    """CPU time charged to the innermost running part, and syntheses counted per part."""

    def __init__(self):
        self.stack, self.last = [OTHER], time.process_time()
        self.seconds, self.calls, self.designs = Counter(), Counter(), Counter()

    def _charge(self) -> None:
        now = time.process_time()
        self.seconds[self.stack[-1]] += now - self.last
        self.last = now

    def wrap(self, label: str, function):
        @functools.wraps(function)
        def clocked(*args, **kwargs):
            self._charge()
            self.stack.append(label)
            self.calls[label] += 1
            try:
                return function(*args, **kwargs)
            finally:
                self._charge()
                self.stack.pop()
        return clocked

    def count_designs(self, function):
        @functools.wraps(function)
        def counted(*args, **kwargs):
            self.designs[self.stack[-1]] += 1
            return function(*args, **kwargs)
        return counted


def _replace_everywhere(original, replacement, patches) -> None:
    """Point every attribute of the loaded models/synth/studies modules that is
    ``original`` at ``replacement``, recording (module, name, original) in ``patches``."""
    for name, module in list(sys.modules.items()):
        if module is None or name.split(".")[0] not in ("models", "synth", "studies"):
            continue
        for attribute, value in list(vars(module).items()):
            if value is original:
                patches.append((module, attribute, original))
                setattr(module, attribute, replacement)


def run(out: Path, *, quick: bool = False) -> MainJobCostResult:
    """The main job into ``out`` in this process with every part clocked (see the module)."""
    from synth.loop import convex_concave

    from . import reproduce

    clock, patches = _Clock(), []
    try:
        for label, module, function in PARTS:
            original = getattr(importlib.import_module(module), function)
            _replace_everywhere(original, clock.wrap(label, original), patches)
        synthesize = convex_concave.synthesize
        _replace_everywhere(synthesize, clock.count_designs(synthesize), patches)
        start, clock.last = time.perf_counter(), time.process_time()
        first = clock.last
        code = reproduce.main(["--out", str(out), "--jobs", "1"] + (["--quick"] if quick else []))
        clock._charge()
        cpu, wall = clock.last - first, time.perf_counter() - start
    finally:
        for module, attribute, original in reversed(patches):
            setattr(module, attribute, original)
    if code != 0:
        raise RuntimeError(f"the main job ended with exit status {code}")
    labels = [label for label, _, _ in PARTS] + [OTHER]
    return MainJobCostResult(quick=quick, parts=tuple(
        PartCost(part=label, calls=clock.calls[label], design_points=clock.designs[label],
                 cpu_seconds=clock.seconds[label]) for label in labels),
        cpu_seconds=cpu, wall_time=wall)


def report(result: MainJobCostResult) -> str:
    """The table of the parts (markdown)."""
    lines = ["| part | calls | design points | CPU [s] |", "|---|---|---|---|"]
    lines += [f"| {p.part} | {p.calls or '-'} | {p.design_points} | {p.cpu_seconds:.1f} |"
              for p in result.parts]
    lines.append(f"| total | | {sum(p.design_points for p in result.parts)} | "
                 f"{result.cpu_seconds:.1f} |")
    return "\n".join(lines) + (f"\n\nOne process: {result.cpu_seconds:.0f} s of CPU, "
                               f"{result.wall_time:.0f} s wall.")


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    result = run(args.out / "main_job", quick=args.quick)
    write_result(args.out, result)
    table = report(result)
    (args.out / TABLE_FILE).write_text(table + "\n")
    write_json_atomic(args.out / "meta.json", run_metadata({"quick": args.quick}))
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
