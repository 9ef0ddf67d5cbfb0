"""bridgeflap.studies: one module per study, composing models and synth.

Each study is ``run(Config) -> Result`` (no I/O but the checkpoint of solved design points
that the design studies take, so that a long run resumes), ``plot(result, out)`` (figures
from the typed result alone, which ``Result.from_json_dict`` reads back from result.json;
the types are in studies/results.py) and a CLI ``python -m studies.<name> --out DIR`` that
writes DIR/result.json, the figures and DIR/meta.json.
"""
