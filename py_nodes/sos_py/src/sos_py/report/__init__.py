"""Mission reports and pictures, from a live run or a recorded bag."""
