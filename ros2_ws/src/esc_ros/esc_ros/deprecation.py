"""Old names of moved executables and modules, kept for one release (0.2.x) with a
warning that names the new one; 0.3 removes them."""
from collections.abc import Callable
import sys
import warnings


def moved_executable(old: str, new: str, main: Callable[[], int]) -> int:
    """Run ``main`` after one line on stderr: ``ros2 run <old>`` is now ``ros2 run <new>``."""
    print(f'[deprecated] ros2 run {old} is now ros2 run {new}; the old name goes in 0.3',
          file=sys.stderr, flush=True)
    return main()


def moved_module(old: str, new: str) -> None:
    """A DeprecationWarning for an import of ``old`` (the caller re-exports ``new``)."""
    warnings.warn(f'{old} moved to {new}; import it from there (the old path goes in 0.3)',
                  DeprecationWarning, stacklevel=3)
