// Unit tests of the ROS-free near-recognition library (no roscore).
#include "sos_cpp/near/bow.h"
#include "sos_cpp/near/dataset.h"
#include "sos_cpp/near/features.h"
#include "sos_cpp/near/recognizer.h"
#include "sos_cpp/near/registration.h"
#include "sos_cpp/near/segmentation.h"
#include "synthetic.h"

#include <gtest/gtest.h>
#include <pcl/common/transforms.h>
#include <pcl/io/pcd_io.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace sos::near;
namespace syn = sos::near::synthetic;

namespace {

std::string sharedData(const std::string& name) {
  const char* env = std::getenv("SOS_SHARED_DATA");
  return std::string(env ? env : SOS_SHARED_DATA) + "/" + name;
}

bool exists(const std::string& path) { return std::ifstream(path).good(); }

std::string tempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("sos_near_test_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// Up in the camera frame of a synthetic pose.
Eigen::Vector3f upOf(const Eigen::Affine3f& pose) {
  return pose.rotation().transpose() * Eigen::Vector3f::UnitZ();
}

}  // namespace

TEST(Cloud, EmptyAndAllNanAreInputErrors) {
  Cloud empty;
  EXPECT_THROW(finitePoints(empty), InputError);
  Cloud nan;
  PointT p;
  p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  nan.resize(100, p);
  EXPECT_THROW(finitePoints(nan), InputError);
  EXPECT_THROW(Segmenter().segment(nan), InputError);
}

TEST(Cloud, LoadPcdRejectsMissingAndColourless) {
  EXPECT_THROW(loadPcd("/nonexistent/x.pcd"), InputError);
  const std::string dir = tempDir("pcd");
  pcl::PointCloud<pcl::PointXYZ> xyz;
  xyz.push_back(pcl::PointXYZ(1, 2, 3));
  pcl::io::savePCDFileASCII(dir + "/xyz.pcd", xyz);
  try {
    loadPcd(dir + "/xyz.pcd");
    FAIL() << "a colourless PCD must be rejected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos);
  }
  std::ofstream(dir + "/junk.pcd") << "not a pcd\n";
  EXPECT_THROW(loadPcd(dir + "/junk.pcd"), InputError);
}

TEST(Segmentation, TwoObjectsOnTheFloorAreTwoClustersAndRoiPicksOne) {
  const Eigen::Affine3f pose = syn::lookAt(1.0f, 180.0f);
  Cloud::Ptr a = syn::view(syn::Shape::Box, pose, Eigen::Vector3f(0, 0.2f, 0), 0.002f, 1);
  Cloud::Ptr b = syn::view(syn::Shape::Cylinder, pose, Eigen::Vector3f(0, -0.25f, 0), 0.002f, 2,
                           false);
  *a += *b;
  SegmentationParams p;
  p.up = upOf(pose);
  SegmentationResult r = Segmenter(p).segment(*a);
  ASSERT_EQ(r.clusters.size(), 2u);
  EXPECT_GT(r.plane_inliers, 1000u);
  // The plane normal is world up, seen from the camera.
  EXPECT_GT(r.plane.head<3>().dot(upOf(pose)), 0.99f);
  // Centroids in the world frame.
  std::vector<Eigen::Vector3f> c;
  for (const auto& cl : r.clusters) c.push_back(pose * cl.centroid);
  const bool box_first = c[0].y() > c[1].y();
  EXPECT_NEAR(c[box_first ? 0 : 1].y(), 0.2f, 0.03f);
  EXPECT_NEAR(c[box_first ? 1 : 0].y(), -0.25f, 0.03f);

  Roi roi;
  roi.center = pose.inverse() * Eigen::Vector3f(0, -0.25f, 0);
  roi.radius = 0.15f;
  SegmentationResult only = Segmenter(p).segment(*a, roi);
  ASSERT_EQ(only.clusters.size(), 1u);
  EXPECT_NEAR((pose * only.clusters[0].centroid).y(), -0.25f, 0.03f);
  EXPECT_EQ(nearestCluster(only, roi.center, 0.15f), 0);
  EXPECT_EQ(nearestCluster(only, pose.inverse() * Eigen::Vector3f(0, 1.0f, 0), 0.15f), -1);
}

TEST(Features, SubsampleAndDescriptorWidths) {
  Cloud grid;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) grid.push_back(syn::colored({i * 0.005f, j * 0.005f, 0}, 1, 2, 3));
  }
  // 10 cm x 10 cm at 5 mm spacing: 1 cm cells -> 10 x 10 keypoints.
  EXPECT_EQ(uniformSubsample(grid, 0.01f).size(), 100u);
  EXPECT_EQ(uniformSubsample(grid, 0.02f).size(), 25u);

  const Eigen::Affine3f pose = syn::lookAt(1.0f, 30.0f);
  Cloud::Ptr obj = syn::view(syn::Shape::Box, pose, Eigen::Vector3f::Zero(), 0.001f, 3, false);
  for (auto desc : {DescriptorType::PFHRGB, DescriptorType::SHOTCOLOR}) {
    for (auto kp : {KeypointMethod::Subsample1cm, KeypointMethod::Subsample2cm,
                    KeypointMethod::Sift3D, KeypointMethod::Harris3D}) {
      FeatureParams fp;
      fp.descriptor = desc;
      fp.keypoints = kp;
      Features f = computeFeatures(*obj, fp);
      EXPECT_EQ(f.descriptors.cols, descriptorSize(desc));
      EXPECT_GT(f.n_points, 100u) << toString(kp);
      if (kp != KeypointMethod::Harris3D && kp != KeypointMethod::Sift3D) {
        EXPECT_GT(f.descriptors.rows, 10) << toString(kp) << " " << toString(desc);
      }
      EXPECT_LE(static_cast<size_t>(f.descriptors.rows), f.n_keypoints);
    }
  }
  KeypointMethod m;
  EXPECT_TRUE(parse("harris3d", &m));
  EXPECT_EQ(m, KeypointMethod::Harris3D);
  EXPECT_FALSE(parse("orb", &m));
}

TEST(Bow, PlattSigmoidIsMonotoneAndCalibrated) {
  std::vector<double> f;
  std::vector<int> y;
  for (int i = -50; i <= 50; ++i) {
    f.push_back(i / 10.0);
    y.push_back(i > 0 ? 1 : -1);
  }
  double a, b;
  fitSigmoid(f, y, &a, &b);
  EXPECT_LT(a, 0.0);  // larger decision value -> higher probability
  EXPECT_NEAR(1.0 / (1.0 + std::exp(b)), 0.5, 0.1);
}

// Trains on box/can views all around and tests on views in between.
TEST(Bow, TrainSaveLoadRecognize) {
  std::vector<cv::Mat> descs;
  std::vector<int> labels;
  cv::Mat all(0, 250, CV_32F);
  FeatureParams fp;
  unsigned seed = 10;
  for (int cls = 0; cls < 2; ++cls) {
    for (int deg = 0; deg < 360; deg += 45) {
      const auto shape = cls == 0 ? syn::Shape::Box : syn::Shape::Cylinder;
      Cloud::Ptr obj = syn::view(shape, syn::lookAt(1.0f, deg), {0, 0, 0}, 0.002f, seed++, false);
      Features f = computeFeatures(*obj, fp);
      ASSERT_GT(f.descriptors.rows, 0);
      descs.push_back(f.descriptors);
      labels.push_back(cls);
      all.push_back(f.descriptors);
    }
  }
  Vocabulary v = Vocabulary::train(all, 16, 1);
  EXPECT_EQ(v.size(), 16);
  cv::Mat h(0, 16, CV_32F);
  for (const auto& d : descs) h.push_back(v.histogram(d));
  EXPECT_NEAR(cv::sum(h.row(0))[0], 1.0, 1e-4);
  SvmParams sp;
  sp.c_values = {10.0};
  sp.gamma_values = {1.0, 4.0};
  Classifier c = Classifier::train(h, labels, {"box", "can"}, sp);
  Recognizer rec(fp, v, c);
  const std::string dir = tempDir("model");
  rec.save(dir, {{"data", "synthetic"}});
  Recognizer loaded = Recognizer::load(dir);
  ASSERT_EQ(loaded.classes(), (std::vector<std::string>{"box", "can"}));
  EXPECT_EQ(loaded.provenance().at("data"), "synthetic");

  int correct = 0, total = 0;
  for (int cls = 0; cls < 2; ++cls) {
    for (int deg = 20; deg < 360; deg += 90) {
      const auto shape = cls == 0 ? syn::Shape::Box : syn::Shape::Cylinder;
      Cloud::Ptr obj = syn::view(shape, syn::lookAt(1.2f, deg), {0, 0, 0}, 0.002f, seed++, false);
      Recognition a = rec.recognize(*obj), b = loaded.recognize(*obj);
      ASSERT_EQ(a.probabilities.size(), 2u);
      EXPECT_NEAR(a.probabilities[0] + a.probabilities[1], 1.0, 1e-6);
      EXPECT_NEAR(a.probabilities[0], b.probabilities[0], 1e-5);  // the file round-trips
      correct += a.best == cls;
      ++total;
    }
  }
  EXPECT_GE(correct, total - 1);
  auto q = loaded.queryProbabilities(loaded.recognize(*syn::view(
                                         syn::Shape::Cylinder, syn::lookAt(1.0f, 45), {0, 0, 0},
                                         0.002f, 99, false)),
                                     {"can"});
  EXPECT_DOUBLE_EQ(q[0], 1.0);
  EXPECT_THROW(loaded.queryProbabilities(loaded.recognize(*syn::view(
                                             syn::Shape::Box, syn::lookAt(1.0f, 0), {0, 0, 0},
                                             0.002f, 98, false)),
                                         {"teapot"}),
               ModelError);

  // A file of another version or another vocabulary is refused with a sentence.
  {
    std::ifstream in(dir + "/classifier.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("version: 1");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 10, "version: 7");
    std::ofstream(dir + "/classifier.yaml") << text;
  }
  EXPECT_THROW(Recognizer::load(dir), ModelError);
  EXPECT_THROW(Recognizer::load("/nonexistent"), ModelError);
}

TEST(Registration, IcpCorrectsOdometryError) {
  const Eigen::Vector3f at(0, 0, 0);
  std::vector<Frame> frames;
  std::vector<Eigen::Affine3f> truth;
  for (int i = 0; i < 4; ++i) {
    Eigen::Affine3f pose = syn::lookAt(1.0f - 0.05f * i, 20.0f + 5.0f * i);
    truth.push_back(pose);
    Cloud::Ptr obj = syn::view(syn::Shape::Box, pose, at, 0.001f, 40 + i, false);
    // Odometry error: 1.5 cm and 1 degree per frame.
    Eigen::Affine3f noisy = pose;
    if (i > 0) {
      noisy.pretranslate(Eigen::Vector3f(0.015f, -0.01f, 0.0f));
      noisy.prerotate(Eigen::AngleAxisf(0.017f, Eigen::Vector3f::UnitZ()));
    }
    frames.push_back(Frame{obj, noisy});
  }
  RegistrationResult r = registerFrames(frames);
  ASSERT_EQ(r.poses.size(), 4u);
  for (int i = 1; i < 4; ++i) {
    EXPECT_TRUE(r.icp_accepted[i]) << i;
    const Eigen::Vector3f err =
        r.poses[i] * Eigen::Vector3f(0, 0, 1.0f) - truth[i] * Eigen::Vector3f(0, 0, 1.0f);
    EXPECT_LT(err.norm(), 0.008f) << "frame " << i;  // odometry alone: > 2 cm
  }
  EXPECT_GT(r.merged->size(), frames[0].cloud->size());
  EXPECT_THROW(registerFrames({}), InputError);
}

TEST(Dataset, ListsClassFoldersAndSequences) {
  const std::string root = tempDir("dataset");
  std::filesystem::create_directories(root + "/box/seq0");
  std::filesystem::create_directories(root + "/can");
  for (int i = 0; i < 2; ++i) {
    const auto pose = syn::lookAt(1.0f, 10.0f * i);
    pcl::io::savePCDFileBinary(root + "/box/seq0/frame_" + std::to_string(i) + ".pcd",
                               *syn::view(syn::Shape::Box, pose, {0, 0, 0}, 0.002f, 60 + i));
  }
  pcl::io::savePCDFileBinary(root + "/can/view0.pcd",
                             *syn::view(syn::Shape::Cylinder, syn::lookAt(1.0f, 0), {0, 0, 0}));
  std::vector<std::string> classes;
  auto samples = listDataset(root, &classes);
  ASSERT_EQ(classes, (std::vector<std::string>{"box", "can"}));
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].frames.size(), 2u);
  SampleCloud one = loadSample(samples[0], 1, true, SegmentationParams(), RegistrationParams());
  SampleCloud two = loadSample(samples[0], 6, true, SegmentationParams(), RegistrationParams());
  EXPECT_EQ(two.n_frames, 2u);
  EXPECT_GT(two.object->size(), one.object->size());
  // The object is where it stands in the odometry frame.
  Eigen::Vector4f c;
  pcl::compute3DCentroid(*one.object, c);
  EXPECT_LT(c.head<2>().norm(), 0.05f);
  EXPECT_THROW(listDataset(root + "/can", &classes), InputError);
}

// Real Kinect frames from the PCL test data (skipped where ../shared/data is absent).
TEST(RealData, MilkCartonSceneCarpetIsThePlaneObjectsAreSeparate) {
  const std::string file = sharedData("pcl/milk_cartoon_all_small_clorox.pcd");
  if (!exists(file)) GTEST_SKIP() << file << " is absent";
  Cloud::Ptr cloud = loadPcd(file);
  SegmentationParams p;
  p.up = Eigen::Vector3f(0, -1, 0);
  p.max_tilt_deg = 45.0f;
  SegmentationResult r = Segmenter(p).segment(*cloud);
  // The carpet fills most of the view: it is the plane, seen from about 0.5 m above.
  EXPECT_GT(r.plane_inliers, 30000u);
  EXPECT_NEAR(r.plane[3], 0.47, 0.1);
  // The detergent bottle, the milk carton and the bleach bottle in front: three large,
  // separate clusters 20-30 cm tall, each standing within 1 m of the camera.
  std::vector<Cluster> near_objects;
  for (const auto& c : r.clusters) {
    if (c.centroid.z() < 1.0f && c.cloud->size() > 800) near_objects.push_back(c);
  }
  ASSERT_EQ(near_objects.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_GT(near_objects[i].height, 0.18f);
    EXPECT_LT(near_objects[i].height, 0.32f);
    for (size_t j = i + 1; j < 3; ++j) {
      EXPECT_GT((near_objects[i].centroid - near_objects[j].centroid).norm(), 0.15f);
    }
  }
}

TEST(RealData, MugOnTheTableIsOneCluster) {
  const std::string file = sharedData("pcl/table_scene_mug_stereo_textured.pcd");
  if (!exists(file)) GTEST_SKIP() << file << " is absent";
  Cloud::Ptr cloud = loadPcd(file);
  SegmentationParams p;
  p.up = Eigen::Vector3f(0, -1, 0);
  p.max_tilt_deg = 45.0f;
  SegmentationResult r = Segmenter(p).segment(*cloud);
  // Without the "up" prior the back wall wins RANSAC; with it the table is the plane.
  EXPECT_GT(r.plane.head<3>().dot(Eigen::Vector3f(0, -1, 0)), 0.7f);
  std::vector<Cluster> big;
  for (const auto& c : r.clusters) {
    if (c.cloud->size() > 200) big.push_back(c);
  }
  ASSERT_EQ(big.size(), 1u);
  EXPECT_GT(big[0].height, 0.07f);   // a mug is about 10 cm tall
  EXPECT_LT(big[0].height, 0.14f);
  EXPECT_LT(big[0].size().maxCoeff(), 0.18f);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
