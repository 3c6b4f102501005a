"""The evaluator: the paper's Tables I–IV (and the leakage-aware subsets) as report.json."""

import json
import os
from typing import Any, Dict, Optional, Sequence, Union

from . import _cohex
from ._files import PathLike, TempDir, dump_lines, is_path

Records = Sequence[Dict[str, Any]]


def _predictions_file(predicted: Union[PathLike, Sequence[Any]], folder: str) -> str:
    if is_path(predicted):
        return os.fspath(predicted)
    predicted = getattr(predicted, "labels", predicted)  # a cohex.Predictions
    rows = [p if isinstance(p, dict) else {"label": str(p)} for p in predicted]
    path = os.path.join(folder, "predictions.jsonl")
    with open(path, "w", encoding="utf-8") as f:
        f.write(dump_lines(rows))
    return path


def _data_file(gold: Union[PathLike, Records], folder: str, name: str) -> str:
    if is_path(gold):
        return os.fspath(gold)
    path = os.path.join(folder, name)
    _cohex.write_pairs(dump_lines(gold), path)
    return path


def report(gold: Union[PathLike, Records], predicted: Union[PathLike, Sequence[Any]],
           train: Union[None, PathLike, Records, Sequence[PathLike]] = None,
           unseen_task_types: Optional[Sequence[str]] = None, rules_first: bool = False,
           system_name: str = "", out: Optional[PathLike] = None,
           force: bool = False) -> Dict[str, Any]:
    """Score predictions as ``cohex eval --data GOLD --predictions PREDICTED``.

    `gold`: the evaluated pairs, a split TSV (e.g. a split's test.csv) or a list of pair dicts
    (task_id, task_type, premise_type, premise, hypothesis, label). `predicted`: a predictions
    JSON Lines file, the :class:`cohex.Predictions` of :meth:`cohex.Model.predict`, or one entry
    per gold pair: a label ("C", "E", "N") or a dict with "label" (and optionally task_id,
    premise_type, probs, ...). `train`: the training pairs
    (files or a list of pair dicts) for the `novel` subset. `unseen_task_types`: Table IV's
    task types (default: as the CLI resolves them). Returns the dict of report.json: {"subsets":
    {name: {"n", "accuracy", "macro_f1", "weighted_f1", "per_class", "confusion"}}} for all,
    plan, observation, unseen, triplet, novel, source:* and family:*. With `out`, the report
    folder (report.json, report.md, charts) is written there as by the CLI.
    """
    with TempDir() as tmp:
        train_paths = []
        if train is not None:
            if is_path(train):
                train_paths = [os.fspath(train)]
            elif train and isinstance(train[0], dict):
                train_paths = [_data_file(train, tmp, "train.csv")]  # type: ignore[arg-type]
            else:
                train_paths = [os.fspath(t) for t in train]  # type: ignore[arg-type]
        data = _data_file(gold, tmp, "gold.csv")
        predictions = _predictions_file(predicted, tmp)
        folder = os.fspath(out) if out is not None else os.path.join(tmp, "eval")
        unseen = None if unseen_task_types is None else list(unseen_task_types)
        _cohex.eval_report(data, predictions, folder, train_paths, unseen, bool(rules_first),
                           system_name, bool(force))
        with open(os.path.join(folder, "report.json"), encoding="utf-8") as f:
            return json.load(f)


def tables_markdown(report: Union[PathLike, Dict[str, Any]], system_name: str = "cohex",
                    paper_split: bool = False, test_set: str = "the evaluated pairs") -> str:
    """report.md's tables (Tables I–IV, the triplet and the other subsets, the confusion
    matrices) of a report (a dict from :func:`report` or a report.json path). `system_name`
    names our row; with `paper_split` (the data is the paper's test split, e.g. the authors'
    preprocessed/test.csv) the paper's published rows are shown beside it; `test_set` says in
    words what was evaluated."""
    if is_path(report):
        with open(os.fspath(report), encoding="utf-8") as f:
            text = f.read()
    else:
        text = json.dumps(report)
    return _cohex.tables_markdown(text, system_name, bool(paper_split), test_set)
