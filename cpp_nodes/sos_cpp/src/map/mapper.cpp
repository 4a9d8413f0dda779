#include "sos_cpp/map/mapper.h"

#include <cmath>
#include <stdexcept>

namespace sos_cpp {
namespace map {

namespace {

template <typename F>
void eachParam(MapperParams& p, F&& f) {
  MapParams& m = p.map;
  f("resolution", m.resolution, 0.01, 0.5, "m");
  f("sensor_model/max_range", m.max_range, 0.0, 20.0, "m (0 = unlimited)");
  f("sensor_model/hit", m.prob_hit, 0.5, 1.0, "");
  f("sensor_model/miss", m.prob_miss, 0.0, 0.5, "");
  f("sensor_model/min", m.clamp_min, 0.0, 1.0, "");
  f("sensor_model/max", m.clamp_max, 0.0, 1.0, "");
  f("floor/max_z", m.floor_max_z, -0.5, 0.5, "m");
  f("projection/obstacle_min_z", m.obstacle_min_z, -1.0, 3.0, "m");
  f("projection/obstacle_max_z", m.obstacle_max_z, -1.0, 3.0, "m");
  f("projection/free_max_z", m.free_max_z, -1.0, 3.0, "m");
  f("point_stride", p.point_stride, 1, 16, "");
  f("insert/min_translation", p.min_translation, 0.0, 10.0, "m");
  f("insert/min_rotation", p.min_rotation, 0.0, 3.15, "rad");
  f("footprint/radius", p.footprint_radius, 0.0, 2.0, "m");
  f("footprint/initial_radius", p.initial_footprint_radius, 0.0, 2.0, "m");
}

uint64_t key(int64_t i, int64_t j) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(i)) << 32) | static_cast<uint32_t>(j);
}

double yaw(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

}  // namespace

MapperParams readMapperParams(const sos::ParamReader& r, MapperParams p) {
  eachParam(p, [&](const char* name, auto& field, double lo, double hi, const char* unit) {
    sos::params::number(r, name, &field, lo, hi, unit);
  });
  std::vector<double> b;
  if (r.get("projection/bounds", &b)) {
    if (!b.empty() && (b.size() != 4 || !(b[0] < b[2] && b[1] < b[3]))) {
      throw sos::ParamError(sos::params::describe(r, "projection/bounds") +
                            " must be [] or [min_x, min_y, max_x, max_y] with min < max");
    }
    for (size_t k = 0; k < 4; ++k) p.bounds[k] = b.empty() ? 0.0 : b[k];
  }
  const std::string err = validate(p.map);
  if (!err.empty()) throw sos::ParamError(r.where() + err);
  return p;
}

std::vector<std::string> mapperParamNames() {
  std::vector<std::string> out{"projection/bounds"};
  MapperParams p;
  eachParam(p, [&](const char* name, auto&, double, double, const char*) { out.push_back(name); });
  return out;
}

Mapper::Mapper(const MapperParams& params) : params_(params), map_(params.map) {
  if (params_.point_stride < 1) throw std::invalid_argument("point_stride must be >= 1");
}

bool Mapper::wants(const Eigen::Isometry3d& T) const {
  if (!have_last_) return true;
  const double moved = std::hypot(T.translation().x() - last_.translation().x(),
                                  T.translation().y() - last_.translation().y());
  const double turned = std::fabs(std::remainder(yaw(T) - yaw(last_), 2 * M_PI));
  return moved >= params_.min_translation || turned >= params_.min_rotation;
}

MapperInsert Mapper::insert(const std::vector<Point3>& cloud, size_t width, size_t height,
                            const Eigen::Isometry3d& T_map_sensor, const Eigen::Isometry3d* T_map_base,
                            bool force) {
  if (width * height != cloud.size()) {
    throw std::invalid_argument("a cloud of " + std::to_string(width) + " x " +
                                std::to_string(height) + " holds " + std::to_string(width * height) +
                                " points, not " + std::to_string(cloud.size()));
  }
  const Eigen::Isometry3d& gate = T_map_base ? *T_map_base : T_map_sensor;
  MapperInsert out;
  if (!force && !wants(gate)) return out;
  const size_t s = static_cast<size_t>(params_.point_stride);
  std::vector<Point3> pts;
  pts.reserve((width / s + 1) * (height / s + 1));
  for (size_t r = 0; r < height; r += s) {
    for (size_t c = 0; c < width; c += s) {
      const Point3& p = cloud[r * width + c];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const Eigen::Vector3d w = T_map_sensor * Eigen::Vector3d(p.x, p.y, p.z);
      pts.push_back({static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z())});
    }
  }
  const Eigen::Vector3d o = T_map_sensor.translation();
  out.stats = map_.insert(pts, {static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z())});
  out.points = pts.size();
  out.inserted = true;
  if (T_map_base) {
    const Eigen::Vector3d b = T_map_base->translation();
    if (clouds_ == 0) markFree(b.x(), b.y(), params_.initial_footprint_radius);
    markFree(b.x(), b.y(), params_.footprint_radius);
  }
  have_last_ = true;
  last_ = gate;
  ++clouds_;
  return out;
}

void Mapper::markFree(double x, double y, double radius) {
  if (!(radius > 0) || !std::isfinite(x) || !std::isfinite(y)) return;
  const double res = params_.map.resolution;
  const int64_t i0 = static_cast<int64_t>(std::floor((x - radius) / res)) - 1;
  const int64_t i1 = static_cast<int64_t>(std::floor((x + radius) / res)) + 1;
  const int64_t j0 = static_cast<int64_t>(std::floor((y - radius) / res)) - 1;
  const int64_t j1 = static_cast<int64_t>(std::floor((y + radius) / res)) + 1;
  for (int64_t j = j0; j <= j1; ++j) {
    for (int64_t i = i0; i <= i1; ++i) {
      const double cx = (i + 0.5) * res - x, cy = (j + 0.5) * res - y;
      if (cx * cx + cy * cy <= radius * radius) free_cells_.insert(key(i, j));
    }
  }
}

Grid2D Mapper::grid() const {
  const double* b = params_.bounds;
  Grid2D g = map_.project(b[0], b[1], b[2], b[3]);
  if (g.data.empty()) return g;
  const int64_t oi = std::llround(g.origin_x / g.resolution), oj = std::llround(g.origin_y / g.resolution);
  for (uint64_t k : free_cells_) {
    const int64_t i = static_cast<int32_t>(k >> 32) - oi, j = static_cast<int32_t>(k & 0xffffffffu) - oj;
    if (i < 0 || j < 0 || i >= g.width || j >= g.height) continue;
    int8_t& cell = g.data[static_cast<size_t>(j) * g.width + i];
    if (cell == -1) cell = 0;
  }
  return g;
}

void Mapper::reset() {
  map_.reset();
  free_cells_.clear();
  have_last_ = false;
  clouds_ = 0;
}

}  // namespace map
}  // namespace sos_cpp
