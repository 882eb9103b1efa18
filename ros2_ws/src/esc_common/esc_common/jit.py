"""The JIT used for the hot paths: the plant's integration and the ESC cores' small maths.

numba compiles scalar and small-array functions to machine code (cached on disk beside
the sources, so only the first run pays the compile time). ``NUMBA_DISABLE_JIT=1`` runs the
very same functions as plain CPython, which is how the benchmark measures both options.
fastmath stays off: plant and ESC must be bit-for-bit deterministic.
"""
from numba import njit as _njit


def njit(func):
    """Compile ``func`` in nopython mode with an on-disk cache."""
    return _njit(cache=True, fastmath=False, nogil=True)(func)
