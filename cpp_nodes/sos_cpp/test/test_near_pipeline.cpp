// Unit tests of sos::near::NearPipeline (the node's and the lockstep tool's recognition), its
// parameters from YAML and the node's parameter checks (no roscore).
#include "sos_cpp/near/pipeline.h"
#include "sos_cpp/near_recognizer_node.h"
#include "sos_cpp/yaml_params.h"
#include "synthetic.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

using namespace sos::near;
namespace syn = sos::near::synthetic;

namespace {

std::string sharedData(const std::string& name) {
  const char* env = std::getenv("SOS_SHARED_DATA");
  return std::string(env ? env : SOS_SHARED_DATA) + "/" + name;
}

const Recognizer& tinyModel() {
  static const Recognizer rec = Recognizer::load(std::string(SOS_TEST_DATA) + "/tiny_model");
  return rec;
}

NearPipeline pipeline(const NearParams& p = NearParams()) { return NearPipeline(p, tinyModel()); }

// A view of `shape` at `at` (world = fixed frame, floor at z = 0) from `d` m at `bearing`.
NearFrame frame(syn::Shape shape, const Eigen::Vector3f& at, float d, float bearing,
                unsigned seed = 1) {
  const Eigen::Affine3f pose = syn::lookAt(d, bearing);
  Eigen::Affine3f cam = pose;
  cam.pretranslate(at);
  return viewpointFrame(syn::view(shape, cam, at, 0.002f, seed), "synthetic");
}

std::vector<std::string> statuses(const NearResult& r) {
  std::vector<std::string> out;
  for (const auto& f : r.frames) out.push_back(toString(f.status));
  return out;
}

// Parameters from a map, for the node's checks.
class MapParams : public sos::ParamReader {
 public:
  std::map<std::string, double> numbers;
  std::map<std::string, int> ints;
  bool get(const std::string& n, double* v) const override {
    auto it = numbers.find(n);
    if (it != numbers.end()) {
      *v = it->second;
      return true;
    }
    auto i = ints.find(n);
    if (i == ints.end()) return false;
    *v = i->second;
    return true;
  }
  bool get(const std::string& n, int* v) const override {
    if (numbers.count(n)) throw sos::ParamError("~" + n + " must be an integer");
    auto i = ints.find(n);
    if (i == ints.end()) return false;
    *v = i->second;
    return true;
  }
  bool get(const std::string&, std::string*) const override { return false; }
  bool get(const std::string&, bool*) const override { return false; }
  bool get(const std::string&, std::vector<double>*) const override { return false; }
  std::vector<std::string> names() const override {
    std::vector<std::string> out;
    for (const auto& kv : numbers) out.push_back(kv.first);
    for (const auto& kv : ints) out.push_back(kv.first);
    return out;
  }
  std::string where() const override { return "~"; }
};

std::string errorOf(const sos::ParamReader& r) {
  try {
    sos::readNearNodeParams(r);
  } catch (const sos::ParamError& e) {
    return e.what();
  }
  return "";
}

std::string writeFile(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("sos_near_pipeline_" + name);
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST(NearPipeline, ObjectNearAnOffTargetIsRecognizedOverEveryClass) {
  const Eigen::Vector3f at(1.0f, 0.5f, 0.0f);
  const NearResult r = pipeline().run({frame(syn::Shape::Box, at, 1.2f, 200.0f)},
                                      Eigen::Vector3d(1.25, 0.35, 0.0));  // far guess 30 cm off
  ASSERT_EQ(r.status, NearStatus::Recognized) << r.message;
  EXPECT_EQ(statuses(r), (std::vector<std::string>{"used"}));
  ASSERT_EQ(r.recognition.probabilities.size(), tinyModel().classes().size());
  double sum = 0;
  for (double p : r.recognition.probabilities) {
    sum += p;
    EXPECT_LE(p, r.recognition.probabilities[r.recognition.best]);
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_GT(r.n_points, 100u);
  EXPECT_EQ(r.n_points, r.cloud->size());
  EXPECT_GE(r.n_returns, r.n_points);
  EXPECT_EQ(r.frames_used, 1u);
  EXPECT_LT((r.centroid.head<2>() - at.head<2>()).norm(), 0.05f);  // the cluster, not the target
  EXPECT_TRUE(r.message.empty());
}

TEST(NearPipeline, FramesThatMissAreSkippedTheOthersRegistered) {
  const Eigen::Vector3f at(0.0f, 0.0f, 0.0f);
  Cloud::Ptr nan(new Cloud);
  PointT p;
  p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  nan->resize(300, p);
  NearFrame blind = viewpointFrame(nan, "blind");
  blind.position = Eigen::Vector3d(1, 0, 0.6);
  NearFrame empty = blind;
  empty.cloud.reset(new Cloud);
  const std::vector<NearFrame> frames = {frame(syn::Shape::Cylinder, at, 1.0f, 30.0f, 2), blind, empty,
                                         frame(syn::Shape::Cylinder, at, 0.95f, 36.0f, 3)};
  const NearResult r = pipeline().run(frames, Eigen::Vector3d(0.1, 0.0, 0.0));
  ASSERT_EQ(r.status, NearStatus::Recognized) << r.message;
  EXPECT_EQ(statuses(r), (std::vector<std::string>{"used", "no_finite_points", "empty", "used"}));
  EXPECT_EQ(r.frames_used, 2u);
  const NearResult one = pipeline().run({frames[0]}, Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_GT(r.n_points, one.n_points);
}

// Each kind of answer without an object, and the sentence that says why.
struct Miss {
  const char* name;
  Eigen::Vector3d target;
  int min_points;
  bool blind;
  NearStatus status;
  const char* frame_status;
  const char* words;
};

class NearPipelineMiss : public testing::TestWithParam<Miss> {};

TEST_P(NearPipelineMiss, HasItsStatus) {
  const Miss& m = GetParam();
  NearParams p;
  p.min_points = m.min_points;
  NearFrame f = frame(syn::Shape::Box, Eigen::Vector3f::Zero(), 1.2f, 0.0f);
  if (m.blind) f.cloud.reset(new Cloud);
  const NearResult r = pipeline(p).run({f}, m.target);
  EXPECT_EQ(r.status, m.status) << r.message;
  EXPECT_EQ(statuses(r), (std::vector<std::string>{m.frame_status}));
  EXPECT_NE(r.message.find(m.words), std::string::npos) << r.message;
  EXPECT_EQ(r.n_points, 0u);
  EXPECT_FALSE(r.cloud);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, NearPipelineMiss,
    testing::Values(
        // floor only within the ROI: looked, nothing there, not a return above the floor
        Miss{"floor_beside", {0.0, 0.7, 0.0}, 200, false, NearStatus::NoObject,
             "no_object_cluster", "no object within 0.45 m"},
        Miss{"out_of_view", {5.0, 5.0, 0.0}, 200, false, NearStatus::NoDepth, "too_few_points",
             "no depth within 0.7 m"},
        Miss{"too_few_returns", {0.0, 0.0, 0.0}, 100000, false, NearStatus::NoDepth,
             "too_few_points", "no depth"},
        Miss{"empty_cloud", {0.0, 0.0, 0.0}, 200, true, NearStatus::CouldNotLook, "empty",
             "no finite point"}),
    [](const testing::TestParamInfo<Miss>& i) { return std::string(i.param.name); });

TEST(NearPipeline, FloorBesideHasNoReturnsAPostHasSome) {
  const NearResult floor = pipeline().run({frame(syn::Shape::Box, Eigen::Vector3f::Zero(), 1.2f, 0.0f)},
                                          Eigen::Vector3d(0.0, 0.7, 0.0));
  EXPECT_EQ(floor.n_returns, 0u);
  // A 1 m post (a table leg) is cut by the height band: not a small object, but something there
  NearFrame post = frame(syn::Shape::Post, Eigen::Vector3f::Zero(), 1.5f, 0.0f);
  const NearResult r = pipeline().run({post}, Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_EQ(r.status, NearStatus::NoObject) << r.message;
  EXPECT_GT(r.n_returns, 100u);
  EXPECT_GT(r.frames[0].crop_points, r.n_returns);
  NearParams keep;
  keep.top_margin = 0.0f;  // without the small-object filter the leg would be recognized
  EXPECT_EQ(pipeline(keep).run({post}, Eigen::Vector3d(0.1, 0.0, 0.0)).status, NearStatus::Recognized);
}

TEST(NearPipeline, RequestRadiusOverridesTheParameter) {
  const NearFrame f = frame(syn::Shape::Box, Eigen::Vector3f::Zero(), 1.2f, 90.0f);
  const Eigen::Vector3d off(0.32, 0.0, 0.0);
  EXPECT_EQ(pipeline().run({f}, off).status, NearStatus::Recognized);
  const NearResult r = pipeline().run({f}, off, 0.2f);
  EXPECT_EQ(r.status, NearStatus::NoObject);
  EXPECT_EQ(r.roi_radius, 0.2f);
  EXPECT_NE(r.message.find("0.2 m"), std::string::npos) << r.message;
}

TEST(NearPipeline, FramePoseIsTheViewpointInBothPrecisions) {
  Cloud::Ptr c(new Cloud);
  c->sensor_origin_ = Eigen::Vector4f(1.5f, -2.0f, 0.6f, 0.0f);
  c->sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitZ()));
  const NearFrame f = viewpointFrame(c, "x");
  const Eigen::Vector3d p(0.1, 0.2, 1.0);
  EXPECT_LT((f.pose() * p - (f.floatPose() * p.cast<float>()).cast<double>()).norm(), 1e-6);
  EXPECT_NEAR(f.pose().translation().x(), 1.5, 1e-9);
}

// The real Kinect frame (PCL test data): the floor found, then each bottle recognized where it
// stands, as the robot would ask for it (skipped where ../shared/data is absent).
TEST(NearPipelineRealData, MilkCartonSceneEachObjectWhereAsked) {
  const std::string file = sharedData("pcl/milk_cartoon_all_small_clorox.pcd");
  if (!std::ifstream(file).good()) GTEST_SKIP() << file << " is absent";
  Cloud::Ptr cloud = loadPcd(file);
  SegmentationParams sp;
  sp.up = Eigen::Vector3f(0, -1, 0);
  sp.max_tilt_deg = 45.0f;
  const SegmentationResult seg = Segmenter(sp).segment(*cloud);
  // The camera pose that puts this carpet at z = 0 of a fixed frame, x ahead along the floor.
  const Eigen::Vector3f up = seg.plane.head<3>();
  const Eigen::Vector3f ahead = (Eigen::Vector3f::UnitZ() - up * up.z()).normalized();
  Eigen::Matrix3f R;
  R.row(0) = ahead;
  R.row(1) = up.cross(ahead);
  R.row(2) = up;
  NearFrame f;
  f.cloud = cloud;
  f.position = Eigen::Vector3d(0, 0, seg.plane[3]);
  f.orientation = Eigen::Quaterniond(R.cast<double>());
  int asked = 0;
  for (const auto& c : seg.clusters) {
    if (c.centroid.z() > 1.0f || c.cloud->size() < 800) continue;  // the three bottles in front
    const Eigen::Vector3d at = f.pose() * c.centroid.cast<double>();
    const Eigen::Vector3d guess = at + Eigen::Vector3d(0.03, -0.02, -at.z());  // a far guess, off
    const NearResult r = pipeline().run({f}, guess);
    ASSERT_EQ(r.status, NearStatus::Recognized) << r.message;
    EXPECT_LT((r.centroid.cast<double>() - at).head<2>().norm(), 0.06) << "asked near " << at.transpose();
    EXPECT_GT(r.n_points, 300u);
    ++asked;
  }
  EXPECT_EQ(asked, 3);
}

TEST(NearParams, YamlFileIsReadWithRangesAndComments) {
  const std::string good = writeFile("good.yaml",
                                     "roi_radius: 0.3   # m, a comment\n"
                                     "model_dir: \"\"\nfixed_frame: odom   # frame\n"
                                     "segmentation:\n  max_height: 0.5\n  min_cluster_points: 25\n");
  const sos::YamlParams y(good);
  const NearParams p = readNearParams(y);
  EXPECT_FLOAT_EQ(p.roi_radius, 0.3f);
  EXPECT_FLOAT_EQ(p.segmentation.max_height, 0.5f);
  EXPECT_EQ(p.segmentation.min_cluster_points, 25);
  EXPECT_FLOAT_EQ(p.crop_radius, 0.7f);  // absent: the default
  std::string frame;
  ASSERT_TRUE(y.get("fixed_frame", &frame));
  EXPECT_EQ(frame, "odom");
  const std::string bad = writeFile("bad.yaml", "roi_radius: 100\n");
  try {
    readNearParams(sos::YamlParams(bad));
    FAIL() << "roi_radius 100 must be refused";
  } catch (const sos::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ": roi_radius"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.05 - 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readNearParams(sos::YamlParams(writeFile("int.yaml", "min_points: 2.5\n"))),
               sos::ParamError);
  EXPECT_THROW(sos::YamlParams("/nonexistent/near.yaml"), sos::ParamError);
}

TEST(NearParams, ThePackageConfigHoldsTheDefaults) {
  const sos::YamlParams y(std::string(SOS_CONFIG_DIR) + "/near_recognizer.yaml");
  const NearParams p = readNearParams(y), d;
  EXPECT_FLOAT_EQ(p.roi_radius, d.roi_radius);
  EXPECT_EQ(p.min_points, d.min_points);
  EXPECT_FLOAT_EQ(p.crop_radius, d.crop_radius);
  EXPECT_FLOAT_EQ(p.crop_max_z, d.crop_max_z);
  EXPECT_EQ(p.segmentation.min_cluster_points, datasetSegmentation().min_cluster_points);
  EXPECT_FLOAT_EQ(p.top_margin, d.top_margin);
  // every name of the file is one the node knows
  EXPECT_NO_THROW(sos::readNearNodeParams(y));
}

TEST(NearNodeParams, OutOfRangeWrongTypeAndUnknownAreRefusedByName) {
  MapParams ok;
  ok.numbers["roi_radius"] = 0.45;
  EXPECT_EQ(errorOf(ok), "");
  MapParams far = ok;
  far.numbers["roi_radius"] = 100.0;
  EXPECT_NE(errorOf(far).find("~roi_radius = 100"), std::string::npos) << errorOf(far);
  MapParams typo = ok;
  typo.numbers["segmentaton/max_height"] = 0.5;
  EXPECT_NE(errorOf(typo).find("unknown parameter ~segmentaton/max_height"), std::string::npos)
      << errorOf(typo);
  MapParams frames = ok;
  frames.ints["n_frames"] = 6;
  frames.ints["buffer_size"] = 4;
  EXPECT_NE(errorOf(frames).find("~n_frames"), std::string::npos) << errorOf(frames);
  MapParams real = ok;
  real.numbers["min_points"] = 20.5;
  EXPECT_NE(errorOf(real).find("min_points"), std::string::npos) << errorOf(real);
  MapParams margin = ok;
  margin.numbers["segmentation/top_margin"] = 0.4;
  margin.numbers["segmentation/max_height"] = 0.3;
  EXPECT_NE(errorOf(margin).find("top_margin"), std::string::npos) << errorOf(margin);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
