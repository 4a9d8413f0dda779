// Unit tests of sos_cpp::map::Mapper, the insertion path of the octomap_mapper node and of
// octomap_mapper_tool's serve mode (no master needed).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "sos_cpp/map/mapper.h"
#include "sos_cpp/yaml_params.h"

using namespace sos_cpp::map;

namespace {

// The base at (x, y, yaw) on the floor; the camera 2.5 cm ahead and 0.45 m up, looking along the
// base's x axis (optical frame: z forward, x right, y down): a wall 2 m ahead of the camera is in
// the middle of a 5 cm cell.
Eigen::Isometry3d base(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, 0.0));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

Eigen::Isometry3d camera(const Eigen::Isometry3d& b) {
  Eigen::Matrix3d optical;  // columns: optical x, y, z in base axes
  optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(0.025, 0.0, 0.45));
  t.rotate(optical);
  return b * t;
}

// An organized w x h view of a wall `d` m ahead of the camera (z 0.05-0.9 m in the map), NaN
// where the rows would see above it.
std::vector<Point3> wallView(int w, int h, double d) {
  std::vector<Point3> p;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const float x = -0.6f + 1.2f * c / (w - 1), y = -0.4f + 0.8f * r / (h - 1);
      p.push_back({x, y, static_cast<float>(d)});
    }
  p[0].x = std::numeric_limits<float>::quiet_NaN();  // a pixel without depth
  return p;
}

// Whether a cell within one cell of (x, y) holds `value`.
bool near(const Grid2D& g, double x, double y, int value);

int cell(const Grid2D& g, double x, double y) {
  const int i = static_cast<int>(std::floor((x - g.origin_x) / g.resolution));
  const int j = static_cast<int>(std::floor((y - g.origin_y) / g.resolution));
  if (i < 0 || j < 0 || i >= g.width || j >= g.height) return -2;
  return g.at(i, j);
}

bool near(const Grid2D& g, double x, double y, int value) {
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di)
      if (cell(g, x + di * g.resolution, y + dj * g.resolution) == value) return true;
  return false;
}

MapperParams bounded() {
  MapperParams p;
  p.bounds[0] = -3, p.bounds[1] = -3, p.bounds[2] = 3, p.bounds[3] = 3;
  return p;
}

}  // namespace

// Whether the second cloud is inserted after the base moved (dx, dyaw) from the first one.
struct Gate {
  double dx, dyaw, min_translation, min_rotation;
  bool inserted;
};

class MapperGate : public testing::TestWithParam<Gate> {};

TEST_P(MapperGate, InsertsWhenTheBaseMovedOrTurnedEnough) {
  const Gate& g = GetParam();
  MapperParams p = bounded();
  p.min_translation = g.min_translation;
  p.min_rotation = g.min_rotation;
  Mapper m(p);
  const auto b0 = base(0, 0, 3.1), b1 = base(g.dx, 0, 3.1 + g.dyaw);  // across +-pi
  EXPECT_TRUE(m.wants(b0));  // nothing inserted yet
  ASSERT_TRUE(m.insert(wallView(16, 12, 2.0), 16, 12, camera(b0), &b0).inserted);
  EXPECT_EQ(m.wants(b1), g.inserted);
  EXPECT_EQ(m.insert(wallView(16, 12, 2.0), 16, 12, camera(b1), &b1).inserted, g.inserted);
  EXPECT_EQ(m.clouds(), g.inserted ? 2u : 1u);
  EXPECT_TRUE(m.insert(wallView(16, 12, 2.0), 16, 12, camera(b1), &b1, true).inserted);  // forced
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MapperGate,
    testing::Values(Gate{0.1, 0.0, 0.3, 0.35, false},   // SimPorts' gate: too little
                    Gate{0.31, 0.0, 0.3, 0.35, true},   // moved
                    Gate{0.0, 0.36, 0.3, 0.35, true},   // turned, across +-pi
                    Gate{0.0, -0.36, 0.3, 0.35, true},
                    Gate{0.2, 0.3, 0.3, 0.35, false},   // a bit of both is neither
                    Gate{0.0, 0.0, 0.0, 0.0, true}));   // 0: every cloud

TEST(Mapper, SensorFrameCloudLandsWhereTheWorldScanDoes) {
  const auto b = base(0.5, -0.2, 0.4);
  const Eigen::Isometry3d cam = camera(b);
  MapperParams p = bounded();
  p.point_stride = 1;
  p.footprint_radius = p.initial_footprint_radius = 0.0;
  Mapper m(p);
  const std::vector<Point3> view = wallView(40, 30, 2.0);
  const MapperInsert r = m.insert(view, 40, 30, cam, &b);
  EXPECT_EQ(r.points, view.size() - 1);  // the NaN pixel is skipped
  OctoMap world(p.map);
  std::vector<Point3> pts;
  for (const auto& v : view) {
    if (!std::isfinite(v.x)) continue;
    const Eigen::Vector3d w = cam * Eigen::Vector3d(v.x, v.y, v.z);
    pts.push_back({static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z())});
  }
  const Eigen::Vector3d o = cam.translation();
  world.insert(pts, {static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z())});
  const Grid2D a = m.grid(), g = world.project(-3, -3, 3, 3);
  EXPECT_EQ(a.data, g.data);
  const Eigen::Vector3d ahead = b * Eigen::Vector3d(2.025, 0.0, 0.0);
  EXPECT_TRUE(near(a, ahead.x(), ahead.y(), 100));  // the wall, 2 m ahead of the camera
  EXPECT_THROW(m.insert(view, 40, 29, cam, &b, true), std::invalid_argument);
}

TEST(Mapper, StrideTakesEveryNthRowAndColumn) {
  MapperParams p = bounded();
  p.min_translation = p.min_rotation = 0.0;
  Mapper m(p);  // stride 2
  const auto b = base(0, 0, 0);
  EXPECT_EQ(m.insert(wallView(16, 12, 2.0), 16, 12, camera(b), &b).points, 8u * 6u - 1u);
  EXPECT_EQ(m.insert(wallView(16, 12, 2.0), 192, 1, camera(b), &b).points, 96u - 1u);  // unorganized
}

TEST(Mapper, FootprintClearsUnknownCellsNotObstacles) {
  MapperParams p = bounded();
  p.min_translation = p.min_rotation = 0.0;
  Mapper m(p);
  const auto start = base(0, 0, 0), later = base(1.0, 0, 0);
  m.insert(wallView(16, 12, 2.0), 16, 12, camera(start), &start);
  Grid2D g = m.grid();
  EXPECT_EQ(cell(g, -0.27, 0.01), 0);   // within the start's 0.3 m
  EXPECT_EQ(cell(g, -0.33, 0.01), -1);
  EXPECT_EQ(cell(g, 2.025, -0.04), 100);  // the wall (every 2nd column: one at y = -0.04)
  m.markFree(2.025, 0.0, 0.2);
  g = m.grid();
  EXPECT_EQ(cell(g, 2.025, -0.04), 100);  // an obstacle stays one
  EXPECT_EQ(cell(g, 2.125, 0.01), 0);    // behind the wall: was unknown
  m.insert(wallView(16, 12, 2.0), 16, 12, camera(later), &later);
  g = m.grid();
  EXPECT_EQ(cell(g, 1.0, 0.17), 0);    // within 0.2 m of the later pose
  EXPECT_EQ(cell(g, 1.0, 0.27), -1);   // the start radius is for the start only
  const auto no_base = m.insert(wallView(16, 12, 2.0), 16, 12, camera(base(-2, 0, 0)), nullptr);
  EXPECT_TRUE(no_base.inserted);
  EXPECT_EQ(cell(m.grid(), -2.0, 0.01), -1);  // no base pose: no footprint
  m.reset();
  EXPECT_EQ(cell(m.grid(), 0.0, 0.01), -1);
  EXPECT_EQ(m.clouds(), 0u);
  EXPECT_TRUE(m.wants(later));
}

TEST(MapperParams, ThePackageConfigHoldsTheSimPortsValues) {
  const MapperParams p = readMapperParams(sos::YamlParams(std::string(SOS_CONFIG_DIR) + "/octomap_mapper.yaml"));
  EXPECT_EQ(p.point_stride, 2);
  EXPECT_DOUBLE_EQ(p.min_translation, 0.3);
  EXPECT_DOUBLE_EQ(p.min_rotation, 0.35);
  EXPECT_DOUBLE_EQ(p.footprint_radius, 0.2);
  EXPECT_DOUBLE_EQ(p.initial_footprint_radius, 0.3);
  EXPECT_DOUBLE_EQ(p.map.floor_max_z, 0.025);
  EXPECT_DOUBLE_EQ(p.bounds[2], 12.0);
}

TEST(MapperParams, BadValuesAreRefusedByName) {
  const std::string dir = testing::TempDir();
  auto error = [&](const std::string& text) -> std::string {
    const std::string path = dir + "/mapper_params.yaml";
    std::ofstream(path) << text;
    try {
      readMapperParams(sos::YamlParams(path));
    } catch (const sos::ParamError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error("point_stride: 3\n"), "");
  EXPECT_NE(error("point_stride: 0\n").find("point_stride = 0"), std::string::npos);
  EXPECT_NE(error("insert:\n  min_rotation: 7\n").find("insert/min_rotation"), std::string::npos);
  EXPECT_NE(error("projection:\n  bounds: [1, 2, 3]\n").find("projection/bounds"), std::string::npos);
  EXPECT_NE(error("projection:\n  bounds: \"[]\"\n").find("projection/bounds"), std::string::npos);
  EXPECT_NE(error("sensor_model:\n  hit: 0.4\n").find("sensor_model/hit"), std::string::npos);
  EXPECT_EQ(error("projection:\n  bounds: []\n"), "");
}
