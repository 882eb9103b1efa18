"""ROS glue of the ESC stack: message conversions, node base, bags, recorder, replay."""
