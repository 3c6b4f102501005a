"""cohex from Python: the generator, the rules, the evaluator and the models of cohex.

Every function calls the C++ library the ``cohex`` command line calls (the extension module
``cohex._cohex``), so results equal the CLI's: the same files, labels, reports and
probabilities. Bad input raises :class:`cohex.UserError` with the CLI's message.

Areas: :mod:`cohex.data` (read files, the paper split), :mod:`cohex.datagen` (the
counterfactual generator), :mod:`cohex.rules` (the rule checker), :mod:`cohex.eval` (Tables
I–IV), :class:`cohex.Model` (classify and tokenise pairs) and :func:`cohex.explain`.
"""

import os as _os

# libgomp and OpenBLAS read how long idle threads spin once, when they are loaded (with _cohex
# below, unless NumPy loaded OpenBLAS first): their defaults spin idle threads against each other
# on every core (docs/performance.md). The CLI re-executes itself with these set (the values of
# core/idle_threads.h); a value the user chose is kept.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
_os.environ.setdefault("OPENBLAS_THREAD_TIMEOUT", "20")

from . import _cohex  # noqa: E402
from ._cohex import UserError  # noqa: E402

__version__: str = _cohex.__version__

from . import data, datagen, rules  # noqa: E402
from . import eval  # noqa: E402,A004  (cohex.eval, as the CLI's command)
from ._model import Model, Predictions  # noqa: E402
from ._explain import explain  # noqa: E402


def set_quiet(quiet: bool = True) -> None:
    """Silence (or restore) the progress lines that long calls print on stderr, as ``-q``."""
    _cohex.set_quiet(bool(quiet))


__all__ = ["UserError", "__version__", "data", "datagen", "rules", "eval", "Model",
           "Predictions", "explain", "set_quiet"]
