// sos_clusters FILE.pcd [--json OUT] [--roi X,Y,Z,R] [--leaf M] [--plane-distance M]
//   [--tolerance M] [--up X,Y,Z | --any-plane] [--max-tilt DEG]: the floor (or table) plane
//   and the objects standing on it, as JSON. PCD frames are taken to be camera optical frames
//   held roughly upright, so the plane is searched within --max-tilt of "up" = -y; without
//   that prior a wall can be the dominant plane (table_scene_mug_stereo_textured.pcd).
#include "sos_cpp/near/json.h"
#include "sos_cpp/near/segmentation.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

using namespace sos::near;

namespace {

int usage(const char* why) {
  std::cerr << "sos_clusters: " << why << "\n"
            << "usage: sos_clusters FILE.pcd [--json OUT] [--roi X,Y,Z,R] [--leaf M]"
               " [--plane-distance M] [--tolerance M] [--up X,Y,Z | --any-plane] [--max-tilt DEG]\n";
  return 2;
}

bool parseFloat(const std::string& s, float* out) {
  char* end = nullptr;
  *out = std::strtof(s.c_str(), &end);
  return end && *end == '\0' && !s.empty();
}

}  // namespace

int main(int argc, char** argv) {
  std::string file, json_out;
  SegmentationParams params;
  params.up = Eigen::Vector3f(0.0f, -1.0f, 0.0f);
  params.max_tilt_deg = 45.0f;
  Roi roi;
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
    } else if (a == "--any-plane") {
      params.up.setZero();
    } else if (a == "--max-tilt") {
      if (!value(&params.max_tilt_deg)) return usage("--max-tilt needs a number (deg)");
    } else if (a == "--leaf") {
      if (!value(&params.voxel_leaf)) return usage("--leaf needs a number (m)");
    } else if (a == "--plane-distance") {
      if (!value(&params.plane_distance)) return usage("--plane-distance needs a number (m)");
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
  try {
    Stopwatch watch;
    Cloud::Ptr cloud = loadPcd(file);
    r = Segmenter(params).segment(*cloud, roi);
    r.ms = watch.ms();  // the command's figure includes reading the file
  } catch (const InputError& e) {
    std::cerr << "sos_clusters: " << e.what() << "\n";
    return 1;
  }
  std::vector<std::string> clusters;
  for (const auto& c : r.clusters) {
    clusters.push_back("{\"n_points\": " + std::to_string(c.cloud->size()) +
                       ", \"centroid\": " + json::vec(c.centroid) +
                       ", \"size\": " + json::vec(c.size()) +
                       ", \"height\": " + json::num(c.height, 4) + "}");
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
