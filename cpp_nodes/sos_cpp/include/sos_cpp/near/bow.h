// Bag-of-words over local descriptors (k-means vocabulary) and one-vs-rest SVMs with Platt
// probabilities (002 III-C-1). Both are versioned OpenCV YAML files with a provenance header.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <map>
#include <string>
#include <vector>

namespace sos {
namespace near {

// Key/value provenance written into every model file header (data, parameters, date, tool).
using Provenance = std::map<std::string, std::string>;

// A model file that is missing, of another format or of an unsupported version.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr int kModelVersion = 1;

class Vocabulary {
 public:
  // k-means++ over the rows of `descriptors` (at most `max_samples`, drawn with `seed`).
  static Vocabulary train(const cv::Mat& descriptors, int n_words, int seed,
                          int max_samples = 60000);

  // L1-normalised word histogram of the rows of `descriptors` (all zeros for no rows).
  cv::Mat histogram(const cv::Mat& descriptors) const;

  int size() const { return words_.rows; }
  int dim() const { return words_.cols; }
  const cv::Mat& words() const { return words_; }
  std::string checksum() const;  // ties a classifier to the vocabulary it was trained on

  void save(const std::string& path, const Provenance& provenance) const;
  static Vocabulary load(const std::string& path, Provenance* provenance = nullptr);

 private:
  cv::Mat words_;  // CV_32F, n_words x dim
};

struct SvmParams {
  // Grids searched by k-fold cross-validation on accuracy (one value = fixed).
  std::vector<double> c_values{1.0, 10.0, 100.0};
  std::vector<double> gamma_values{0.5, 2.0, 8.0};  // chi-square kernel exp(-gamma * chi2)
  int folds = 3;
  int seed = 1;
};

class Classifier {
 public:
  // histograms: one CV_32F row per sample; labels index into `classes`.
  static Classifier train(const cv::Mat& histograms, const std::vector<int>& labels,
                          const std::vector<std::string>& classes, const SvmParams& params,
                          std::string* report = nullptr);

  // Probability of each class (sums to 1) for one histogram row.
  std::vector<double> probabilities(const cv::Mat& histogram) const;

  const std::vector<std::string>& classes() const { return classes_; }
  double cvAccuracy() const { return cv_accuracy_; }

  void save(const std::string& path, const Provenance& provenance,
            const std::string& vocabulary_checksum) const;
  static Classifier load(const std::string& path, Provenance* provenance = nullptr,
                         std::string* vocabulary_checksum = nullptr);

 private:
  std::vector<std::string> classes_;
  std::vector<cv::Ptr<cv::ml::SVM>> svms_;  // one-vs-rest, label 1 = the class
  std::vector<double> signs_;               // OpenCV's raw sign: +1 when positive = class
  std::vector<double> platt_a_, platt_b_;   // P(class | f) = 1 / (1 + exp(A f + B))
  double c_ = 0.0, gamma_ = 0.0, cv_accuracy_ = 0.0;
};

// Platt's sigmoid fitted to decision values `f` with targets y in {+1, -1} (Lin, Lin and Weng's
// Newton method, as in libsvm).
void fitSigmoid(const std::vector<double>& f, const std::vector<int>& y, double* a, double* b);

// UTC time as 2026-01-31T12:00:00Z, for provenance.
std::string utcNow();

}  // namespace near
}  // namespace sos
