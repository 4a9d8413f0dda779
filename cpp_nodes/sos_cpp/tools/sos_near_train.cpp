// sos_near_train --data DIR --model OUT_DIR [options]: learn the bag-of-words vocabulary and
// the SVMs of the near recognizer from a labelled PCD folder (see sos_cpp/near/dataset.h).
#include "sos_cpp/near/dataset.h"
#include "sos_cpp/near/json.h"
#include "sos_cpp/near/recognizer.h"

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace sos::near;

namespace {

const char* kUsage =
    "usage: sos_near_train --data DIR --model OUT_DIR [--keypoints subsample1cm|subsample2cm|"
    "sift3d|harris3d]\n"
    "         [--descriptor pfhrgb|shotcolor] [--words N] [--frames K] [--no-segment]\n"
    "         [--C a,b,..] [--gamma a,b,..] [--seed S] [--threads T] [--json OUT]\n";

int usage(const std::string& why) {
  std::cerr << "sos_near_train: " << why << "\n" << kUsage;
  return 2;
}

bool parseList(const std::string& s, std::vector<double>* out) {
  out->clear();
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) {
    char* end = nullptr;
    double v = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || v <= 0) return false;
    out->push_back(v);
  }
  return !out->empty();
}

bool parseInt(const std::string& s, int* out) {
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v <= 0) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data, model, json_out;
  FeatureParams fp;
  SvmParams svm;
  int words = 100, frames = 1, seed = 1;
  bool segment = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    const std::string v = has ? argv[i + 1] : "";
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--no-segment") {
      segment = false;
      continue;
    }
    if (!has) return usage(a + " needs a value");
    ++i;
    if (a == "--data") data = v;
    else if (a == "--model") model = v;
    else if (a == "--json") json_out = v;
    else if (a == "--keypoints") {
      if (!parse(v, &fp.keypoints)) return usage("unknown keypoint method " + v);
    } else if (a == "--descriptor") {
      if (!parse(v, &fp.descriptor)) return usage("unknown descriptor " + v);
    } else if (a == "--words") {
      if (!parseInt(v, &words)) return usage("--words needs a positive integer");
    } else if (a == "--frames") {
      if (!parseInt(v, &frames)) return usage("--frames needs a positive integer");
    } else if (a == "--seed") {
      if (!parseInt(v, &seed)) return usage("--seed needs a positive integer");
    } else if (a == "--threads") {
      if (!parseInt(v, &fp.threads)) return usage("--threads needs a positive integer");
    } else if (a == "--C") {
      if (!parseList(v, &svm.c_values)) return usage("--C needs positive numbers a,b,..");
    } else if (a == "--gamma") {
      if (!parseList(v, &svm.gamma_values)) return usage("--gamma needs positive numbers a,b,..");
    } else {
      return usage("unknown option " + a);
    }
  }
  if (data.empty() || model.empty()) return usage("--data and --model are required");
  svm.seed = seed;

  try {
    Stopwatch watch;
    std::vector<std::string> classes;
    std::vector<Sample> samples = listDataset(data, &classes);
    std::vector<cv::Mat> descriptors;
    std::vector<int> labels;
    cv::Mat all(0, descriptorSize(fp.descriptor), CV_32F);
    size_t skipped = 0;
    double feature_ms = 0.0;
    for (const auto& s : samples) {
      try {
        SampleCloud sc = loadSample(s, frames, segment, datasetSegmentation(), RegistrationParams());
        Features f = computeFeatures(*sc.object, fp);
        feature_ms += f.ms;
        if (f.descriptors.rows == 0) {
          ++skipped;
          continue;
        }
        descriptors.push_back(f.descriptors);
        labels.push_back(static_cast<int>(
            std::find(classes.begin(), classes.end(), s.label) - classes.begin()));
        all.push_back(f.descriptors);
      } catch (const InputError& e) {
        ++skipped;
        std::cerr << "sos_near_train: skipping " << s.name << ": " << e.what() << "\n";
      }
    }
    if (descriptors.size() < 2 * classes.size()) {
      std::cerr << "sos_near_train: too few usable samples (" << descriptors.size() << ")\n";
      return 1;
    }
    if (all.rows < words) {
      std::cerr << "sos_near_train: " << all.rows << " descriptors are fewer than --words "
                << words << "\n";
      return 1;
    }
    Vocabulary vocab = Vocabulary::train(all, words, seed);
    cv::Mat hist(0, vocab.size(), CV_32F);
    for (const auto& d : descriptors) hist.push_back(vocab.histogram(d));
    std::string report;
    Classifier clf = Classifier::train(hist, labels, classes, svm, &report);
    std::cerr << report;
    Provenance prov{{"tool", "sos_near_train"},
                    {"data", data},
                    {"n_samples", std::to_string(descriptors.size())},
                    {"n_skipped", std::to_string(skipped)},
                    {"n_descriptors", std::to_string(all.rows)},
                    {"n_words", std::to_string(words)},
                    {"frames", std::to_string(frames)},
                    {"segment", segment ? "true" : "false"},
                    {"seed", std::to_string(seed)}};
    Recognizer(fp, vocab, clf).save(model, prov);
    std::vector<std::string> cls;
    for (const auto& c : classes) cls.push_back(json::str(c));
    const std::string out =
        "{\"model\": " + json::str(model) + ", \"keypoints\": " + json::str(toString(fp.keypoints)) +
        ", \"descriptor\": " + json::str(toString(fp.descriptor)) +
        ", \"classes\": " + json::list(cls) + ", \"n_samples\": " +
        std::to_string(descriptors.size()) + ", \"n_skipped\": " + std::to_string(skipped) +
        ", \"n_descriptors\": " + std::to_string(all.rows) + ", \"n_words\": " +
        std::to_string(words) + ", \"cv_accuracy\": " + json::num(clf.cvAccuracy(), 4) +
        ", \"feature_ms_per_sample\": " + json::num(feature_ms / descriptors.size(), 4) +
        ", \"seconds\": " + json::num(watch.ms() / 1000.0, 4) + "}\n";
    std::cout << out;
    if (!json_out.empty()) {
      std::ofstream f(json_out);
      if (!(f << out)) {
        std::cerr << "sos_near_train: cannot write " << json_out << "\n";
        return 1;
      }
    }
  } catch (const InputError& e) {
    std::cerr << "sos_near_train: " << e.what() << "\n";
    return 1;
  } catch (const ModelError& e) {
    std::cerr << "sos_near_train: " << e.what() << "\n";
    return 1;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sos_near_train: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
