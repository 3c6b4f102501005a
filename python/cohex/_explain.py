"""cohex.explain: the explanation of one episode (``cohex explain``)."""

import json
import os
from typing import Any, Dict, Optional, Union

from . import _cohex
from ._files import PathLike, TempDir, is_path


def explain(episode: Union[PathLike, Dict[str, Any]], model: Union[PathLike, Any],
            index: int = 0, out: Optional[PathLike] = None, max_length: int = 512,
            rules_first: bool = False, free_text: bool = False, key_frames_only: bool = True,
            fallback_single: bool = True, search_after_failure: bool = True,
            max_attempts: int = 0, min_margin: float = 0.1,
            force: bool = False) -> Dict[str, Any]:
    """Compose and refine the explanation of one episode, as ``cohex explain``.

    `episode`: an episodes file (``cohex datagen --episodes``; `index` picks one) or one episode
    as a dict. `model`: a model folder or a :class:`cohex.Model` (its folder is loaded). The
    options are the CLI's flags (``--rules-first``, ``--free-text``, ``--max-attempts``,
    ``--min-margin``, ...). Returns {"explanation": explanation.json's dict, "svg": the figure
    (explanation.svg's text), "summary": found, outcome, verdict, text, reason, warning,
    classifications}; with `out`, the folder (explanation.json, .svg, .html) is written there.
    For an episode given as a dict, explanation.json's provenance (episode_file, index,
    episode.source) names the temporary file it was handed over in.
    """
    folder_of_model = getattr(model, "folder", model)
    with TempDir() as tmp:
        if is_path(episode):
            episode_path = os.fspath(episode)
        else:
            episode_path = os.path.join(tmp, "episode.json")
            with open(episode_path, "w", encoding="utf-8") as f:
                json.dump(episode, f)
            index = 0
        folder = os.fspath(out) if out is not None else os.path.join(tmp, "explain")
        summary = _cohex.explain(episode_path, os.fspath(folder_of_model), folder, int(index),
                                 int(max_length), bool(rules_first), bool(free_text),
                                 bool(key_frames_only), bool(fallback_single),
                                 bool(search_after_failure), int(max_attempts),
                                 float(min_margin), bool(force))
        with open(os.path.join(folder, "explanation.json"), encoding="utf-8") as f:
            doc = json.load(f)
        with open(os.path.join(folder, "explanation.svg"), encoding="utf-8") as f:
            svg = f.read()
    return {"explanation": doc, "svg": svg, "summary": dict(summary)}
