"""Vehicle plant simulator of the ESC stack: pure-Python core, its node and the offline runner."""
