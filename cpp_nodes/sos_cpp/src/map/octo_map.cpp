#include "sos_cpp/map/octo_map.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sos_cpp {
namespace map {

namespace {

bool finite(const Point3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace

std::string validate(const MapParams& p) {
  std::ostringstream err;
  if (!(p.resolution >= 0.005 && p.resolution <= 1.0))
    err << "resolution must be in [0.005, 1] m, got " << p.resolution << "; ";
  if (!(p.prob_hit > 0.5 && p.prob_hit < 1.0))
    err << "sensor_model/hit must be in (0.5, 1), got " << p.prob_hit << "; ";
  if (!(p.prob_miss > 0.0 && p.prob_miss < 0.5))
    err << "sensor_model/miss must be in (0, 0.5), got " << p.prob_miss << "; ";
  if (!(p.clamp_min > 0.0 && p.clamp_min < p.clamp_max && p.clamp_max < 1.0))
    err << "sensor_model/min, max must satisfy 0 < min < max < 1; ";
  if (!(p.obstacle_min_z < p.obstacle_max_z))
    err << "obstacle_min_z must be below obstacle_max_z; ";
  if (p.obstacle_min_z < p.floor_max_z)
    err << "obstacle_min_z must not be below floor_max_z (the floor would block the base); ";
  return err.str();
}

OctoMap::OctoMap(const MapParams& params) : params_(params) {
  const std::string err = validate(params_);
  if (!err.empty()) throw std::invalid_argument("map parameters: " + err);
  tree_.reset(new octomap::OcTree(params_.resolution));
  tree_->setProbHit(params_.prob_hit);
  tree_->setProbMiss(params_.prob_miss);
  tree_->setClampingThresMin(params_.clamp_min);
  tree_->setClampingThresMax(params_.clamp_max);
  tree_->setOccupancyThres(params_.occupancy_threshold);
}

OctoMap::~OctoMap() = default;

InsertStats OctoMap::insert(const std::vector<Point3>& points, const Point3& origin) {
  if (!finite(origin)) throw std::invalid_argument("sensor origin is not finite");
  InsertStats st;
  st.points_in = points.size();
  const octomap::point3d o(origin.x, origin.y, origin.z);
  // One update per voxel and scan (as octomap_server does): occupied end points win over free
  // rays crossing the same voxel, so thin objects are not erased by their own scan.
  octomap::KeySet free_cells, occupied_cells, end_cells;
  octomap::KeyRay ray;
  const double max_range = params_.max_range;
  for (const Point3& p : points) {
    if (!finite(p)) {
      ++st.points_invalid;
      continue;
    }
    octomap::point3d e(p.x, p.y, p.z);
    const bool clipped = max_range > 0 && (e - o).norm() > max_range;
    if (clipped) {
      e = o + (e - o).normalized() * static_cast<float>(max_range);
      ++st.points_clipped;
    }
    octomap::OcTreeKey key;
    if (!tree_->coordToKeyChecked(e, key)) continue;
    // One ray per end voxel: a close surface returns hundreds of points per voxel, and their
    // rays cross nearly the same voxels (octomap's "discretize" mode).
    const bool first = end_cells.insert(key).second;
    if (first && tree_->computeRayKeys(o, e, ray)) free_cells.insert(ray.begin(), ray.end());
    if (clipped) continue;
    if (p.z <= params_.floor_max_z) {
      free_cells.insert(key);  // seen floor: free, never an obstacle
      ++st.points_floor;
    } else {
      occupied_cells.insert(key);
      ++st.points_used;
    }
  }
  for (const auto& k : free_cells)
    if (!occupied_cells.count(k)) tree_->updateNode(k, false, true);
  for (const auto& k : occupied_cells) tree_->updateNode(k, true, true);
  tree_->updateInnerOccupancy();
  return st;
}

Grid2D OctoMap::project(double min_x, double min_y, double max_x, double max_y) const {
  Grid2D g;
  const double res = params_.resolution;
  g.resolution = res;
  if (!(min_x < max_x && min_y < max_y)) {
    if (tree_->size() == 0) return g;
    double x0, y0, z0, x1, y1, z1;
    tree_->getMetricMin(x0, y0, z0);
    tree_->getMetricMax(x1, y1, z1);
    min_x = x0, min_y = y0, max_x = x1, max_y = y1;
  }
  // Align cells with voxel columns so each voxel maps to whole cells.
  g.origin_x = std::floor(min_x / res + 1e-6) * res;
  g.origin_y = std::floor(min_y / res + 1e-6) * res;
  g.width = std::max(0, static_cast<int>(std::ceil((max_x - g.origin_x) / res - 1e-6)));
  g.height = std::max(0, static_cast<int>(std::ceil((max_y - g.origin_y) / res - 1e-6)));
  g.data.assign(static_cast<size_t>(g.width) * g.height, -1);
  if (g.data.empty()) return g;

  // One pass over the leaves; an obstacle anywhere in the band blocks the whole column, so
  // occupied marks are kept apart and win over free ones at the end.
  std::vector<uint8_t> occ(g.data.size(), 0);
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const double h = it.getSize() / 2.0;
    const double z = it.getZ();
    const bool is_occ = tree_->isNodeOccupied(*it);
    if (is_occ ? !(z + h > params_.obstacle_min_z && z - h < params_.obstacle_max_z)
               : !(z - h < params_.free_max_z && z + h > -res))
      continue;
    const double cx = it.getX(), cy = it.getY();
    const int i0 = std::max(0, static_cast<int>(std::floor((cx - h - g.origin_x) / res + 1e-6)));
    const int i1 = std::min(g.width, static_cast<int>(std::floor((cx + h - g.origin_x) / res + 1e-6)));
    const int j0 = std::max(0, static_cast<int>(std::floor((cy - h - g.origin_y) / res + 1e-6)));
    const int j1 = std::min(g.height, static_cast<int>(std::floor((cy + h - g.origin_y) / res + 1e-6)));
    for (int j = j0; j < j1; ++j)
      for (int i = i0; i < i1; ++i) {
        const size_t k = static_cast<size_t>(j) * g.width + i;
        if (is_occ)
          occ[k] = 1;
        else
          g.data[k] = 0;
      }
  }
  for (size_t k = 0; k < occ.size(); ++k)
    if (occ[k]) g.data[k] = 100;
  return g;
}

std::vector<Voxel> OctoMap::occupiedVoxels(double min_z, double max_z) const {
  std::vector<Voxel> out;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double z = it.getZ();
    if (z < min_z || z > max_z) continue;
    out.push_back({it.getX(), it.getY(), z, it.getSize()});
  }
  return out;
}

int OctoMap::query(double x, double y, double z) const {
  const octomap::OcTreeNode* n = tree_->search(x, y, z);
  if (!n) return -1;
  return tree_->isNodeOccupied(n) ? 1 : 0;
}

bool OctoMap::save(const std::string& path, std::string* message) const {
  std::ofstream f(path, std::ios_base::out | std::ios_base::binary);
  if (!f.is_open()) {
    if (message) *message = "cannot open '" + path + "' for writing";
    return false;
  }
  if (!tree_->writeBinary(f)) {
    if (message) *message = "failed to write OcTree to '" + path + "'";
    return false;
  }
  if (message) {
    std::ostringstream m;
    m << "saved " << tree_->getNumLeafNodes() << " leaves to " << path;
    *message = m.str();
  }
  return true;
}

bool OctoMap::load(const std::string& path, std::string* message) {
  std::ifstream f(path, std::ios_base::in | std::ios_base::binary);
  if (!f.is_open()) {
    if (message) *message = "cannot open '" + path + "'";
    return false;
  }
  octomap::OcTree t(params_.resolution);
  if (!t.readBinary(f)) {
    if (message) *message = "'" + path + "' is not a binary OcTree (.bt)";
    return false;
  }
  if (std::fabs(t.getResolution() - params_.resolution) > 1e-9) {
    if (message) *message = "resolution of '" + path + "' differs from the map's";
    return false;
  }
  tree_->swapContent(t);
  if (message) *message = "loaded " + path;
  return true;
}

void OctoMap::reset() { tree_->clear(); }

size_t OctoMap::memoryBytes() const { return tree_->memoryUsage(); }

size_t OctoMap::leafCount() const { return tree_->getNumLeafNodes(); }

}  // namespace map
}  // namespace sos_cpp
