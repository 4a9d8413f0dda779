#include "sos_cpp/near/features.h"

#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/pfhrgb.h>
#include <pcl/features/shot_omp.h>
#include <pcl/keypoints/harris_3d.h>
#include <pcl/keypoints/sift_keypoint.h>
#include <pcl/search/kdtree.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace sos {
namespace near {

std::string toString(KeypointMethod m) {
  switch (m) {
    case KeypointMethod::Subsample1cm: return "subsample1cm";
    case KeypointMethod::Subsample2cm: return "subsample2cm";
    case KeypointMethod::Sift3D: return "sift3d";
    case KeypointMethod::Harris3D: return "harris3d";
  }
  return "?";
}

std::string toString(DescriptorType d) {
  return d == DescriptorType::PFHRGB ? "pfhrgb" : "shotcolor";
}

bool parse(const std::string& s, KeypointMethod* m) {
  for (auto k : {KeypointMethod::Subsample1cm, KeypointMethod::Subsample2cm,
                 KeypointMethod::Sift3D, KeypointMethod::Harris3D}) {
    if (s == toString(k)) {
      *m = k;
      return true;
    }
  }
  return false;
}

bool parse(const std::string& s, DescriptorType* d) {
  for (auto k : {DescriptorType::PFHRGB, DescriptorType::SHOTCOLOR}) {
    if (s == toString(k)) {
      *d = k;
      return true;
    }
  }
  return false;
}

int descriptorSize(DescriptorType d) { return d == DescriptorType::PFHRGB ? 250 : 1344; }

std::vector<int> uniformSubsample(const Cloud& cloud, float leaf) {
  struct Cell {
    int index;
    float d2;
  };
  std::unordered_map<long long, Cell> cells;
  cells.reserve(cloud.size());
  const float inv = 1.0f / leaf;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    const float fx = p.x * inv, fy = p.y * inv, fz = p.z * inv;
    const long long ix = static_cast<long long>(std::floor(fx));
    const long long iy = static_cast<long long>(std::floor(fy));
    const long long iz = static_cast<long long>(std::floor(fz));
    const float dx = fx - ix - 0.5f, dy = fy - iy - 0.5f, dz = fz - iz - 0.5f;
    const float d2 = dx * dx + dy * dy + dz * dz;
    // 21 bits per axis: +-10 km at 1 cm cells.
    const long long key = ((ix & 0x1FFFFF) << 42) | ((iy & 0x1FFFFF) << 21) | (iz & 0x1FFFFF);
    auto it = cells.find(key);
    if (it == cells.end()) {
      cells.emplace(key, Cell{static_cast<int>(i), d2});
    } else if (d2 < it->second.d2) {
      it->second = Cell{static_cast<int>(i), d2};
    }
  }
  std::vector<int> out;
  out.reserve(cells.size());
  for (const auto& kv : cells) out.push_back(kv.second.index);
  std::sort(out.begin(), out.end());  // deterministic order
  return out;
}

namespace {

std::vector<int> nearestIndices(const Cloud& cloud, const pcl::search::KdTree<PointT>& tree,
                                const std::vector<Eigen::Vector3f>& positions) {
  std::vector<int> out;
  pcl::Indices k(1);
  std::vector<float> d(1);
  for (const auto& v : positions) {
    PointT q;
    q.getVector3fMap() = v;
    if (tree.nearestKSearch(q, 1, k, d) == 1) out.push_back(k[0]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  (void)cloud;
  return out;
}

std::vector<int> keypointIndices(const Cloud::Ptr& cloud,
                                 const pcl::PointCloud<pcl::Normal>::Ptr& normals,
                                 const pcl::search::KdTree<PointT>::Ptr& tree,
                                 const FeatureParams& p) {
  switch (p.keypoints) {
    case KeypointMethod::Subsample1cm: return uniformSubsample(*cloud, 0.01f);
    case KeypointMethod::Subsample2cm: return uniformSubsample(*cloud, 0.02f);
    case KeypointMethod::Sift3D: {
      pcl::SIFTKeypoint<PointT, pcl::PointWithScale> sift;
      sift.setInputCloud(cloud);
      sift.setSearchMethod(tree);
      sift.setScales(p.sift_min_scale, 4, 4);
      sift.setMinimumContrast(1.0f);  // intensity is 0-255
      pcl::PointCloud<pcl::PointWithScale> out;
      sift.compute(out);
      std::vector<Eigen::Vector3f> pos;
      for (const auto& k : out) pos.emplace_back(k.x, k.y, k.z);
      return nearestIndices(*cloud, *tree, pos);
    }
    case KeypointMethod::Harris3D: {
      pcl::HarrisKeypoint3D<PointT, pcl::PointXYZI, pcl::Normal> harris;
      harris.setInputCloud(cloud);
      harris.setNormals(normals);
      harris.setSearchMethod(tree);
      harris.setRadius(p.harris_radius);
      harris.setRadiusSearch(p.harris_radius);
      harris.setNonMaxSupression(true);
      harris.setRefine(false);
      harris.setThreshold(1e-6f);
      harris.setNumberOfThreads(p.threads);
      pcl::PointCloud<pcl::PointXYZI> out;
      harris.compute(out);
      std::vector<int> idx;
      for (int i : harris.getKeypointsIndices()->indices) idx.push_back(i);
      std::sort(idx.begin(), idx.end());
      idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
      return idx;
    }
  }
  return {};
}

// Copies the finite descriptor rows of `features` (histogram field `hist` of length dim).
template <typename Signature, typename Getter>
void appendFinite(const pcl::PointCloud<Signature>& features, int dim, Getter hist,
                  cv::Mat* out) {
  for (const auto& f : features) {
    const float* h = hist(f);
    bool ok = true;
    float sum = 0.0f;
    for (int j = 0; j < dim && ok; ++j) {
      ok = std::isfinite(h[j]);
      sum += std::fabs(h[j]);
    }
    if (!ok || sum <= 0.0f) continue;
    cv::Mat row(1, dim, CV_32F);
    std::copy(h, h + dim, row.ptr<float>());
    out->push_back(row);
  }
}

}  // namespace

Features computeFeatures(const Cloud& object, const FeatureParams& p) {
  Stopwatch watch;
  Features result;
  Cloud::Ptr cloud = voxelDownsample(finitePoints(object), p.voxel_leaf);
  if (cloud->size() < 10) throw InputError("the object has fewer than 10 points");
  result.n_points = cloud->size();
  const int threads = std::max(1, p.threads);

  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
  tree->setInputCloud(cloud);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimationOMP<PointT, pcl::Normal> ne(threads);
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(p.normal_radius);
  const Eigen::Vector4f& o = object.sensor_origin_;
  ne.setViewPoint(o[0], o[1], o[2]);
  ne.compute(*normals);

  std::vector<int> kp = keypointIndices(cloud, normals, tree, p);
  result.n_keypoints = kp.size();
  const int dim = descriptorSize(p.descriptor);
  result.descriptors = cv::Mat(0, dim, CV_32F);
  if (kp.empty()) {
    result.ms = watch.ms();
    result.cpu_ms = watch.cpuMs();
    return result;
  }

  if (p.descriptor == DescriptorType::PFHRGB) {
    // PCL has no OpenMP PFHRGB: split the keypoints into one chunk per thread, each with its
    // own estimator and search tree (shared trees are not documented thread-safe).
    const int chunks = std::min<int>(threads, kp.size());
    std::vector<pcl::PointCloud<pcl::PFHRGBSignature250>> parts(chunks);
#pragma omp parallel for num_threads(chunks) schedule(static)
    for (int c = 0; c < chunks; ++c) {
      pcl::IndicesPtr idx(new pcl::Indices);
      for (size_t i = c; i < kp.size(); i += chunks) idx->push_back(kp[i]);
      pcl::search::KdTree<PointT>::Ptr local(new pcl::search::KdTree<PointT>);
      pcl::PFHRGBEstimation<PointT, pcl::Normal, pcl::PFHRGBSignature250> est;
      est.setInputCloud(cloud);
      est.setIndices(idx);
      est.setInputNormals(normals);
      est.setSearchMethod(local);
      est.setRadiusSearch(p.pfhrgb_radius);
      est.compute(parts[c]);
    }
    for (const auto& part : parts) {
      appendFinite(part, dim, [](const pcl::PFHRGBSignature250& f) { return f.histogram; },
                   &result.descriptors);
    }
  } else {
    pcl::IndicesPtr idx(new pcl::Indices(kp.begin(), kp.end()));
    pcl::SHOTColorEstimationOMP<PointT, pcl::Normal, pcl::SHOT1344> est(threads);
    est.setInputCloud(cloud);
    est.setIndices(idx);
    est.setInputNormals(normals);
    est.setSearchMethod(tree);
    est.setRadiusSearch(p.shot_radius);
    pcl::PointCloud<pcl::SHOT1344> out;
    est.compute(out);
    appendFinite(out, dim, [](const pcl::SHOT1344& f) { return f.descriptor; },
                 &result.descriptors);
  }
  result.ms = watch.ms();
  result.cpu_ms = watch.cpuMs();
  return result;
}

}  // namespace near
}  // namespace sos
