"""The ROS-free domain of the ESC stack: the data the blocks exchange, vehicle calibration,
configuration and its validation, tire and geometry helpers, metrics, step counters."""
