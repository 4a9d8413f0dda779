"""PyBullet simulation of a TurtleBot 2 with a Kinect in a room of small objects.

- ``objects``: the object library (``LIBRARY``, ``get_class``), look-alike groups, symmetry.
- ``arena``: ``generate_arena(seed, ...) -> Arena`` (JSON world files).
- ``world``: ``World(arena)``: diff-drive base, odometry, Kinect frames (``render() -> Frame``),
  ground truth; ``render_object_view`` for training images.
- ``sensor``, ``kinematics``, ``planes``: the pure functions underneath (unit-tested).

Import the submodules directly (``from sos_py.sim.world import World``); importing this
package does not load PyBullet.
"""
