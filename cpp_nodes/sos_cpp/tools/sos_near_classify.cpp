// sos_near_classify --model DIR --roi X,Y,Z,R FRAME.pcd [FRAME.pcd ...] [--json OUT]
// sos_near_classify --model DIR --serve
//   What the near_recognizer node does with an ROI, on PCD frames instead of topics: in each
//   frame (camera optical frame, VIEWPOINT = camera pose in the fixed frame) remove the floor
//   plane, cluster, take the cluster nearest the ROI centre (X,Y,Z in the fixed frame, within R
//   m horizontally); register the frames' clusters by ICP and classify the merged cloud
//   (PFHRGB BoW + SVM). Prints one JSON object: predicted class (null when no frame has an
//   object near the ROI), probabilities of every model class, points, frames used, centroid.
//   --serve loads the model once and answers requests on stdin, one per line,
//   "X,Y,Z,R FRAME.pcd [FRAME.pcd ...]", with one JSON line each (bad requests get
//   {"error": ...} and the tool serves on); an empty line or EOF ends.
#include "sos_cpp/near/dataset.h"
#include "sos_cpp/near/json.h"
#include "sos_cpp/near/recognizer.h"

#include <pcl/common/centroid.h>
#include <pcl/console/print.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace sos::near;

namespace {

const char* kUsage =
    "usage: sos_near_classify --model DIR --roi X,Y,Z,R FRAME.pcd [FRAME.pcd ...] [--json OUT]"
    " [--threads T]\n       sos_near_classify --model DIR --serve [--threads T]"
    "   (stdin lines: X,Y,Z,R FRAME.pcd [FRAME.pcd ...])\n";

int usage(const std::string& why) {
  std::cerr << "sos_near_classify: " << why << "\n" << kUsage;
  return 2;
}

// X,Y,Z,R with finite numbers and R > 0; false otherwise.
bool parseRoi(const std::string& text, Roi* roi) {
  std::stringstream ss(text);
  std::string part;
  float v[4];
  int k = 0;
  while (std::getline(ss, part, ',')) {
    if (k >= 4) return false;
    char* end = nullptr;
    v[k] = std::strtof(part.c_str(), &end);
    if (part.empty() || !end || *end != '\0' || !std::isfinite(v[k])) return false;
    ++k;
  }
  if (k != 4 || v[3] <= 0.0f) return false;
  roi->center = Eigen::Vector3f(v[0], v[1], v[2]);
  roi->radius = v[3];
  return true;
}

// One recognition. Throws InputError for unreadable, empty or all-NaN frames (the caller's
// fault); a frame without floor or object is skipped and named in "frames".
std::string classify(const Recognizer& rec, const Roi& roi, const std::vector<std::string>& files) {
  Stopwatch watch;
  if (files.empty()) throw InputError("give at least one PCD frame");
  std::vector<Cloud::Ptr> clouds;
  for (const auto& path : files) {
    Cloud::Ptr c = loadPcd(path);
    try {
      finitePoints(*c);
    } catch (const InputError& e) {
      throw InputError(path + ": " + e.what());
    }
    clouds.push_back(c);
  }
  std::vector<Frame> objects;
  std::vector<std::string> frame_rows;
  for (size_t i = 0; i < clouds.size(); ++i) {
    const Cloud& scene = *clouds[i];
    SegmentationParams p = datasetSegmentation();  // the segmentation the model was trained on
    p.up = upInSensorFrame(scene);
    const Eigen::Affine3f pose = sensorPose(scene);
    Roi local;
    local.center = pose.inverse() * roi.center;
    local.radius = roi.radius;
    std::string status;
    int n_clusters = 0;
    try {
      SegmentationResult seg = Segmenter(p).segment(scene, local);
      // A cluster reaching the top of the height band was cut there: the foot of something
      // taller (a table or chair leg, a wall), not a small object standing on the floor.
      std::vector<Cluster> small;
      for (auto& c : seg.clusters) {
        if (c.height < p.max_height - 0.02f) small.push_back(c);
      }
      seg.clusters.swap(small);
      n_clusters = static_cast<int>(seg.clusters.size());
      const int k = nearestCluster(seg, local.center, roi.radius);
      if (k < 0) {
        status = "no object cluster";
      } else {
        objects.push_back(Frame{seg.clusters[k].cloud, pose});
        status = "used";
      }
    } catch (const InputError& e) {
      status = e.what();  // e.g. no floor plane in this crop: the other frames may still do
    }
    frame_rows.push_back("{\"file\": " + json::str(files[i]) + ", \"status\": " + json::str(status) +
                         ", \"clusters\": " + std::to_string(n_clusters) + "}");
  }
  const auto& classes = rec.classes();
  std::vector<std::string> names;
  for (const auto& c : classes) names.push_back(json::str(c));
  std::string head = "{\"classes\": " + json::list(names) + ", \"roi\": " + json::vec(roi.center) +
                     ", \"roi_radius\": " + json::num(roi.radius, 4) +
                     ", \"frames\": " + json::list(frame_rows);
  if (objects.empty()) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "no object within " << roi.radius << " m of (" << roi.center.x() << ", " << roi.center.y()
        << ") in " << files.size() << " frame(s)";
    return head + ", \"predicted\": null, \"message\": " + json::str(msg.str()) +
           ", \"n_points\": 0, \"frames_used\": 0, \"ms\": " + json::num(watch.ms(), 5) + "}";
  }
  RegistrationResult reg = registerFrames(objects);
  Recognition r;
  try {
    r = rec.recognize(*reg.merged);
  } catch (const InputError& e) {
    return head + ", \"predicted\": null, \"message\": " + json::str(e.what()) +
           ", \"n_points\": " + std::to_string(reg.merged->size()) +
           ", \"frames_used\": " + std::to_string(objects.size()) + ", \"ms\": " +
           json::num(watch.ms(), 5) + "}";
  }
  Eigen::Vector4f c;
  pcl::compute3DCentroid(*reg.merged, c);
  std::vector<std::string> probs;
  for (double v : r.probabilities) probs.push_back(json::num(v, 5));
  return head + ", \"predicted\": " + json::str(classes[r.best]) +
         ", \"probability\": " + json::num(r.probabilities[r.best], 5) +
         ", \"probabilities\": " + json::list(probs) +
         ", \"n_points\": " + std::to_string(reg.merged->size()) +
         ", \"n_keypoints\": " + std::to_string(r.n_keypoints) +
         ", \"frames_used\": " + std::to_string(objects.size()) +
         ", \"centroid\": " + json::vec(c.head<3>()) + ", \"ms\": " + json::num(watch.ms(), 5) + "}";
}

int serve(const Recognizer& rec) {
  std::string line;
  while (std::getline(std::cin, line) && !line.empty()) {
    std::stringstream ss(line);
    std::string roi_text, f;
    std::vector<std::string> files;
    ss >> roi_text;
    while (ss >> f) files.push_back(f);
    Roi roi;
    std::string out;
    if (!parseRoi(roi_text, &roi)) {
      out = "{\"error\": " + json::str("bad ROI '" + roi_text + "': need X,Y,Z,R with R > 0") + "}";
    } else {
      try {
        out = classify(rec, roi, files);
      } catch (const std::exception& e) {
        out = "{\"error\": " + json::str(e.what()) + "}";
      }
    }
    std::cout << out << "\n" << std::flush;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_dir, json_out;
  std::vector<std::string> files;
  Roi roi;
  bool have_roi = false, serve_mode = false;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--serve") {
      serve_mode = true;
      continue;
    }
    if (a.size() > 1 && a[0] == '-' && a[1] == '-') {
      if (i + 1 >= argc) return usage(a + " needs a value");
      const std::string v = argv[++i];
      if (a == "--model") {
        model_dir = v;
      } else if (a == "--json") {
        json_out = v;
      } else if (a == "--roi") {
        if (!parseRoi(v, &roi)) return usage("--roi needs four finite numbers X,Y,Z,R with R > 0");
        have_roi = true;
      } else if (a == "--threads") {
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || n <= 0) return usage("--threads needs a positive integer");
        threads = static_cast<int>(n);
      } else {
        return usage("unknown option " + a);
      }
    } else {
      files.push_back(a);
    }
  }
  if (model_dir.empty()) return usage("--model is required");
  if (!serve_mode && !have_roi) return usage("--roi is required");
  if (!serve_mode && files.empty()) return usage("give at least one PCD frame");

  Recognizer rec = [&]() {
    try {
      return Recognizer::load(model_dir);
    } catch (const std::exception& e) {  // ModelError, or OpenCV's parser on a corrupt file
      std::string what = e.what();
      const size_t nl = what.find('\n');
      std::cerr << "sos_near_classify: cannot load the model " << model_dir << ": "
                << what.substr(0, nl) << "\n";
      std::exit(1);
    }
  }();
  if (threads > 0) {
    FeatureParams fp = rec.featureParams();
    fp.threads = threads;
    rec = Recognizer(fp, rec.vocabulary(), rec.classifier());
  }
  // PCL's info lines go to stdout, where the answers are: keep warnings (stderr) and above
  pcl::console::setVerbosityLevel(pcl::console::L_WARN);
  if (serve_mode) return serve(rec);
  std::string out;
  try {
    out = classify(rec, roi, files) + "\n";
  } catch (const std::exception& e) {
    std::cerr << "sos_near_classify: " << e.what() << "\n";
    return 1;
  }
  std::cout << out;
  if (!json_out.empty()) {
    std::ofstream f(json_out);
    if (!(f << out)) {
      std::cerr << "sos_near_classify: cannot write " << json_out << "\n";
      return 1;
    }
  }
  return 0;
}
