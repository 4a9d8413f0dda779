Header header
FloorObject[] objects
float32 processing_ms
string diagnostic                  # why there are no objects (no motion, too few tracks, ...)
