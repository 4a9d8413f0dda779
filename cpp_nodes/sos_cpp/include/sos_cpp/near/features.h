// Keypoints and colour descriptors of an object cloud (002 III-C-1, Table I and II):
// uniform subsampling at 1 cm / 2 cm, SIFT-3D, Harris-3D; PFHRGB (250) and SHOTCOLOR (1344).
#pragma once

#include "sos_cpp/near/cloud.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace sos {
namespace near {

enum class KeypointMethod { Subsample1cm, Subsample2cm, Sift3D, Harris3D };
enum class DescriptorType { PFHRGB, SHOTCOLOR };

std::string toString(KeypointMethod m);  // "subsample1cm", "subsample2cm", "sift3d", "harris3d"
std::string toString(DescriptorType d);  // "pfhrgb", "shotcolor"
// False when `s` names no method; the caller reports the valid names.
bool parse(const std::string& s, KeypointMethod* m);
bool parse(const std::string& s, DescriptorType* d);
int descriptorSize(DescriptorType d);  // 250 or 1344

struct FeatureParams {
  KeypointMethod keypoints = KeypointMethod::Subsample1cm;
  DescriptorType descriptor = DescriptorType::PFHRGB;
  float voxel_leaf = 0.005f;       // m, object downsampling: same density at every distance
  float normal_radius = 0.015f;    // m, surface normals; range 0.01-0.03
  float pfhrgb_radius = 0.02f;     // m, PFHRGB support (cost grows with its 4th power)
  float shot_radius = 0.04f;       // m, SHOTCOLOR support
  float harris_radius = 0.01f;     // m, Harris-3D response neighbourhood
  float sift_min_scale = 0.005f;   // m, SIFT-3D smallest scale
  int threads = 2;                 // OpenMP threads for normals, PFHRGB chunks, SHOTCOLOR
};

struct Features {
  cv::Mat descriptors;     // CV_32F, one finite row per keypoint kept
  size_t n_points = 0;     // object points after downsampling
  size_t n_keypoints = 0;  // keypoints before dropping non-finite descriptors
  double ms = 0.0;         // wall clock
  double cpu_ms = 0.0;     // process CPU time (all threads): independent of other load
};

// Throws InputError when the object has fewer than 10 finite points.
Features computeFeatures(const Cloud& object, const FeatureParams& params);

// Indices into `cloud` of one point per cubic cell of side `leaf`: the one nearest the cell
// centre, so keypoints are real surface points with real colour.
std::vector<int> uniformSubsample(const Cloud& cloud, float leaf);

}  // namespace near
}  // namespace sos
