#include "sos_cpp/near/recognizer.h"

#include <sys/stat.h>

#include <cstdlib>

namespace sos {
namespace near {

Provenance toProvenance(const FeatureParams& p) {
  return {{"keypoints", toString(p.keypoints)},
          {"descriptor", toString(p.descriptor)},
          {"voxel_leaf", std::to_string(p.voxel_leaf)},
          {"normal_radius", std::to_string(p.normal_radius)},
          {"pfhrgb_radius", std::to_string(p.pfhrgb_radius)},
          {"shot_radius", std::to_string(p.shot_radius)},
          {"harris_radius", std::to_string(p.harris_radius)},
          {"sift_min_scale", std::to_string(p.sift_min_scale)}};
}

FeatureParams featureParamsFrom(const Provenance& prov) {
  FeatureParams p;
  auto get = [&](const char* key) -> std::string {
    auto it = prov.find(key);
    if (it == prov.end()) throw ModelError(std::string("the vocabulary lacks '") + key + "'");
    return it->second;
  };
  if (!parse(get("keypoints"), &p.keypoints)) throw ModelError("unknown keypoint method");
  if (!parse(get("descriptor"), &p.descriptor)) throw ModelError("unknown descriptor");
  p.voxel_leaf = std::strtof(get("voxel_leaf").c_str(), nullptr);
  p.normal_radius = std::strtof(get("normal_radius").c_str(), nullptr);
  p.pfhrgb_radius = std::strtof(get("pfhrgb_radius").c_str(), nullptr);
  p.shot_radius = std::strtof(get("shot_radius").c_str(), nullptr);
  p.harris_radius = std::strtof(get("harris_radius").c_str(), nullptr);
  p.sift_min_scale = std::strtof(get("sift_min_scale").c_str(), nullptr);
  return p;
}

Recognizer::Recognizer(const FeatureParams& features, const Vocabulary& vocabulary,
                       const Classifier& classifier)
    : features_(features), vocabulary_(vocabulary), classifier_(classifier) {}

Recognizer Recognizer::load(const std::string& dir) {
  const std::string vpath = dir + "/vocabulary.yaml", cpath = dir + "/classifier.yaml";
  std::string reading = vpath;
  try {
    Provenance vprov, cprov;
    Vocabulary v = Vocabulary::load(vpath, &vprov);
    FeatureParams fp;
    try {
      fp = featureParamsFrom(vprov);
    } catch (const ModelError& e) {
      throw ModelError(vpath + ": " + e.what());
    }
    if (v.dim() != descriptorSize(fp.descriptor)) {
      throw ModelError(vpath + ": vocabulary width does not match " + toString(fp.descriptor));
    }
    reading = cpath;
    std::string checksum;
    Classifier c = Classifier::load(cpath, &cprov, &checksum);
    if (checksum != v.checksum()) {
      throw ModelError(cpath + " was trained on another vocabulary than " + vpath);
    }
    Recognizer r(fp, v, c);
    r.provenance_ = cprov;
    return r;
  } catch (const cv::Exception& e) {  // OpenCV's parser on a corrupt file: its first line
    const std::string what = e.what();
    throw ModelError(reading + " is corrupt: " + what.substr(0, what.find('\n')));
  }
}

void Recognizer::save(const std::string& dir, const Provenance& provenance) const {
  ::mkdir(dir.c_str(), 0755);  // an existing directory is fine; write errors surface below
  Provenance vprov = provenance;
  for (const auto& kv : toProvenance(features_)) vprov[kv.first] = kv.second;
  vocabulary_.save(dir + "/vocabulary.yaml", vprov);
  classifier_.save(dir + "/classifier.yaml", provenance, vocabulary_.checksum());
}

Recognition Recognizer::recognize(const Cloud& object) const {
  Stopwatch watch;
  Features f = computeFeatures(object, features_);
  Recognition r;
  r.n_points = f.n_points;
  r.n_keypoints = f.n_keypoints;
  r.probabilities = classifier_.probabilities(vocabulary_.histogram(f.descriptors));
  r.best = 0;
  for (size_t i = 1; i < r.probabilities.size(); ++i) {
    if (r.probabilities[i] > r.probabilities[r.best]) r.best = static_cast<int>(i);
  }
  r.ms = watch.ms();
  r.cpu_ms = watch.cpuMs();
  return r;
}

std::vector<double> Recognizer::queryProbabilities(
    const Recognition& r, const std::vector<std::string>& queries) const {
  std::vector<double> out;
  double sum = 0.0;
  for (const auto& q : queries) {
    size_t i = 0;
    while (i < classes().size() && classes()[i] != q) ++i;
    if (i == classes().size()) throw ModelError("the model does not know the object '" + q + "'");
    out.push_back(r.probabilities[i]);
    sum += r.probabilities[i];
  }
  for (double& p : out) p = sum > 0 ? p / sum : 1.0 / out.size();
  return out;
}

}  // namespace near
}  // namespace sos
