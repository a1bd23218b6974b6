"""The closed loop of the evaluation: a rollout on a car trajectory, and its replay as a video."""
