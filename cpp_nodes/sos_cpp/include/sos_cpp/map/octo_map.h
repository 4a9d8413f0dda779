// ROS-free OctoMap core of the mapper: ray-cast integration with a floor model, projection to
// a 2-D occupancy grid and the list of occupied voxels. The node (nodes/octomap_mapper*.cpp)
// only converts messages and calls this class.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace sos_cpp {
namespace map {

struct Point3 {
  float x, y, z;
};

struct MapParams {
  double resolution = 0.05;       // m, voxel edge (0.01..0.5)
  double max_range = 4.0;         // m, beyond this a ray only clears space (<=0: unlimited)
  double prob_hit = 0.7;          // sensor model: P(occupied | hit), (0.5..1)
  double prob_miss = 0.4;         // sensor model: P(occupied | pass-through), (0..0.5)
  double clamp_min = 0.12;        // occupancy clamping thresholds (probabilities)
  double clamp_max = 0.97;
  double occupancy_threshold = 0.5;
  // Floor model: end points at or below floor_max_z (m, world frame) are floor and clear their
  // voxel instead of marking it, so the floor never becomes an obstacle while small objects
  // standing on it (taller than floor_max_z) do.
  double floor_max_z = 0.025;
  // Projection band (m): occupied voxels whose centre lies in [obstacle_min_z, obstacle_max_z]
  // block the base; free voxels below free_max_z mark a cell as seen free.
  double obstacle_min_z = 0.03;
  double obstacle_max_z = 1.0;
  double free_max_z = 0.1;
};

// Row-major 2-D grid with nav_msgs/OccupancyGrid conventions: -1 unknown, 0 free, 100 occupied,
// cell (i, j) at x = origin_x + (i + 0.5) * resolution, row j along y.
struct Grid2D {
  double origin_x = 0.0, origin_y = 0.0, resolution = 0.05;
  int width = 0, height = 0;
  std::vector<int8_t> data;
  int8_t at(int i, int j) const { return data[static_cast<size_t>(j) * width + i]; }
};

struct Voxel {
  double x, y, z, size;
};

struct InsertStats {
  size_t points_in = 0;       // points offered
  size_t points_invalid = 0;  // NaN / inf, skipped
  size_t points_floor = 0;    // end points taken as floor (cleared)
  size_t points_clipped = 0;  // beyond max_range (ray cleared only)
  size_t points_used = 0;     // end points marked occupied
};

class OctoMap {
 public:
  explicit OctoMap(const MapParams& params = MapParams());
  ~OctoMap();
  OctoMap(const OctoMap&) = delete;
  OctoMap& operator=(const OctoMap&) = delete;

  const MapParams& params() const { return params_; }

  // Integrate one scan: points and sensor origin in the world frame (z up, floor at z = 0).
  // Invalid points are counted and skipped; throws std::invalid_argument for a non-finite origin.
  InsertStats insert(const std::vector<Point3>& points, const Point3& origin);

  // Project the tree to a grid. With bounds (min_x < max_x) the grid covers them, else the
  // tree's bounding box; cell size is the voxel resolution.
  Grid2D project(double min_x = 0, double min_y = 0, double max_x = 0, double max_y = 0) const;

  std::vector<Voxel> occupiedVoxels(double min_z, double max_z) const;

  // Occupancy query of the voxel holding (x, y, z): -1 unknown, 0 free, 1 occupied.
  int query(double x, double y, double z) const;

  bool save(const std::string& path, std::string* message) const;  // binary .bt
  bool load(const std::string& path, std::string* message);
  void reset();
  size_t memoryBytes() const;
  size_t leafCount() const;

 private:
  MapParams params_;
  std::unique_ptr<octomap::OcTree> tree_;
};

// Checks a parameter set; returns an empty string when valid, else a message naming the field.
std::string validate(const MapParams& p);

}  // namespace map
}  // namespace sos_cpp
