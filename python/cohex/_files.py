"""Helpers of the package: paths, JSON Lines and temporary files. Not public."""

import json
import os
import tempfile
from typing import Any, Iterable, List, Union

PathLike = Union[str, "os.PathLike[str]"]


def is_path(value: Any) -> bool:
    """Whether `value` names a file (a str or an os.PathLike) rather than holding records."""
    return isinstance(value, (str, os.PathLike))


def parse_lines(text: str) -> List[dict]:
    """The objects of JSON Lines text (blank lines skipped)."""
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def dump_lines(records: Iterable[dict]) -> str:
    """Records as JSON Lines."""
    return "".join(json.dumps(r, ensure_ascii=False) + "\n" for r in records)


class TempDir:
    """A temporary folder, removed on exit (a context manager)."""

    def __enter__(self) -> str:
        self._dir = tempfile.TemporaryDirectory(prefix="cohex-")
        return self._dir.name

    def __exit__(self, *exc: Any) -> None:
        self._dir.cleanup()
