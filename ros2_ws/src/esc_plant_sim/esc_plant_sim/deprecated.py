"""Executables of esc_plant_sim that moved to esc_ros (kept for one release)."""
from esc_ros.deprecation import moved_executable


def recorder() -> int:
    from esc_ros.recorder_node import main
    return moved_executable('esc_plant_sim recorder', 'esc_ros recorder', main)


def bag_recover() -> int:
    from esc_ros.bag_recover import main
    return moved_executable('esc_plant_sim bag_recover', 'esc_ros bag_recover', main)
