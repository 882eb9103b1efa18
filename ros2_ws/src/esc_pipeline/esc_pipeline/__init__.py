"""The assembled ESC pipeline, the offline closed loop and the ESC benchmark."""
