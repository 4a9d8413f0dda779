"""sos_py: the ROS-free Python core of sos (small object search).

Subpackages hold the algorithms (numpy, OpenCV, scikit-learn, PyMaxflow, PyBullet);
the rospy nodes in ``py_nodes/sos_py/nodes/`` only convert messages and call them.
"""
__version__ = "0.1.0"
