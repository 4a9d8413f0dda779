#include "sos_cpp/near/pipeline.h"

#include <pcl/common/centroid.h>

#include <cmath>
#include <sstream>

namespace sos {
namespace near {

namespace {

// One table of names, ranges and fields: readNearParams and nearParamNames walk it.
template <typename F>
void eachParam(NearParams& p, F&& f) {
  auto& s = p.segmentation;
  auto& r = p.registration;
  f("roi_radius", p.roi_radius, 0.05, 1.0, "m");
  f("min_points", p.min_points, 0, 100000, "points");
  f("crop/radius", p.crop_radius, 0.0, 5.0, "m");
  f("crop/max_z", p.crop_max_z, 0.1, 5.0, "m");
  f("crop/floor_z", p.floor_z, 0.0, 0.2, "m");
  f("segmentation/top_margin", p.top_margin, 0.0, 0.5, "m");
  f("segmentation/voxel_leaf", s.voxel_leaf, 0.0, 0.02, "m");
  f("segmentation/plane_distance", s.plane_distance, 0.005, 0.05, "m");
  f("segmentation/plane_iterations", s.plane_iterations, 50, 5000, "");
  f("segmentation/max_tilt_deg", s.max_tilt_deg, 1.0, 45.0, "deg");
  f("segmentation/min_height", s.min_height, 0.003, 0.03, "m");
  f("segmentation/depth_noise_k", s.depth_noise_k, 0.0, 0.01, "1/m");
  f("segmentation/noise_sigmas", s.noise_sigmas, 0.0, 10.0, "");
  f("segmentation/sor_mean_k", s.sor_mean_k, 0, 100, "points");
  f("segmentation/sor_stddev", s.sor_stddev, 0.1, 10.0, "");
  f("segmentation/cluster_tolerance", s.cluster_tolerance, 0.005, 0.05, "m");
  f("segmentation/min_cluster_points", s.min_cluster_points, 1, 1000, "points");
  f("segmentation/max_cluster_points", s.max_cluster_points, 100, 1000000, "points");
  f("segmentation/max_height", s.max_height, 0.1, 2.0, "m");
  f("segmentation/max_extent", s.max_extent, 0.05, 2.0, "m");
  f("segmentation/max_base_gap", s.max_base_gap, 0.0, 0.2, "m");
  f("registration/max_correspondence", r.max_correspondence, 0.005, 0.1, "m");
  f("registration/max_iterations", r.max_iterations, 1, 500, "");
  f("registration/voxel_leaf", r.voxel_leaf, 0.0, 0.02, "m");
  f("registration/max_fitness", r.max_fitness, 0.0, 0.01, "m^2");
}

std::string where(const Eigen::Vector3d& t) {
  std::ostringstream os;
  os.precision(3);
  os << "(" << t.x() << ", " << t.y() << ")";
  return os.str();
}

}  // namespace

NearParams readNearParams(const ParamReader& r, NearParams p) {
  eachParam(p, [&](const char* name, auto& field, double lo, double hi, const char* unit) {
    params::number(r, name, &field, lo, hi, unit);
  });
  if (p.top_margin >= p.segmentation.max_height) {
    throw ParamError(params::describe(r, "segmentation/top_margin") +
                     " must be below segmentation/max_height");
  }
  return p;
}

std::vector<std::string> nearParamNames() {
  std::vector<std::string> out;
  NearParams p;
  eachParam(p, [&](const char* name, auto&, double, double, const char*) { out.push_back(name); });
  return out;
}

const char* toString(FrameStatus s) {
  switch (s) {
    case FrameStatus::Used: return "used";
    case FrameStatus::NoObjectCluster: return "no_object_cluster";
    case FrameStatus::NoFloor: return "no_floor";
    case FrameStatus::TooFewPoints: return "too_few_points";
    case FrameStatus::NoFinitePoints: return "no_finite_points";
    case FrameStatus::Empty: return "empty";
  }
  return "?";
}

const char* toString(NearStatus s) {
  switch (s) {
    case NearStatus::Recognized: return "recognized";
    case NearStatus::NoObject: return "no_object";
    case NearStatus::NoDepth: return "no_depth";
    case NearStatus::CouldNotLook: return "could_not_look";
  }
  return "?";
}

Eigen::Isometry3d NearFrame::pose() const {
  return Eigen::Isometry3d(Eigen::Translation3d(position) * orientation);
}

Eigen::Affine3f NearFrame::floatPose() const {
  Eigen::Affine3f t = Eigen::Affine3f::Identity();
  t.translate(position.cast<float>());
  t.rotate(orientation.cast<float>());
  return t;
}

NearFrame viewpointFrame(const Cloud::ConstPtr& cloud, const std::string& name) {
  NearFrame f;
  f.cloud = cloud;
  f.name = name;
  f.position = cloud->sensor_origin_.head<3>().cast<double>();
  f.orientation = cloud->sensor_orientation_.cast<double>();
  return f;
}

NearPipeline::NearPipeline(const NearParams& params, const Recognizer& recognizer)
    : params_(params), recognizer_(recognizer) {}

FrameReport NearPipeline::examine(const NearFrame& frame, const Eigen::Vector3d& target,
                                  float radius) const {
  FrameReport rep;
  if (!frame.cloud || frame.cloud->empty()) return rep;  // Empty
  const NearParams& p = params_;
  // The crop in double precision: the fixed-frame tests are those the lockstep port made.
  const Eigen::Isometry3d pose_d = frame.pose();
  Cloud crop;
  crop.reserve(frame.cloud->size());
  size_t finite = 0;
  for (const auto& pt : frame.cloud->points) {
    if (!std::isfinite(pt.x) || !std::isfinite(pt.y) || !std::isfinite(pt.z)) continue;
    ++finite;
    const Eigen::Vector3d w = pose_d * pt.getVector3fMap().cast<double>();
    const double d = std::hypot(w.x() - target.x(), w.y() - target.y());
    if (w.z() >= p.crop_max_z) continue;
    if (d <= radius && w.z() > p.floor_z) ++rep.returns;
    if (p.crop_radius > 0 && d > p.crop_radius) continue;
    crop.push_back(pt);
  }
  rep.crop_points = crop.size();
  if (finite == 0) {
    rep.status = FrameStatus::NoFinitePoints;
    return rep;
  }
  if (crop.size() < static_cast<size_t>(std::max(1, p.min_points))) {
    rep.status = FrameStatus::TooFewPoints;
    return rep;
  }
  SegmentationParams sp = p.segmentation;
  const Eigen::Affine3f pose = frame.floatPose();
  sp.up = frame.orientation.cast<float>().conjugate() * Eigen::Vector3f::UnitZ();
  Roi roi;
  roi.center = pose.inverse() * target.cast<float>();
  roi.radius = radius;
  try {
    rep.segmentation = Segmenter(sp).segment(crop, roi);
  } catch (const InputError& e) {
    rep.status = FrameStatus::NoFloor;
    rep.detail = e.what();
    return rep;
  }
  // A cluster reaching the top of the height band was cut there: the foot of something taller
  // (a table or chair leg, a wall), not a small object standing on the floor.
  std::vector<Cluster> small;
  for (auto& c : rep.segmentation.clusters) {
    if (c.height < sp.max_height - p.top_margin) small.push_back(c);
  }
  rep.segmentation.clusters.swap(small);
  rep.chosen = nearestCluster(rep.segmentation, roi.center, roi.radius);
  rep.status = rep.chosen < 0 ? FrameStatus::NoObjectCluster : FrameStatus::Used;
  return rep;
}

void NearPipeline::classify(const std::vector<Frame>& objects, NearResult* out) const {
  RegistrationResult reg = registerFrames(objects, params_.registration);
  out->cloud = reg.merged;
  out->n_points = reg.merged->size();
  Eigen::Vector4f c;
  pcl::compute3DCentroid(*reg.merged, c);
  out->centroid = c.head<3>();
  try {
    out->recognition = recognizer_.recognize(*reg.merged);
    out->status = NearStatus::Recognized;
  } catch (const InputError& e) {
    out->status = NearStatus::NoObject;
    out->message = std::string("the object cluster is too small to describe: ") + e.what();
  }
}

NearResult NearPipeline::run(const std::vector<NearFrame>& frames, const Eigen::Vector3d& target,
                             float roi_radius) const {
  Stopwatch watch;
  NearResult out;
  out.roi_radius = roi_radius > 0 ? roi_radius : params_.roi_radius;
  std::vector<Frame> objects;
  bool looked = false, finite = false;
  for (const auto& f : frames) {
    FrameReport rep = examine(f, target, out.roi_radius);
    out.n_returns += rep.returns;
    const FrameStatus st = rep.status;
    finite = finite || (st != FrameStatus::Empty && st != FrameStatus::NoFinitePoints);
    looked = looked || st == FrameStatus::Used || st == FrameStatus::NoObjectCluster ||
             st == FrameStatus::NoFloor;
    if (rep.status == FrameStatus::Used) {
      objects.push_back(Frame{rep.segmentation.clusters[rep.chosen].cloud, f.floatPose()});
    }
    out.frames.push_back(std::move(rep));
  }
  out.frames_used = objects.size();
  const std::string n = std::to_string(frames.size()) + " frame(s)";
  std::ostringstream r;
  r.precision(3);
  r << out.roi_radius;
  if (!objects.empty()) {
    classify(objects, &out);
  } else if (looked) {
    out.status = NearStatus::NoObject;
    out.message = "no object within " + r.str() + " m of " + where(target) + " in " + n + " (" +
                  std::to_string(out.n_returns) + " returns above the floor there)";
  } else if (finite) {
    out.status = NearStatus::NoDepth;
    std::ostringstream c;
    c.precision(3);
    c << params_.crop_radius;
    out.message = "no depth within " + c.str() + " m of " + where(target) + " in " + n;
  } else {
    out.status = NearStatus::CouldNotLook;
    out.message = frames.empty() ? "no frames" : "no finite point in " + n + " (all NaN or empty)";
  }
  out.ms = watch.ms();
  return out;
}

}  // namespace near
}  // namespace sos
