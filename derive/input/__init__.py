"""Input stage: robot files (YAML) validated into a typed :class:`.robot.Robot`."""
