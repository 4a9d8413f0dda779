// Recognize an object cloud as one of the library's classes: features -> bag of words -> SVM
// probabilities. A model is a directory holding vocabulary.yaml and classifier.yaml.
#pragma once

#include "sos_cpp/near/bow.h"
#include "sos_cpp/near/features.h"

#include <string>
#include <vector>

namespace sos {
namespace near {

struct Recognition {
  std::vector<double> probabilities;  // per model class, sums to 1
  int best = -1;                      // index of the most probable class
  size_t n_points = 0;                // object points after downsampling
  size_t n_keypoints = 0;
  double ms = 0.0;                    // features + histogram + SVM, wall clock
  double cpu_ms = 0.0;                // the same, process CPU time
};

class Recognizer {
 public:
  Recognizer(const FeatureParams& features, const Vocabulary& vocabulary,
             const Classifier& classifier);

  // Throws ModelError for a missing, foreign or outdated model, or a vocabulary/classifier
  // pair that was not trained together.
  static Recognizer load(const std::string& model_dir);

  // Throws InputError for an object with too few points.
  Recognition recognize(const Cloud& object) const;

  // Probabilities of `queries` renormalised among them; throws ModelError naming a query
  // the model does not know.
  std::vector<double> queryProbabilities(const Recognition& r,
                                         const std::vector<std::string>& queries) const;

  void save(const std::string& model_dir, const Provenance& provenance) const;

  const std::vector<std::string>& classes() const { return classifier_.classes(); }
  const FeatureParams& featureParams() const { return features_; }
  const Vocabulary& vocabulary() const { return vocabulary_; }
  const Classifier& classifier() const { return classifier_; }
  const Provenance& provenance() const { return provenance_; }

 private:
  FeatureParams features_;
  Vocabulary vocabulary_;
  Classifier classifier_;
  Provenance provenance_;
};

// Feature parameters as provenance entries and back (stored in vocabulary.yaml).
Provenance toProvenance(const FeatureParams& p);
FeatureParams featureParamsFrom(const Provenance& p);

}  // namespace near
}  // namespace sos
