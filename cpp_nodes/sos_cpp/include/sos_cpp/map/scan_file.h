// Plain binary files for the ROS-free mapping tool: scans (points + sensor origin, world frame)
// written by the Python benchmark, and projected grids read back by it.
//   scans: "SOSSCAN1", then per scan: uint32 n, float32 origin[3], float32 xyz[3n]
//   grid:  text header "SOSGRID1 width height origin_x origin_y resolution\n", int8 cells
#pragma once

#include <string>
#include <vector>

#include "sos_cpp/map/octo_map.h"

namespace sos_cpp {
namespace map {

struct Scan {
  Point3 origin;
  std::vector<Point3> points;
};

bool readScans(const std::string& path, std::vector<Scan>* scans, std::string* message);
bool writeScans(const std::string& path, const std::vector<Scan>& scans, std::string* message);
bool writeGrid(const std::string& path, const Grid2D& g, std::string* message);

}  // namespace map
}  // namespace sos_cpp
