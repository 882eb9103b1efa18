"""Executables of esc_bringup that moved to esc_ros (kept for one release)."""
from esc_ros.deprecation import moved_executable


def replay() -> int:
    from esc_ros.replay import main
    return moved_executable('esc_bringup replay', 'esc_ros replay', main)
