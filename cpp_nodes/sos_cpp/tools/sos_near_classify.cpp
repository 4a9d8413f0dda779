// sos_near_classify --model DIR [--params FILE] --target X,Y,Z[,R] FRAME.pcd [...] [--json OUT]
// sos_near_classify --model DIR [--params FILE] --serve
//   The near_recognizer node's recognition (sos::near::NearPipeline, the same parameters from
//   config/near_recognizer.yaml) on PCD frames: each a whole camera frame in the optical frame
//   with the camera pose in the fixed frame in VIEWPOINT; the target X,Y,Z is in the fixed frame
//   (R overrides roi_radius). Prints one JSON object: status (recognized | no_object | no_depth |
//   could_not_look), probabilities of every model class and the best of them (null unless
//   recognized), points, returns near the target, frames used, centroid, each frame's status.
//   --serve loads the model once and answers requests on stdin, one per line,
//   "X,Y,Z[,R] FRAME.pcd [FRAME.pcd ...]", or "X,Y,Z[,R] @K" followed by K frames on stdin, each
//   a line "W H TX TY TZ QW QX QY QZ" (the camera pose) and W*H float32 x y z then W*H uint8
//   r g b (row-major, NaN = no return), with one JSON line each (bad requests get
//   {"status": "error", "error": ...} and the tool serves on); an empty line or EOF ends.
//   --params defaults to the sos_cpp package's config/near_recognizer.yaml (found by rospack).
#include "sos_cpp/near/json.h"
#include "sos_cpp/near/pipeline.h"
#include "sos_cpp/yaml_params.h"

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
    "usage: sos_near_classify --model DIR [--params FILE] --target X,Y,Z[,R] FRAME.pcd [...]"
    " [--json OUT] [--threads T]\n"
    "       sos_near_classify --model DIR [--params FILE] --serve [--threads T]"
    "   (stdin lines: X,Y,Z[,R] FRAME.pcd [FRAME.pcd ...])\n";

int usage(const std::string& why) {
  std::cerr << "sos_near_classify: " << why << "\n" << kUsage;
  return 2;
}

struct Target {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  float radius = 0.0f;  // 0 = the parameters' roi_radius
};

// X,Y,Z or X,Y,Z,R with finite numbers, R in the documented roi_radius range.
bool parseTarget(const std::string& text, Target* t, std::string* why) {
  std::stringstream ss(text);
  std::string part;
  std::vector<double> v;
  while (std::getline(ss, part, ',')) {
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || !end || *end != '\0' || !std::isfinite(x)) {
      *why = "bad target '" + text + "': need X,Y,Z or X,Y,Z,R (finite numbers)";
      return false;
    }
    v.push_back(x);
  }
  if (v.size() != 3 && v.size() != 4) {
    *why = "bad target '" + text + "': need X,Y,Z or X,Y,Z,R";
    return false;
  }
  t->point = Eigen::Vector3d(v[0], v[1], v[2]);
  t->radius = v.size() == 4 ? static_cast<float>(v[3]) : 0.0f;
  if (v.size() == 4 && !(v[3] >= 0.05 && v[3] <= 1.0)) {
    *why = "bad target '" + text + "': R (roi_radius) must be in 0.05 - 1.0 m";
    return false;
  }
  return true;
}

// A frame from a PCD file; throws InputError naming the file when it cannot be read or has no
// camera pose. An empty or all-NaN file is a frame (its status says so), not an error.
NearFrame loadFrame(const std::string& path) {
  Cloud::Ptr c = loadPcd(path);
  if (c->sensor_orientation_.angularDistance(Eigen::Quaternionf::Identity()) < 1e-6f &&
      c->sensor_origin_.head<3>().norm() < 1e-9f) {
    throw InputError(path + " has no camera pose (VIEWPOINT 0 0 0 1 0 0 0): the target and "
                            "the crop are in the fixed frame");
  }
  return viewpointFrame(c, path);
}

std::string frameRows(const NearResult& r) {
  std::vector<std::string> rows;
  for (const auto& f : r.frames) {
    rows.push_back("{\"status\": " + json::str(toString(f.status)) +
                   ", \"crop_points\": " + std::to_string(f.crop_points) +
                   ", \"returns\": " + std::to_string(f.returns) +
                   ", \"clusters\": " + std::to_string(f.segmentation.clusters.size()) +
                   (f.detail.empty() ? "" : ", \"detail\": " + json::str(f.detail)) + "}");
  }
  return json::list(rows);
}

// K frames from stdin (see the header). Throws InputError for a bad header or short data.
std::vector<NearFrame> readFrames(size_t k) {
  std::vector<NearFrame> frames;
  for (size_t i = 0; i < k; ++i) {
    std::string head;
    std::getline(std::cin, head);
    std::istringstream in(head);
    size_t w = 0, h = 0;
    double v[7];
    in >> w >> h;
    for (double& x : v) in >> x;
    if (!in || w * h == 0 || w * h > 20000000) {
      throw InputError("frame " + std::to_string(i) + ": bad header '" + head +
                       "' (W H TX TY TZ QW QX QY QZ)");
    }
    std::vector<float> xyz(3 * w * h);
    std::vector<uint8_t> rgb(3 * w * h);
    if (!std::cin.read(reinterpret_cast<char*>(xyz.data()), xyz.size() * 4) ||
        !std::cin.read(reinterpret_cast<char*>(rgb.data()), rgb.size())) {
      throw InputError("frame " + std::to_string(i) + ": fewer bytes than " + std::to_string(w) +
                       " x " + std::to_string(h) + " points");
    }
    Cloud::Ptr c(new Cloud(static_cast<uint32_t>(w), static_cast<uint32_t>(h)));
    for (size_t j = 0; j < w * h; ++j) {
      PointT& p = c->points[j];
      p.x = xyz[3 * j], p.y = xyz[3 * j + 1], p.z = xyz[3 * j + 2];
      p.r = rgb[3 * j], p.g = rgb[3 * j + 1], p.b = rgb[3 * j + 2];
      p.a = 0;  // as PCL reads a PCD's packed "rgb" field
    }
    NearFrame f;
    f.cloud = c;
    f.position = Eigen::Vector3d(v[0], v[1], v[2]);
    f.orientation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
    f.name = "stdin frame " + std::to_string(i);
    frames.push_back(f);
  }
  return frames;
}

std::string answer(const NearPipeline& pipe, const Target& t, const std::vector<NearFrame>& frames) {
  if (frames.empty()) throw InputError("give at least one PCD frame");
  const NearResult r = pipe.run(frames, t.point, t.radius);
  std::vector<std::string> names, files_json, probs;
  for (const auto& c : pipe.classes()) names.push_back(json::str(c));
  for (const auto& f : frames) files_json.push_back(json::str(f.name));
  for (double v : r.recognition.probabilities) probs.push_back(json::num(v, 17));
  const bool ok = r.recognized();
  const int best = ok ? r.recognition.best : -1;
  return "{\"status\": " + json::str(toString(r.status)) +
         ", \"classes\": " + json::list(names) + ", \"target\": " +
         json::vec(t.point.cast<float>()) + ", \"roi_radius\": " +
         json::num(r.roi_radius, 4) + ", \"frame_names\": " + json::list(files_json) +
         ", \"frames\": " + frameRows(r) +
         ", \"predicted\": " + (ok ? json::str(pipe.classes()[best]) : "null") +
         ", \"probability\": " + (ok ? json::num(r.recognition.probabilities[best], 17) : "0") +
         ", \"probabilities\": " + (ok ? json::list(probs) : "[]") +
         ", \"n_points\": " + std::to_string(r.n_points) +
         ", \"n_returns\": " + std::to_string(r.n_returns) +
         ", \"n_keypoints\": " + std::to_string(r.recognition.n_keypoints) +
         ", \"frames_used\": " + std::to_string(r.frames_used) +
         ", \"centroid\": " + (r.cloud ? json::vec(r.centroid) : "null") +
         ", \"message\": " + json::str(r.message) + ", \"ms\": " + json::num(r.ms, 5) + "}";
}

std::string errorJson(const std::string& why) {
  return "{\"status\": \"error\", \"error\": " + json::str(why) + "}";
}

int serve(const NearPipeline& pipe) {
  std::string line;
  while (std::getline(std::cin, line) && !line.empty()) {
    std::stringstream ss(line);
    std::string target_text, f, why;
    std::vector<std::string> files;
    ss >> target_text;
    while (ss >> f) files.push_back(f);
    Target t;
    std::string out;
    const bool piped = files.size() == 1 && files[0].size() > 1 && files[0][0] == '@';
    std::vector<NearFrame> frames;
    if (piped) {  // read the frames first, whatever the target: the stream must stay in step
      try {
        frames = readFrames(std::strtoul(files[0].c_str() + 1, nullptr, 10));
      } catch (const std::exception& e) {
        std::cout << errorJson(std::string(e.what()) + " (stdin is out of step: the tool stops)")
                  << "\n" << std::flush;
        return 1;
      }
    }
    try {
      if (!piped) {
        for (const auto& path : files) frames.push_back(loadFrame(path));
      }
      if (!parseTarget(target_text, &t, &why)) throw InputError(why);
      out = answer(pipe, t, frames);
    } catch (const std::exception& e) {
      out = errorJson(e.what());
    }
    std::cout << out << "\n" << std::flush;
  }
  return 0;
}

[[noreturn]] void fail(const std::string& what) {
  std::cerr << "sos_near_classify: " << what << "\n";
  std::exit(1);
}

// The model with the parameters of `params_file` (the package config when empty); exits 1
// with one sentence naming the file when either cannot be read.
NearPipeline load(const std::string& model_dir, std::string params_file, int threads) {
  NearParams params;
  try {
    if (params_file.empty()) params_file = sos::packageConfig("sos_cpp", "near_recognizer.yaml");
    params = readNearParams(sos::YamlParams(params_file));
  } catch (const sos::ParamError& e) {
    fail(e.what());
  }
  try {
    Recognizer rec = Recognizer::load(model_dir);
    if (threads > 0) {
      FeatureParams fp = rec.featureParams();
      fp.threads = threads;
      rec = Recognizer(fp, rec.vocabulary(), rec.classifier());
    }
    return NearPipeline(params, rec);
  } catch (const std::exception& e) {
    fail("cannot load the model " + model_dir + ": " + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_dir, json_out, params_file, why;
  std::vector<std::string> files;
  Target target;
  bool have_target = false, serve_mode = false;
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
      } else if (a == "--params") {
        params_file = v;
      } else if (a == "--json") {
        json_out = v;
      } else if (a == "--target" || a == "--roi") {
        if (!parseTarget(v, &target, &why)) return usage(why);
        have_target = true;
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
  if (!serve_mode && !have_target) return usage("--target is required");
  if (!serve_mode && files.empty()) return usage("give at least one PCD frame");

  const NearPipeline pipe = load(model_dir, params_file, threads);
  // PCL's info lines go to stdout, where the answers are: keep warnings (stderr) and above
  pcl::console::setVerbosityLevel(pcl::console::L_WARN);
  if (serve_mode) return serve(pipe);
  std::string out;
  try {
    std::vector<NearFrame> frames;
    for (const auto& path : files) frames.push_back(loadFrame(path));
    out = answer(pipe, target, frames) + "\n";
  } catch (const std::exception& e) {
    fail(e.what());
  }
  std::cout << out;
  if (!json_out.empty()) {
    std::ofstream f(json_out);
    if (!(f << out)) fail("cannot write " + json_out);
  }
  return 0;
}
