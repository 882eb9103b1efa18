# The Foxglove WebSocket bridge (esc_ros foxglove_bridge_node.py). topics: every stack
# topic unless given (a list of names, relative ones resolve in the node's namespace).
foxglove_bridge:
  ros__parameters:
    port: 8765
    address: 127.0.0.1
    decimation: 1
    depth: 50
    poll_period_s: 0.02
    message_backlog: 1024
    discovery_period_s: 1.0
