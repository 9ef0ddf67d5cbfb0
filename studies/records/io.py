"""A study's result on disk: DIR/result.json, and DIR/schema.json, its type's JSON Schema.

Every study writes and reads its record the same way::

    write_result(directory, result)              # result.json and schema.json
    result = read_result(DesignStudyResult, path)

which are ``result.model_dump_json()`` and ``Result.model_validate_json(text)`` with the
file handling around them (atomic writes; a file that does not match its type raises
InvalidResultError naming the file and the field).
"""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import ValidationError

from ..exceptions import InvalidResultError
from ..jsonfiles import write_json_atomic
from .base import Record

__all__ = ["RESULT_FILE", "SCHEMA_FILE", "TABLE_FILE", "JSON_SCHEMA_DIALECT", "schema_of", "write_schema",
           "write_result", "read_result"]

RESULT_FILE = "result.json"
SCHEMA_FILE = "schema.json"
#: The markdown table a study that the README quotes writes beside its result.json, from
#: the result alone (studies.readme_tables puts it into the README).
TABLE_FILE = "table.md"

#: The JSON Schema dialect of pydantic's model_json_schema, named in every schema.json so
#: that a validator (e.g. jsonschema.validators.validator_for) picks the right one.
JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


def schema_of(result_type: type[Record]) -> dict:
    """The JSON Schema of ``result_type`` (pydantic's validation schema, dialect named)."""
    return {"$schema": JSON_SCHEMA_DIALECT, **result_type.model_json_schema()}


def write_schema(result_type: type[Record], path: Path) -> Path:
    """Write the JSON Schema of ``result_type`` to ``path`` (atomically); returns ``path``."""
    write_json_atomic(Path(path), schema_of(result_type))
    return Path(path)


def write_result(directory: Path, result: Record) -> Path:
    """DIR/result.json (``result.model_dump_json()``) and DIR/schema.json beside it;
    returns the path of result.json."""
    directory = Path(directory)
    path = directory / RESULT_FILE
    write_json_atomic(path, json.loads(result.model_dump_json()))
    write_schema(type(result), directory / SCHEMA_FILE)
    return path


def read_result(result_type: type[Record], path: Path) -> Record:
    """``result_type.model_validate_json`` of the file ``path``.

    Raises
    ------
    InvalidResultError
        The file is not JSON of ``result_type``; the message names the file, the first
        field that does not match, what was expected and what was found.
    OSError
        The file cannot be read.
    """
    path = Path(path)
    try:
        return result_type.model_validate_json(path.read_text())
    except ValidationError as error:
        first = error.errors(include_url=False)[0]
        where = ".".join(str(part) for part in first["loc"]) or "(top level)"
        more = error.error_count() - 1
        raise InvalidResultError(
            f"{path}: not a {result_type.__name__}: {where}: {first['msg']} (found "
            f"{first.get('input')!r:.80})" + (f"; {more} more mismatch(es)" if more else "")
        ) from error
