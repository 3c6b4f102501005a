"""The rule checker: the paper's labelling rules over the text of premise/hypothesis pairs."""

import os
from typing import Any, Dict, List, Sequence, Union

from . import _cohex
from ._files import PathLike, dump_lines, is_path, parse_lines


def label(pairs: Union[PathLike, Sequence[Dict[str, Any]]],
          free_text: bool = False) -> List[Dict[str, Any]]:
    """Label pairs by the paper's proposition rules, as ``cohex rules``.

    `pairs`: a file (a split TSV, pairs JSON Lines or a triplets file, two pairs per triplet)
    or a list of dicts with "premise" and "hypothesis" (and optionally "task_id",
    "premise_type", "task_type"; a gold "label" is accepted and not used for the rule label).
    `free_text`: also read explanations no template matches by free-text cues
    (``--free-text``). Returns one dict per pair, as the lines ``cohex rules --out`` writes:
    task_id, premise_type, label (C/E/N; N when unread), rule_read, rule_reason.
    """
    if is_path(pairs):
        return parse_lines(_cohex.rules_label_file(os.fspath(pairs), bool(free_text)))
    # The pairs reader wants a label; the checker judges the text alone.
    records = [p if "label" in p else {**p, "label": "N"} for p in pairs]
    return parse_lines(_cohex.rules_label_jsonl(dump_lines(records), bool(free_text)))
