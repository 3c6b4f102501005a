"""The counterfactual generator (``cohex datagen``) and its distinct space."""

import json
import os
from typing import Any, Dict, Iterator, List, Optional, Sequence, Union

from . import _cohex
from ._files import PathLike, TempDir, is_path

Config = Union[PathLike, Dict[str, Any]]


def _config_file(config: Config, folder: str) -> str:
    """A config path as given; a dict written into `folder`, its relative task folders resolved
    against the working directory (a file's resolve against its own folder)."""
    if is_path(config):
        return os.fspath(config)
    doc = dict(config)
    if doc.get("tasks_dir"):
        doc["tasks_dir"] = os.path.abspath(doc["tasks_dir"])
    if doc.get("extra_tasks_dirs"):
        doc["extra_tasks_dirs"] = [os.path.abspath(d) for d in doc["extra_tasks_dirs"]]
    path = os.path.join(folder, "config.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f)
    return path


def _run(config: Config, out: str, folder: str, count: Optional[int], seed: Optional[int],
         exclude_task_types: Sequence[str], episodes: bool, seed_episodes: Optional[PathLike],
         allow_fewer: bool, workers: int) -> Dict[str, Any]:
    return _cohex.datagen(_config_file(config, folder), out, seed, count,
                          list(exclude_task_types), bool(episodes),
                          os.fspath(seed_episodes) if seed_episodes else "", bool(allow_fewer),
                          int(workers), 0, 1)


def generate(config: Config, count: Optional[int] = None, seed: Optional[int] = None,
             out: Optional[PathLike] = None, exclude_task_types: Sequence[str] = (),
             episodes: bool = False, seed_episodes: Optional[PathLike] = None,
             allow_fewer: bool = False, workers: int = 1) -> List[Dict[str, Any]]:
    """Generate triplets as ``cohex datagen --config CONFIG --count COUNT --seed SEED``.

    `config`: a generator config file (configs/datagen/*.json) or the same as a dict.
    `count` and `seed` override the config's. Returns the triplets as dicts (with `episodes`,
    the episodes). With `out`, the file ``cohex datagen --out OUT`` writes is written there,
    byte for byte (JSON Lines for a name ending in .jsonl). Ctrl-C (KeyboardInterrupt) stops the
    run and writes nothing. A count beyond the config's distinct space raises
    :class:`cohex.UserError` with the CLI's message (unless `allow_fewer`).
    """
    with TempDir() as tmp:
        path = os.fspath(out) if out is not None else os.path.join(tmp, "triplets.json")
        _run(config, path, tmp, count, seed, exclude_task_types, episodes, seed_episodes,
             allow_fewer, workers)
        from .data import read

        return read(path)


def stream(config: Config, count: Optional[int] = None, seed: Optional[int] = None,
           exclude_task_types: Sequence[str] = (), workers: int = 1) -> Iterator[Dict[str, Any]]:
    """Generate triplets and yield them one at a time, for counts that should not be held in
    memory (a "scale" config: 10^5 and more).

    The run writes JSON Lines into a temporary file, which is then read back one record at a
    time and removed when the iterator is exhausted or closed: Python's memory stays flat, the
    records come after the generation has finished (not while it runs).
    """
    with TempDir() as tmp:
        path = os.path.join(tmp, "triplets.jsonl")
        _run(config, path, tmp, count, seed, exclude_task_types, False, None, False, workers)
        with open(path, encoding="utf-8") as f:
            for line in f:
                if line.strip():
                    yield json.loads(line)


def space(config: Config) -> Dict[str, Any]:
    """The distinct space of a config, as ``cohex data stats CONFIG --json`` prints it:
    {"source", "scale", "variants", "max_count", "rows": [{"task", "cell", "entries",
    "phrasings", "capacity", "quota"}, ...]}; max_count is the largest count it can make."""
    with TempDir() as tmp:
        return json.loads(_cohex.datagen_space(_config_file(config, tmp)))
