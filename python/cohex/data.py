"""Files cohex reads, as lists of dicts, and the paper's train/val/test split."""

import json
import os
from typing import Any, Dict, List, Optional, Sequence

from . import _cohex
from ._files import PathLike, TempDir, dump_lines, parse_lines


def read(path: PathLike) -> List[Dict[str, Any]]:
    """Read any data file cohex reads into a list of dicts, the kind told by its content.

    Triplets (the authors' JSON array, ``cohex datagen`` JSON or JSON Lines) give one dict per
    triplet as ``cohex datagen`` writes it; labelled pairs (a split TSV or pairs JSON Lines) one
    dict per pair (task_id, task_type, premise_type, premise, hypothesis, label); unlabelled
    pairs (premise/hypothesis TSV or JSON Lines) premise and hypothesis; predictions JSON Lines
    one dict per line; episodes one dict per episode. A report.json gives a one-element list.
    Raises :class:`cohex.UserError` with the CLI's message for a missing file, a file of another
    kind or a malformed record.
    """
    kind, text, lines = _cohex.read_any(os.fspath(path))
    if lines:
        return parse_lines(text)
    doc = json.loads(text)
    return doc if isinstance(doc, list) else [doc]


def kind(path: PathLike) -> str:
    """The kind of data `path` holds: "triplets", "pairs", "text_pairs", "predictions",
    "episodes" or "eval_report" (UserError for anything else)."""
    return _cohex.read_any(os.fspath(path))[0]


def split(rf: PathLike, cf: PathLike, seed: int = 0,
          unseen_task_types: Optional[Sequence[str]] = None, test_size: float = 0.2,
          val_size: float = 0.1, out: Optional[PathLike] = None,
          force: bool = False) -> Dict[str, List[Dict[str, Any]]]:
    """The paper split, as ``cohex split --rf RF --cf CF --seed SEED``.

    `rf` and `cf` are the RoboFail and CounterFactual triplet files (a ``coexp:`` path names a
    file of the authors' data folder). `unseen_task_types`: the RoboFail task types kept out of
    the pool for Table IV (default the paper's three). Returns {"train", "val", "test"}, each a
    list of pair dicts; with `out`, also writes out/{train,val,test}.csv as the CLI does.
    """
    unseen = (list(_cohex.paper_unseen_task_types()) if unseen_task_types is None
              else list(unseen_task_types))

    def run(folder: str) -> Dict[str, List[Dict[str, Any]]]:
        train, val, test = _cohex.split(os.fspath(rf), os.fspath(cf), int(seed), unseen,
                                        float(test_size), float(val_size), folder, force)
        return {"train": parse_lines(train), "val": parse_lines(val), "test": parse_lines(test)}

    if out is not None:
        return run(os.fspath(out))
    with TempDir() as tmp:
        return run(os.path.join(tmp, "split"))


def write_pairs(pairs: Sequence[Dict[str, Any]], path: PathLike) -> None:
    """Write labelled pairs atomically as a split TSV (``cohex split``'s layout)."""
    _cohex.write_pairs(dump_lines(pairs), os.fspath(path))


def write_triplets(triplets: Sequence[Dict[str, Any]], path: PathLike) -> None:
    """Write triplets atomically as ``cohex datagen`` does: the authors' JSON array, or JSON
    Lines when `path` ends in .jsonl (the same bytes for the same records)."""
    _cohex.write_triplets(json.dumps(list(triplets), ensure_ascii=False), os.fspath(path))


def to_pandas(records: Sequence[Dict[str, Any]]) -> Any:
    """Records as a pandas DataFrame (pandas is imported only here; ImportError without it)."""
    import pandas  # optional dependency

    return pandas.DataFrame(list(records))
