// Point types, input checks and PCD loading shared by the near-recognition library.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <stdexcept>
#include <string>

namespace sos {
namespace near {

using PointT = pcl::PointXYZRGBA;
using Cloud = pcl::PointCloud<PointT>;

// Bad input (empty, all-NaN, colourless cloud, unreadable file): callers report e.what()
// to the user; it is never a programming error.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The finite points of `in` (organized clouds carry NaN for pixels without depth).
// Throws InputError when `in` is empty or has no finite point.
Cloud::Ptr finitePoints(const Cloud& in);

// `in` on a voxel grid of `leaf` metres (one point per voxel); `in` itself when leaf <= 0.
Cloud::Ptr voxelDownsample(const Cloud::Ptr& in, float leaf);

// Loads a PCD file with x, y, z and rgb/rgba fields. Throws InputError with a sentence
// naming the file when it is missing, unreadable, or has no colour.
Cloud::Ptr loadPcd(const std::string& path);

// Milliseconds since construction: wall clock, and CPU time of the process (all threads),
// which on a shared machine measures the work rather than the wait.
class Stopwatch {
 public:
  Stopwatch();
  double ms() const;
  double cpuMs() const;

 private:
  long long start_ns_;
  long long start_cpu_ns_;
};

}  // namespace near
}  // namespace sos
