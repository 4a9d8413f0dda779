"""Small objects on the floor from far: superpixels, KLT homography error, MRF graph cut, ground
positions (papers 002 III-A, 000 3.3). ROS-free; the node is ``nodes/floor_segmenter``.

Import what you need from the submodules, e.g. ``from sos_py.floor.segmenter import FloorSegmenter``
and ``from sos_py.floor.params import FloorParams`` (importing this package loads nothing heavy).
"""
