# The puck_tracker node (nodes/puck_tracker): both pucks from a depth camera's images. These are
# the defaults compiled into the node, and they set no key: every parameter is optional and its
# default is the tracker's own (the simulated Kinect v1 looking down from 2.2 m above
# (1.7, 0) m). params/kinect.yaml spells those defaults out for a real camera; it cannot be
# compiled in because it sets camera.orientation_xyzw, so a camera.rpy_rad given over it would
# be refused as a second orientation.
puck_tracker:
  ros__parameters: {}
