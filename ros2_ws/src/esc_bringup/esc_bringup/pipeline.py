"""Deprecated: the assembled ESC is esc_pipeline.pipeline (this path goes in 0.3)."""
from esc_pipeline.pipeline import *  # noqa: F401,F403
from esc_ros.deprecation import moved_module

moved_module('esc_bringup.pipeline', 'esc_pipeline.pipeline')
