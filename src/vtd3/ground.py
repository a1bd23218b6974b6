"""The ground plane's extent: the world lays it out, and the config checks keep every path on it."""

GROUND_CENTRE = (100.0, 100.0)  # plane100.obj is 200 m x 200 m; this covers every trajectory
GROUND_HALF_SIZE = 100.0
