# The bag recorder (esc_ros recorder_node.py): output directory, drain time at shutdown.
recorder:
  ros__parameters:
    output: ''
    drain_s: 0.5
