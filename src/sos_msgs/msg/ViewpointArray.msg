Header header
Viewpoint[] viewpoints
