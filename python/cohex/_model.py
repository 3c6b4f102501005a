"""cohex.Model: a Hugging Face model folder for classifying and tokenising pairs."""

import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _cohex
from ._files import PathLike, is_path, parse_lines

Pair = Union[Tuple[str, str], Dict[str, Any]]


def _pairs(pairs: Union[PathLike, Sequence[Pair]]) -> List[Tuple[str, str]]:
    if is_path(pairs):
        from .data import read

        pairs = read(pairs)
    out = []
    for p in pairs:
        if isinstance(p, dict):
            out.append((p["premise"], p["hypothesis"]))
        else:
            premise, hypothesis = p
            out.append((premise, hypothesis))
    return out


@dataclass
class Predictions:
    """What :meth:`Model.predict` returns, one row per pair in input order."""

    probs: np.ndarray  # float32 (n, labels): softmax of logits, columns in `keys` order
    logits: np.ndarray  # float32 (n, labels): the model's output, in its own label order
    label_index: np.ndarray  # int64 (n,): argmax of logits (the first on ties)
    labels: List[str]  # keys[label_index]: C/E/N when the model's labels map to them
    model_labels: List[str]  # the model's own label names (config.json id2label)
    keys: List[str]  # the column names of probs and logits

    def to_records(self) -> List[Dict[str, Any]]:
        """One dict per pair as ``cohex predict`` writes it: label, probs (keyed), logits,
        model_label."""
        return [{"label": self.labels[i],
                 "probs": dict(zip(self.keys, map(float, self.probs[i]))),
                 "logits": [float(x) for x in self.logits[i]],
                 "model_label": self.model_labels[i]} for i in range(len(self.labels))]


class Model:
    """A model folder that ``cohex predict`` loads (Hugging Face DeBERTa-v2/v3, BERT, RoBERTa;
    config.json, model.safetensors, pytorch_model.bin or shards, tokenizer files), loaded once.

    `threads`: LibTorch's intra-op threads (process-wide, as ``--threads``); None = every core,
    as the CLI's default. Raises :class:`cohex.UserError` naming the folder and the file for a
    folder it cannot load.
    """

    def __init__(self, folder: PathLike, threads: Optional[int] = None) -> None:
        self.folder = os.fspath(folder)
        self._model = _cohex.Model(self.folder, threads)

    @property
    def keys(self) -> List[str]:
        """The names of the output columns: C, E, N when the labels map to them, else the
        model's own label names."""
        return list(self._model.keys)

    @property
    def model_type(self) -> str:
        """config.json's model_type ("deberta-v2", "bert", "roberta")."""
        return self._model.model_type

    def predict(self, pairs: Union[PathLike, Sequence[Pair]], batch_size: int = 32,
                max_length: int = 512) -> Predictions:
        """Classify pairs as ``cohex predict --batch-size B --max-length L`` does (the same
        probabilities, bit for bit).

        `pairs`: (premise, hypothesis) tuples, dicts with "premise" and "hypothesis", or a file
        of pairs. The GIL is released while the model runs (other Python threads go on);
        Ctrl-C raises KeyboardInterrupt after the current batch.
        """
        d = self._model.predict(_pairs(pairs), int(batch_size), int(max_length))
        return Predictions(probs=d["probs"], logits=d["logits"], label_index=d["label_index"],
                           labels=list(d["labels"]), model_labels=list(d["model_labels"]),
                           keys=self.keys)

    def tokenize(self, pairs: Union[PathLike, Sequence[Pair]],
                 max_length: int = 512) -> List[Dict[str, Any]]:
        """Tokenise pairs as ``cohex tokenize``: one dict per pair with tokens, input_ids and
        token_type_ids (special tokens included, truncated longest_first to `max_length`)."""
        return parse_lines(self._model.tokenize(_pairs(pairs), int(max_length)))

    def __repr__(self) -> str:
        return f"cohex.Model({self.folder!r}, model_type={self.model_type!r})"


__all__ = ["Model", "Predictions"]
