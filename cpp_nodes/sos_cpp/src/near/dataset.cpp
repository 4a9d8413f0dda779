#include "sos_cpp/near/dataset.h"

#include <algorithm>
#include <filesystem>

namespace fs = std::filesystem;

namespace sos {
namespace near {

namespace {

bool isPcd(const fs::path& p) { return fs::is_regular_file(p) && p.extension() == ".pcd"; }

}  // namespace

std::vector<Sample> listDataset(const std::string& root, std::vector<std::string>* classes) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw InputError(root + " is not a directory");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    if (e.is_directory()) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  std::vector<Sample> samples;
  std::vector<std::string> used;
  for (const auto& c : names) {
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(fs::path(root) / c)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    size_t before = samples.size();
    for (const auto& e : entries) {
      Sample s;
      s.label = c;
      s.name = c + "/" + e.filename().string();
      if (isPcd(e)) {
        s.frames.push_back(e.string());
      } else if (fs::is_directory(e)) {
        for (const auto& f : fs::directory_iterator(e)) {
          if (isPcd(f.path())) s.frames.push_back(f.path().string());
        }
        std::sort(s.frames.begin(), s.frames.end());
      }
      if (!s.frames.empty()) samples.push_back(s);
    }
    if (samples.size() > before) used.push_back(c);
  }
  if (used.size() < 2) {
    throw InputError(root + " must hold one folder of PCD files per class (found " +
                     std::to_string(used.size()) + " class folders with PCD files)");
  }
  if (classes) *classes = used;
  return samples;
}

Eigen::Vector3f upInSensorFrame(const Cloud& cloud) {
  const Eigen::Quaternionf& q = cloud.sensor_orientation_;
  if (q.angularDistance(Eigen::Quaternionf::Identity()) < 1e-6f) {
    return Eigen::Vector3f(0.0f, -1.0f, 0.0f);
  }
  return q.conjugate() * Eigen::Vector3f::UnitZ();
}

SampleCloud loadSample(const Sample& sample, size_t max_frames, bool segment,
                       const SegmentationParams& seg_params, const RegistrationParams& reg) {
  SampleCloud out;
  std::vector<Frame> frames;
  for (size_t i = 0; i < sample.frames.size() && i < max_frames; ++i) {
    Cloud::Ptr scene = loadPcd(sample.frames[i]);
    Frame f;
    f.pose = sensorPose(*scene);
    if (segment) {
      SegmentationParams p = seg_params;
      p.up = upInSensorFrame(*scene);
      SegmentationResult r = Segmenter(p).segment(*scene);
      out.segmentation_ms += r.ms;
      if (r.clusters.empty()) throw InputError(sample.frames[i] + " shows no object on the floor");
      f.cloud = r.clusters.front().cloud;
    } else {
      f.cloud = finitePoints(*scene);
    }
    frames.push_back(f);
  }
  RegistrationResult r = registerFrames(frames, reg);
  out.object = r.merged;
  out.n_frames = frames.size();
  out.registration_ms = r.ms;
  return out;
}

}  // namespace near
}  // namespace sos
