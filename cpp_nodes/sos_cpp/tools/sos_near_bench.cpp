// sos_near_bench --model DIR --data DIR [--frames K] [--no-segment] [--json OUT]: accuracy,
// time, keypoints and points per object of a trained near recognizer on a labelled PCD folder.
#include "sos_cpp/near/dataset.h"
#include "sos_cpp/near/json.h"
#include "sos_cpp/near/recognizer.h"

#include <cstdlib>
#include <fstream>
#include <iostream>

using namespace sos::near;

namespace {

const char* kUsage =
    "usage: sos_near_bench --model DIR --data DIR [--frames K] [--no-segment] [--threads T]"
    " [--json OUT]\n";

int usage(const std::string& why) {
  std::cerr << "sos_near_bench: " << why << "\n" << kUsage;
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_dir, data, json_out;
  int frames = 1, threads = 0;
  bool segment = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--no-segment") {
      segment = false;
      continue;
    }
    if (i + 1 >= argc) return usage(a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--model") model_dir = v;
    else if (a == "--data") data = v;
    else if (a == "--json") json_out = v;
    else if (a == "--frames" || a == "--threads") {
      char* end = nullptr;
      long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n <= 0) return usage(a + " needs a positive integer");
      (a == "--frames" ? frames : threads) = static_cast<int>(n);
    } else {
      return usage("unknown option " + a);
    }
  }
  if (model_dir.empty() || data.empty()) return usage("--model and --data are required");

  try {
    Recognizer rec = Recognizer::load(model_dir);
    if (threads > 0) {
      FeatureParams fp = rec.featureParams();
      fp.threads = threads;
      rec = Recognizer(fp, rec.vocabulary(), rec.classifier());
    }
    std::vector<std::string> classes;
    std::vector<Sample> samples = listDataset(data, &classes);
    const auto& known = rec.classes();
    size_t n = 0, correct = 0, failed = 0;
    double ms = 0, cpu_ms = 0, seg_ms = 0, reg_ms = 0, kp = 0, pts = 0, frames_used = 0;
    std::vector<std::string> rows;
    for (const auto& s : samples) {
      const auto it = std::find(known.begin(), known.end(), s.label);
      if (it == known.end()) {
        std::cerr << "sos_near_bench: the model does not know class " << s.label << "\n";
        return 1;
      }
      const int truth = static_cast<int>(it - known.begin());
      std::string predicted;
      double p_true = 0.0;
      size_t npts = 0, nkp = 0;
      bool ok = true;
      try {
        SampleCloud sc = loadSample(s, frames, segment, datasetSegmentation(), RegistrationParams());
        Recognition r = rec.recognize(*sc.object);
        ms += r.ms;
        cpu_ms += r.cpu_ms;
        seg_ms += sc.segmentation_ms;
        reg_ms += sc.registration_ms;
        kp += r.n_keypoints;
        pts += r.n_points;
        frames_used += sc.n_frames;
        npts = r.n_points;
        nkp = r.n_keypoints;
        predicted = known[r.best];
        p_true = r.probabilities[truth];
        correct += r.best == truth;
      } catch (const InputError& e) {
        ok = false;
        ++failed;
        std::cerr << "sos_near_bench: " << s.name << ": " << e.what() << "\n";
      }
      ++n;
      rows.push_back("{\"sample\": " + json::str(s.name) + ", \"label\": " + json::str(s.label) +
                     ", \"predicted\": " + (ok ? json::str(predicted) : "null") +
                     ", \"p_true\": " + json::num(p_true, 4) + ", \"n_points\": " +
                     std::to_string(npts) + ", \"n_keypoints\": " + std::to_string(nkp) + "}");
    }
    const size_t done = n - failed;
    const double d = done ? static_cast<double>(done) : 1.0;
    const std::string out =
        "{\"model\": " + json::str(model_dir) +
        ", \"keypoints\": " + json::str(toString(rec.featureParams().keypoints)) +
        ", \"descriptor\": " + json::str(toString(rec.featureParams().descriptor)) +
        ", \"frames\": " + std::to_string(frames) + ", \"n\": " + std::to_string(n) +
        ", \"failed\": " + std::to_string(failed) +
        ", \"accuracy\": " + json::num(n ? static_cast<double>(correct) / n : 0.0, 4) +
        ", \"ms_per_object\": " + json::num(ms / d, 4) +
        ", \"cpu_ms_per_object\": " + json::num(cpu_ms / d, 4) +
        ", \"segmentation_ms_per_object\": " + json::num(seg_ms / d, 4) +
        ", \"registration_ms_per_object\": " + json::num(reg_ms / d, 4) +
        ", \"keypoints_per_object\": " + json::num(kp / d, 4) +
        ", \"points_per_object\": " + json::num(pts / d, 5) +
        ", \"frames_per_object\": " + json::num(frames_used / d, 3) +
        ", \"samples\": " + json::list(rows) + "}\n";
    if (!json_out.empty()) {
      std::ofstream f(json_out);
      if (!(f << out)) {
        std::cerr << "sos_near_bench: cannot write " << json_out << "\n";
        return 1;
      }
    }
    std::cout << "accuracy " << (n ? static_cast<double>(correct) / n : 0.0) << " over " << n
              << " objects, " << ms / d << " ms per object, " << kp / d << " keypoints, "
              << pts / d << " points (" << cpu_ms / d << " ms CPU)\n";
  } catch (const InputError& e) {
    std::cerr << "sos_near_bench: " << e.what() << "\n";
    return 1;
  } catch (const ModelError& e) {
    std::cerr << "sos_near_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
