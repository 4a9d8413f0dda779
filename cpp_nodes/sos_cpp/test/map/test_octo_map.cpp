// Unit tests of the ROS-free OctoMap core (no master needed).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "sos_cpp/map/octo_map.h"
#include "sos_cpp/map/scan_file.h"

using namespace sos_cpp::map;

namespace {

const Point3 kOrigin{0.f, 0.f, 0.45f};

// A wall x = wx spanning y in [-1, 1], z in [0, 1], sampled every 2 cm.
std::vector<Point3> wall(float wx) {
  std::vector<Point3> p;
  for (float y = -1.f; y <= 1.f; y += 0.02f)
    for (float z = 0.f; z <= 1.f; z += 0.02f) p.push_back({wx, y, z});
  return p;
}

// Floor z = 0 over x in [x0, x1], y in [-0.5, 0.5].
std::vector<Point3> floorPatch(float x0, float x1) {
  std::vector<Point3> p;
  for (float x = x0; x <= x1; x += 0.02f)
    for (float y = -0.5f; y <= 0.5f; y += 0.02f) p.push_back({x, y, 0.f});
  return p;
}

int cell(const Grid2D& g, double x, double y) {
  const int i = static_cast<int>(std::floor((x - g.origin_x) / g.resolution));
  const int j = static_cast<int>(std::floor((y - g.origin_y) / g.resolution));
  if (i < 0 || j < 0 || i >= g.width || j >= g.height) return -2;
  return g.at(i, j);
}

}  // namespace

TEST(OctoMap, WallIsOccupiedAndRayIsFree) {
  OctoMap m;
  InsertStats st;
  for (int k = 0; k < 3; ++k) st = m.insert(wall(2.0f), kOrigin);
  EXPECT_EQ(st.points_invalid, 0u);
  EXPECT_GT(st.points_used, 1000u);
  EXPECT_EQ(m.query(2.0, 0.0, 0.5), 1);
  EXPECT_EQ(m.query(1.0, 0.0, 0.45), 0);
  EXPECT_EQ(m.query(3.0, 0.0, 0.5), -1);  // behind the wall: never seen
  Grid2D g = m.project(-0.5, -1.5, 3.5, 1.5);
  EXPECT_EQ(g.width, 80);
  EXPECT_EQ(g.height, 60);
  EXPECT_EQ(cell(g, 2.01, 0.01), 100);
  EXPECT_EQ(cell(g, 3.0, 0.0), -1);
  // The rays stay above the free band near the sensor, so only the wall is known there.
  EXPECT_FALSE(m.occupiedVoxels(0.0, 1.0).empty());
}

TEST(OctoMap, FloorStaysFreeAndIsSeen) {
  OctoMap m;
  for (int k = 0; k < 3; ++k) m.insert(floorPatch(0.5f, 3.0f), kOrigin);
  Grid2D g = m.project();
  int occupied = 0, free_cells = 0;
  for (int8_t c : g.data) occupied += c == 100, free_cells += c == 0;
  EXPECT_EQ(occupied, 0);
  EXPECT_GT(free_cells, 50 * 20 * 0.9);
  EXPECT_EQ(cell(g, 1.5, 0.1), 0);
  EXPECT_TRUE(m.occupiedVoxels(-1.0, 2.0).empty());
}

TEST(OctoMap, SmallFloorObjectIsAnObstacle) {
  OctoMap m;
  std::vector<Point3> p = floorPatch(0.5f, 3.0f);
  // a 10 cm cube at x = 1.5: its front face
  for (float y = -0.05f; y <= 0.05f; y += 0.01f)
    for (float z = 0.03f; z <= 0.1f; z += 0.01f) p.push_back({1.45f, y, z});
  for (int k = 0; k < 3; ++k) m.insert(p, kOrigin);
  Grid2D g = m.project();
  EXPECT_EQ(cell(g, 1.46, 0.0), 100);
  EXPECT_EQ(cell(g, 1.0, 0.3), 0);
}

TEST(OctoMap, InvalidPointsAreSkippedAndCounted) {
  OctoMap m;
  std::vector<Point3> p = wall(2.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  p.push_back({nan, 0.f, 0.f});
  p.push_back({1.f, std::numeric_limits<float>::infinity(), 0.f});
  InsertStats st = m.insert(p, kOrigin);
  EXPECT_EQ(st.points_invalid, 2u);
  std::vector<Point3> all_nan(100, Point3{nan, nan, nan});
  st = m.insert(all_nan, kOrigin);
  EXPECT_EQ(st.points_invalid, 100u);
  EXPECT_THROW(m.insert(p, Point3{nan, 0.f, 0.f}), std::invalid_argument);
}

TEST(OctoMap, MaxRangeOnlyClears) {
  MapParams prm;
  prm.max_range = 1.5;
  OctoMap m(prm);
  InsertStats st = m.insert(wall(2.0f), kOrigin);
  EXPECT_EQ(st.points_clipped, st.points_in);
  EXPECT_EQ(st.points_used, 0u);
  EXPECT_TRUE(m.occupiedVoxels(-10, 10).empty());
  EXPECT_EQ(m.query(1.0, 0.0, 0.45), 0);
  EXPECT_EQ(m.query(1.8, 0.0, 0.45), -1);
}

TEST(OctoMap, SaveLoadResetRoundTrip) {
  OctoMap m;
  m.insert(wall(2.0f), kOrigin);
  const std::string path = ::testing::TempDir() + "sos_map_test.bt";
  std::string msg;
  ASSERT_TRUE(m.save(path, &msg)) << msg;
  const size_t leaves = m.leafCount();
  m.reset();
  EXPECT_EQ(m.leafCount(), 0u);
  EXPECT_EQ(m.query(2.0, 0.0, 0.5), -1);
  EXPECT_TRUE(m.project().data.empty());
  ASSERT_TRUE(m.load(path, &msg)) << msg;
  EXPECT_EQ(m.leafCount(), leaves);
  EXPECT_EQ(m.query(2.0, 0.0, 0.5), 1);
  EXPECT_FALSE(m.save("/nonexistent_dir/x.bt", &msg));
  EXPECT_NE(msg.find("cannot open"), std::string::npos);
  EXPECT_FALSE(m.load("/nonexistent_dir/x.bt", &msg));
  std::remove(path.c_str());
}

TEST(OctoMap, BadParametersAreRejectedByName) {
  MapParams p;
  p.prob_hit = 0.3;
  EXPECT_NE(validate(p).find("sensor_model/hit"), std::string::npos);
  EXPECT_THROW(OctoMap m(p), std::invalid_argument);
  p = MapParams();
  p.obstacle_min_z = 0.0;
  EXPECT_FALSE(validate(p).empty());
  EXPECT_TRUE(validate(MapParams()).empty());
}

TEST(ScanFile, RoundTripAndBadFiles) {
  std::vector<Scan> scans(2);
  scans[0].origin = kOrigin;
  scans[0].points = wall(2.0f);
  scans[1].origin = {1, 2, 3};
  const std::string path = ::testing::TempDir() + "sos_scans_test.bin";
  std::string msg;
  ASSERT_TRUE(writeScans(path, scans, &msg)) << msg;
  std::vector<Scan> back;
  ASSERT_TRUE(readScans(path, &back, &msg)) << msg;
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].points.size(), scans[0].points.size());
  EXPECT_FLOAT_EQ(back[1].origin.z, 3.f);
  EXPECT_FALSE(readScans("/nonexistent_dir/s.bin", &back, &msg));
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs("not a scan", f);
  std::fclose(f);
  EXPECT_FALSE(readScans(path, &back, &msg));
  EXPECT_NE(msg.find("SOSSCAN1"), std::string::npos);
  std::remove(path.c_str());
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
