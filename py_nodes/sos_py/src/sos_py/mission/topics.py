"""The topics of a mission recording: what the live stack publishes, ``launch/record.launch``
records and ``./sos demo``'s ``mission.bag`` holds, under the same names (ROS-free).

The live stack publishes them relative to its namespace; a bag holds them resolved (``/``).
``LEGACY`` maps the names older demo bags used to today's, so ``./sos inspect`` reads both.
"""
from __future__ import annotations

# name: (type, publisher on the live stack, what a report takes from it)
REPORT_TOPICS = {
    "mission/meta": ("std_msgs/String", "executive", "JSON: strategy, seed, trial, queries, budgets "
                     "(./sos demo adds the arena); latched, once per goal"),
    "mission/status": ("sos_msgs/MissionStatus", "executive", "every phase change: the phases, path length"),
    "mission/found": ("sos_msgs/FoundObject", "executive", "every find: query, object, position"),
    "mission/report": ("std_msgs/String", "executive", "JSON: the mission's result at its end; latched"),
    "recognitions": ("sos_msgs/RecognitionResult", "executive", "every near recognition's answer"),
    "odom": ("nav_msgs/Odometry", "simulator / robot base", "the path"),
    "map": ("nav_msgs/OccupancyGrid", "octomap_mapper", "the last map, drawn under the path"),
    "record/rgb/image_raw": ("sensor_msgs/Image", "record.launch's throttle of camera/rgb/image_raw",
                             "the last camera image"),
    "sim_ground_truth/objects": ("sos_msgs/GroundTruthObjectArray", "simulator",
                                 "the true objects: scoring only, never read by the pipeline"),
}

# what record.launch records besides, for rviz on `rosbag play` (inspect ignores them)
VIEW_TOPICS = ("camera/rgb/camera_info", "detections", "beliefs", "viewpoints",
               "viewpoint_poses", "cvops", "cvop_map", "plan", "plan_path", "candidates", "tf", "tf_static",
               "find_objects/goal", "find_objects/feedback", "find_objects/result", "near/clusters",
               "navigator/plan")

LEGACY = {"/mission_status": "/mission/status", "/sim/ground_truth/objects": "/sim_ground_truth/objects",
          "/camera/rgb/image_raw": "/record/rgb/image_raw"}


def bag_name(topic: str) -> str:
    """A topic as a bag recorded at the root namespace holds it."""
    return "/" + topic.lstrip("/")


def canonical(bag_topic: str) -> str:
    """A bag's topic under today's name (older names mapped, a leading / added)."""
    t = bag_name(bag_topic)
    return LEGACY.get(t, t)
