# The bag recorder (esc_ros recorder_node.py): output directory, drain time at shutdown.
recorder:
  ros__parameters:
    output: ''
    drain_s: 0.5
    # live view: serve every recorded topic to Foxglove (-1: off; run_stack --foxglove sets it)
    foxglove_port: -1
    foxglove_address: 127.0.0.1
    foxglove_message_backlog: 1024
    foxglove_decimation: 1
    foxglove_wait_s: 0.0
