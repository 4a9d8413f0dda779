"""Python side of recognize-when-near: training data from the simulator and calls to the C++ tools."""
