Header header
FloorObject[] objects
float32 processing_ms
bool pending                       # a frame pair waits for its second frame
string diagnostic                  # why there are no objects (no motion, too few tracks, ...)
