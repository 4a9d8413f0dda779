# pixel_to_ground: where a clicked image pixel lies on the floor (pinhole model).
# Camera pose comes from catkin_ws_config/robot.yaml (camera/mast_height, camera/tilt_deg)
# unless tf gives it; these are the node's own values. Made from nodes/pixel_to_ground's PARAMS
# by ./sos params --write.
frame_id: base_footprint    # frame of the published floor point
