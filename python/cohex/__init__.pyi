# Type stubs of the package cohex (the submodules data, datagen, rules and eval are typed
# Python; these cover the package's own names and the compiled classes behind them).
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union
import os

import numpy as np

from . import data as data
from . import datagen as datagen
from . import eval as eval
from . import rules as rules

__version__: str

PathLike = Union[str, os.PathLike[str]]
Pair = Union[Tuple[str, str], Dict[str, Any]]

class UserError(ValueError):
    """Bad input (a file, a record, a field, a config key), with the CLI's message."""

class Predictions:
    """Model.predict's result, one row per pair in input order."""
    probs: np.ndarray
    logits: np.ndarray
    label_index: np.ndarray
    labels: List[str]
    model_labels: List[str]
    keys: List[str]
    def to_records(self) -> List[Dict[str, Any]]: ...

class Model:
    """A Hugging Face model folder that `cohex predict` loads, loaded once."""
    folder: str
    def __init__(self, folder: PathLike, threads: Optional[int] = None) -> None: ...
    @property
    def keys(self) -> List[str]: ...
    @property
    def model_type(self) -> str: ...
    def predict(self, pairs: Union[PathLike, Sequence[Pair]], batch_size: int = 32,
                max_length: int = 512) -> Predictions: ...
    def tokenize(self, pairs: Union[PathLike, Sequence[Pair]],
                 max_length: int = 512) -> List[Dict[str, Any]]: ...

def explain(episode: Union[PathLike, Dict[str, Any]], model: Union[PathLike, Model],
            index: int = 0, out: Optional[PathLike] = None, max_length: int = 512,
            rules_first: bool = False, free_text: bool = False, key_frames_only: bool = True,
            fallback_single: bool = True, search_after_failure: bool = True,
            max_attempts: int = 0, min_margin: float = 0.1,
            force: bool = False) -> Dict[str, Any]:
    """The explanation of one episode, as `cohex explain`."""

def set_quiet(quiet: bool = True) -> None:
    """Silence the progress lines of long calls (the CLI's -q)."""
