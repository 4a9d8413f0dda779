// What the octomap_mapper node and octomap_mapper_tool's serve mode (the lockstep missions' map)
// both do with a depth cloud: decide whether to insert it (the base moved or turned enough since
// the last inserted one), take every n-th row and column, move the points from the sensor frame
// into the map frame, integrate them (OctoMap), and project the map with the cells under the
// robot's footprint free.
#pragma once

#include "sos_cpp/map/octo_map.h"
#include "sos_cpp/params.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

namespace sos_cpp {
namespace map {

struct MapperParams {
  MapParams map;
  int point_stride = 2;                  // every n-th row and column (n-th point when unorganized); 1-16
  // Insertion gate: a cloud is inserted when the base moved min_translation (m, horizontally) or
  // turned min_rotation (rad) since the last inserted cloud; 0 = every cloud.
  double min_translation = 0.3;          // m, 0-10
  double min_rotation = 0.35;            // rad, 0-3.15
  // The camera cannot see the floor under and just ahead of the base, but the base stands there:
  // unknown cells within these radii of the base are free (occupied ones stay occupied).
  double footprint_radius = 0.2;         // m, at every inserted cloud; 0-2
  double initial_footprint_radius = 0.3; // m, at the first inserted cloud (the start pose); 0-2
  double bounds[4] = {0, 0, 0, 0};       // m, projection [min_x, min_y, max_x, max_y]; all 0 = the tree's box
};

// Reads every MapperParams field from `r` (config/octomap_mapper.yaml names) and checks it;
// throws sos::ParamError naming the first bad one.
MapperParams readMapperParams(const sos::ParamReader& r, MapperParams p = MapperParams());
std::vector<std::string> mapperParamNames();

struct MapperInsert {
  bool inserted = false;  // false: the gate said the base has not moved enough
  size_t points = 0;      // points taken by the stride
  InsertStats stats;
};

class Mapper {
 public:
  // Throws std::invalid_argument naming a bad parameter.
  explicit Mapper(const MapperParams& params);

  // Would a cloud taken with the base at `T_map_base` be inserted? (Always before the first.)
  bool wants(const Eigen::Isometry3d& T_map_base) const;

  // A cloud in the sensor frame, `width` x `height` row-major (height 1: unorganized), NaN = no
  // return, seen from `T_map_sensor` with the base at `T_map_base`. With `base` null the
  // footprint is not marked and the gate measures the sensor's motion; `force` skips the gate.
  // Throws std::invalid_argument when width * height is not the number of points.
  MapperInsert insert(const std::vector<Point3>& cloud, size_t width, size_t height,
                      const Eigen::Isometry3d& T_map_sensor, const Eigen::Isometry3d* T_map_base,
                      bool force = false);

  // Unknown cells whose centre lies within `radius` of (x, y) are free from now on.
  void markFree(double x, double y, double radius);

  Grid2D grid() const;  // the projection over params.bounds with the free cells applied
  void reset();         // empty map, no free cells, the gate open
  const OctoMap& octomap() const { return map_; }
  OctoMap& octomap() { return map_; }
  const MapperParams& params() const { return params_; }
  size_t clouds() const { return clouds_; }

 private:
  MapperParams params_;
  OctoMap map_;
  bool have_last_ = false;
  Eigen::Isometry3d last_ = Eigen::Isometry3d::Identity();  // gate pose of the last insert
  std::unordered_set<uint64_t> free_cells_;                 // global (i, j) cell keys
  size_t clouds_ = 0;
};

}  // namespace map
}  // namespace sos_cpp
