"""The JIT used for the hot paths: the plant's integration and the ESC cores' small maths.

numba compiles scalar and small-array functions to machine code, cached on disk so that
only the first run pays the compile time (about a minute for plant and ESC together on
the benchmark machine; ``scripts/setup`` pays it). ``NUMBA_DISABLE_JIT=1`` runs the very
same functions as plain CPython, which is how the plant benchmark measures both options.
fastmath stays off: plant and ESC must be bit-for-bit deterministic.

The cache: numba keys a cached function by its own source file only, so a change in a
compiled function it calls from another file would leave stale machine code in use.
Hence the cache lives in a directory named by a hash of every source file that holds
compiled functions, in every ``esc_*`` package on the Python path
(``<user cache>/esc_stack/numba/<hash>``; ``NUMBA_CACHE_DIR`` if set wins): any change to
compiled code starts a fresh cache. The hash also covers each file's path and
modification stamp, which numba's index checks too (a second clone of the workspace, or a
checkout that touches a file, would otherwise find a cache marked complete whose entries
numba does not accept, and compile inside a node's first step).
"""
import hashlib
import os
from pathlib import Path
import sys

import numba
from numba import njit as _njit

MARKER = b'@njit'


def source_fingerprint() -> str:
    """Hash of the path, modification stamp and contents of every source file with
    compiled code (``MARKER``) in the ``esc_*`` packages on the Python path."""
    digest = hashlib.sha256()
    files = {}
    for entry in sys.path:
        for path in Path(entry or '.').glob('esc_*/*.py'):
            files.setdefault(f'{path.parent.name}/{path.name}', path)
    for name in sorted(files):
        path = files[name]
        text = path.read_bytes()
        if MARKER in text:
            stat = path.stat()
            digest.update(f'{path}:{stat.st_mtime_ns}:{stat.st_size}'.encode())
            digest.update(text)
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    base = Path(os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache')
    return base / 'esc_stack' / 'numba' / source_fingerprint()


if not os.environ.get('NUMBA_CACHE_DIR'):
    numba.config.CACHE_DIR = str(cache_dir())

#: every function compiled through ``njit`` in this process
_COMPILED: list = []


def njit(func):
    """Compile ``func`` in nopython mode with an on-disk cache."""
    dispatcher = _njit(cache=True, fastmath=False, nogil=True)(func)
    _COMPILED.append(dispatcher)
    return dispatcher


def load_cached() -> int:
    """Load now every cached machine-code version of every compiled function imported so
    far, instead of at its first call (a node's first step: loading costs up to 0.2 s, a
    lockstep run's input timeout is 0.5 s). Only versions of the current code for this
    CPU are loaded; nothing is compiled. Returns how many were loaded. (numba has no
    public call for this: its cache index is read; on any surprise it loads lazily.)"""
    loaded = 0
    for dispatcher in _COMPILED:
        try:
            cache = dispatcher._cache
            codegen = dispatcher.targetctx.codegen()
            for key in cache._cache_file._load_index():
                signature = key[0]
                if key == cache._index_key(signature, codegen) \
                        and signature not in dispatcher.overloads:
                    dispatcher.compile(signature)
                    loaded += 1
        except Exception:       # an unexpected cache layout: the first call loads instead
            continue
    return loaded
