// sos_clusters FILE.pcd [--json OUT] [--roi X,Y,Z,R] [--leaf M] [--plane-distance M]
//   [--tolerance M] [--up X,Y,Z | --any-plane] [--max-tilt DEG] [--min-points N]
//   [--max-base-gap M] [--sor-k N] [--indices]: the floor (or
//   table) plane and the objects standing on it, as JSON. PCD frames are taken to be camera
//   optical frames held roughly upright, so the plane is searched within --max-tilt of "up" = -y;
//   without that prior a wall can be the dominant plane (table_scene_mug_stereo_textured.pcd).
//   --indices adds to each cluster the indices of the file's points in it (row * width + column
//   for an organised cloud), so image masks can be drawn from the clusters.
#include "sos_cpp/near/json.h"
#include "sos_cpp/near/segmentation.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

using namespace sos::near;

namespace {

int usage(const char* why) {
  std::cerr << "sos_clusters: " << why << "\n"
            << "usage: sos_clusters FILE.pcd [--json OUT] [--roi X,Y,Z,R] [--leaf M]"
               " [--plane-distance M] [--tolerance M] [--up X,Y,Z | --any-plane] [--max-tilt DEG]"
               " [--min-points N] [--max-base-gap M] [--sor-k N]"
               " [--indices]\n";
  return 2;
}

bool parseFloat(const std::string& s, float* out) {
  char* end = nullptr;
  *out = std::strtof(s.c_str(), &end);
  return end && *end == '\0' && !s.empty();
}

// The clusters are made of voxel centroids (SegmentationParams::voxel_leaf). PCL's VoxelGrid
// puts a point in voxel floor(p / leaf) of an absolute grid, and a centroid lies in its own
// voxel, so an input point belongs to the cluster that owns its voxel.
std::vector<std::vector<int>> clusterIndices(const Cloud& input, const SegmentationResult& r,
                                             float leaf) {
  const float inv = 1.0f / (leaf > 0.0f ? leaf : 1e-4f);  // no downsampling: the points themselves
  auto key = [inv](const PointT& p) {
    const int64_t i = static_cast<int64_t>(std::floor(p.x * inv)) & 0x1fffff;
    const int64_t j = static_cast<int64_t>(std::floor(p.y * inv)) & 0x1fffff;
    const int64_t k = static_cast<int64_t>(std::floor(p.z * inv)) & 0x1fffff;
    return (i << 42) | (j << 21) | k;
  };
  std::unordered_map<int64_t, int> owner;
  for (size_t c = 0; c < r.clusters.size(); ++c) {
    for (const auto& p : r.clusters[c].cloud->points) owner.emplace(key(p), static_cast<int>(c));
  }
  std::vector<std::vector<int>> out(r.clusters.size());
  for (size_t i = 0; i < input.size(); ++i) {
    const PointT& p = input[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    auto it = owner.find(key(p));
    if (it != owner.end()) out[it->second].push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string file, json_out;
  SegmentationParams params;
  params.up = Eigen::Vector3f(0.0f, -1.0f, 0.0f);
  params.max_tilt_deg = 45.0f;
  Roi roi;
  bool with_indices = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&](float* out) {
      if (i + 1 >= argc || !parseFloat(argv[i + 1], out)) return false;
      ++i;
      return true;
    };
    if (a == "--json") {
      if (i + 1 >= argc) return usage("--json needs a file name");
      json_out = argv[++i];
    } else if (a == "--roi") {
      if (i + 1 >= argc) return usage("--roi needs X,Y,Z,R");
      std::stringstream ss(argv[++i]);
      std::string part;
      float v[4];
      int k = 0;
      while (std::getline(ss, part, ',') && k < 4) {
        if (!parseFloat(part, &v[k++])) return usage("--roi needs four numbers X,Y,Z,R");
      }
      if (k != 4) return usage("--roi needs four numbers X,Y,Z,R");
      roi.center = Eigen::Vector3f(v[0], v[1], v[2]);
      roi.radius = v[3];
    } else if (a == "--up") {
      if (i + 1 >= argc) return usage("--up needs X,Y,Z");
      std::stringstream ss(argv[++i]);
      std::string part;
      float v[3];
      int k = 0;
      while (std::getline(ss, part, ',') && k < 3) {
        if (!parseFloat(part, &v[k++])) return usage("--up needs three numbers X,Y,Z");
      }
      if (k != 3) return usage("--up needs three numbers X,Y,Z");
      params.up = Eigen::Vector3f(v[0], v[1], v[2]);
      if (params.up.norm() < 1e-3f) return usage("--up must not be zero (use --any-plane)");
    } else if (a == "--indices") {
      with_indices = true;
    } else if (a == "--any-plane") {
      params.up.setZero();
    } else if (a == "--max-tilt") {
      if (!value(&params.max_tilt_deg)) return usage("--max-tilt needs a number (deg)");
    } else if (a == "--leaf") {
      if (!value(&params.voxel_leaf)) return usage("--leaf needs a number (m)");
    } else if (a == "--plane-distance") {
      if (!value(&params.plane_distance)) return usage("--plane-distance needs a number (m)");
    } else if (a == "--min-points") {
      float v = 0.0f;
      if (!value(&v) || v < 1.0f) return usage("--min-points needs a number >= 1");
      params.min_cluster_points = static_cast<int>(v);
    } else if (a == "--sor-k") {
      float v = 0.0f;
      if (!value(&v) || v < 0.0f) return usage("--sor-k needs a number >= 0 (0 = no removal)");
      params.sor_mean_k = static_cast<int>(v);
    } else if (a == "--max-base-gap") {
      if (!value(&params.max_base_gap)) return usage("--max-base-gap needs a number (m)");
    } else if (a == "--tolerance") {
      if (!value(&params.cluster_tolerance)) return usage("--tolerance needs a number (m)");
    } else if (a == "-h" || a == "--help") {
      return usage("plane + Euclidean clusters of a PCD file");
    } else if (!a.empty() && a[0] == '-') {
      return usage(("unknown option " + a).c_str());
    } else if (file.empty()) {
      file = a;
    } else {
      return usage("give one PCD file");
    }
  }
  if (file.empty()) return usage("give a PCD file");

  SegmentationResult r;
  std::vector<std::vector<int>> indices;
  try {
    Stopwatch watch;
    Cloud::Ptr cloud = loadPcd(file);
    r = Segmenter(params).segment(*cloud, roi);
    if (with_indices) indices = clusterIndices(*cloud, r, params.voxel_leaf);
    r.ms = watch.ms();  // the command's figure includes reading the file
  } catch (const InputError& e) {
    std::cerr << "sos_clusters: " << e.what() << "\n";
    return 1;
  }
  std::vector<std::string> clusters;
  for (size_t k = 0; k < r.clusters.size(); ++k) {
    const Cluster& c = r.clusters[k];
    std::string idx;
    if (with_indices) {
      std::vector<std::string> items;
      items.reserve(indices[k].size());
      for (int i : indices[k]) items.push_back(std::to_string(i));
      idx = ", \"indices\": " + json::list(items);
    }
    clusters.push_back("{\"n_points\": " + std::to_string(c.cloud->size()) +
                       ", \"centroid\": " + json::vec(c.centroid) +
                       ", \"size\": " + json::vec(c.size()) +
                       ", \"height\": " + json::num(c.height, 4) + idx + "}");
  }
  std::string out = "{\"file\": " + json::str(file) +
                    ", \"plane_inliers\": " + std::to_string(r.plane_inliers) +
                    ", \"plane\": [" + json::num(r.plane[0], 4) + ", " + json::num(r.plane[1], 4) +
                    ", " + json::num(r.plane[2], 4) + ", " + json::num(r.plane[3], 4) + "]" +
                    ", \"input_points\": " + std::to_string(r.input_points) +
                    ", \"clusters\": " + json::list(clusters) + ", \"ms\": " + json::num(r.ms, 5) +
                    "}\n";
  std::cout << out;
  if (!json_out.empty()) {
    std::ofstream f(json_out);
    if (!(f << out)) {
      std::cerr << "sos_clusters: cannot write " << json_out << "\n";
      return 1;
    }
  }
  return 0;
}
