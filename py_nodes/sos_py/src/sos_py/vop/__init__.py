"""Viewpoint planning: VOP maps, composite VOPs, viewpoints and approach trajectories.

The planner's entry point::

    from sos_py.vop import Blob, QueryBelief, OccupancyGrid, GridSpec, load_vops, plan_viewpoints
    vps, cvops = plan_viewpoints(blobs, load_vops(dir), occupancy, robot_pose, params)
"""
from .cvop import Blob, GridSpec, OccupancyGrid, QueryBelief, cvop
from .viewpoints import Viewpoint, ViewpointParams, chance_success, plan_viewpoints, recognition_belief
from .vop import Vop, VopError, load_vops, uniform_vop

__all__ = ["Blob", "GridSpec", "OccupancyGrid", "QueryBelief", "Viewpoint", "ViewpointParams", "Vop",
           "VopError", "chance_success", "cvop", "load_vops", "plan_viewpoints", "recognition_belief",
           "uniform_vop"]
