"""Compiling a numba function for the hot paths of aga_studio.physics, one way for all of them.

numba keeps the machine code (``cache=True``) in NUMBA_CACHE_DIR if that is set, else in
__pycache__ beside the module, else (a read-only install) in the user's cache directory
(~/.cache/numba), and a later process only loads it; where no cache directory can be written at
all, the function is compiled in memory in each process. Importing numba takes about 0.25 s:
modules that use this are imported only where their compiled path is needed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba


def compile_cached(signature: Any, function: Callable[..., Any], **options: Any) -> Any:
    """numba.njit(signature, **options)(function), cached on disk where a cache can be written.

    error_model="numpy" is the default: no ZeroDivisionError checks in the loops."""
    options = {"nogil": True, "error_model": "numpy", **options}
    try:
        return numba.njit(signature, cache=True, **options)(function)
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return numba.njit(signature, cache=False, **options)(function)
