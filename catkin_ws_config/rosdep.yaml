# rosdep keys sos's package.xml files use that rosdistro's rosdep database lacks (its
# rosdep/python.yaml has python3-pybullet-pip, not these). On a ROS machine:
#   echo "yaml file://$PWD/catkin_ws_config/rosdep.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-sos.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
# The pip versions are pinned in pypi-requirements.txt (./sos setup installs them into .venv).
python3-pymaxflow-pip:
  debian:
    pip:
      packages: [PyMaxflow]
  ubuntu:
    pip:
      packages: [PyMaxflow]
python3-pomdp-py-pip:
  debian:
    pip:
      packages: [pomdp-py]
  ubuntu:
    pip:
      packages: [pomdp-py]
python3-threadpoolctl:
  debian: [python3-threadpoolctl]
  ubuntu: [python3-threadpoolctl]
python3-dask:
  debian: [python3-dask]
  ubuntu: [python3-dask]
python3-distributed:
  debian: [python3-distributed]
  ubuntu: [python3-distributed]
