"""Navigation on the projected occupancy grid: inflation, global paths, pure pursuit, frontiers."""
