Header header
GroundTruthObject[] objects
