#include "sos_cpp/near/cloud.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>

#include <time.h>

#include <chrono>
#include <cmath>
#include <fstream>

namespace sos {
namespace near {

Cloud::Ptr finitePoints(const Cloud& in) {
  if (in.empty()) throw InputError("the cloud is empty");
  Cloud::Ptr out(new Cloud);
  out->reserve(in.size());
  for (const auto& p : in.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out->push_back(p);
  }
  if (out->empty()) throw InputError("the cloud has no finite point (all NaN)");
  out->header = in.header;
  out->sensor_origin_ = in.sensor_origin_;
  out->sensor_orientation_ = in.sensor_orientation_;
  return out;
}

Cloud::Ptr voxelDownsample(const Cloud::Ptr& in, float leaf) {
  if (leaf <= 0.0f) return in;
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<PointT> grid;
  grid.setInputCloud(in);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*out);
  return out;
}

Cloud::Ptr loadPcd(const std::string& path) {
  if (!std::ifstream(path).good()) throw InputError("cannot read " + path + ": no such file");
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  if (reader.readHeader(path, header) != 0) {
    throw InputError(path + " is not a valid PCD file");
  }
  bool has_xyz = false, has_color = false;
  for (const auto& f : header.fields) {
    if (f.name == "z") has_xyz = true;
    if (f.name == "rgb" || f.name == "rgba") has_color = true;
  }
  if (!has_xyz) throw InputError(path + " has no x y z fields");
  if (!has_color) throw InputError(path + " has no colour (rgb/rgba field); recognition needs RGB-D");
  Cloud::Ptr cloud(new Cloud);
  if (reader.read(path, *cloud) != 0) throw InputError("cannot parse the points of " + path);
  return cloud;
}

namespace {

long long cpuNs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace

Stopwatch::Stopwatch()
    : start_ns_(std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::steady_clock::now().time_since_epoch())
                    .count()),
      start_cpu_ns_(cpuNs()) {}

double Stopwatch::cpuMs() const { return (cpuNs() - start_cpu_ns_) * 1e-6; }

double Stopwatch::ms() const {
  long long now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count();
  return (now - start_ns_) * 1e-6;
}

}  // namespace near
}  // namespace sos
