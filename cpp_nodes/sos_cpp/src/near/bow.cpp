#include "sos_cpp/near/bow.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

namespace sos {
namespace near {

std::string utcNow() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

namespace {

void writeHeader(cv::FileStorage& fs, const std::string& format, const Provenance& provenance) {
  fs << "format" << format << "version" << kModelVersion << "created" << utcNow();
  fs << "provenance" << "{";
  for (const auto& kv : provenance) fs << kv.first << kv.second;
  fs << "}";
}

cv::FileStorage openModel(const std::string& path, const std::string& format,
                          Provenance* provenance) {
  if (!std::ifstream(path).good()) throw ModelError("cannot read model file " + path);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception&) {
    throw ModelError(path + " is not a readable model file");
  }
  if (!fs.isOpened()) throw ModelError("cannot read model file " + path);
  std::string f;
  fs["format"] >> f;
  if (f != format) throw ModelError(path + " is not a " + format + " file");
  int version = 0;
  fs["version"] >> version;
  if (version != kModelVersion) {
    throw ModelError(path + " has version " + std::to_string(version) + "; this build reads " +
                     std::to_string(kModelVersion) + " (retrain with ./sos train near)");
  }
  if (provenance) {
    provenance->clear();
    cv::FileNode p = fs["provenance"];
    for (auto it = p.begin(); it != p.end(); ++it) {
      std::string v;
      (*it) >> v;
      (*provenance)[(*it).name()] = v;
    }
  }
  return fs;
}

cv::Ptr<cv::ml::SVM> makeSvm(double c, double gamma) {
  auto svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::CHI2);
  svm->setC(c);
  svm->setGamma(gamma);
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        2000, 1e-4));
  return svm;
}

// Decision value with a fixed sign: positive means "is the class".
double decision(const cv::ml::SVM& svm, const cv::Mat& row, double sign) {
  return sign * svm.predict(row, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
}

// OpenCV's raw output sign depends on its internal label order; learn it from the data.
double learnSign(const cv::ml::SVM& svm, const cv::Mat& x, const cv::Mat& y01) {
  double s = 0.0;
  for (int i = 0; i < x.rows; ++i) {
    const double f = svm.predict(x.row(i), cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    s += (y01.at<int>(i) == 1 ? f : -f);
  }
  return s >= 0.0 ? 1.0 : -1.0;
}

}  // namespace

Vocabulary Vocabulary::train(const cv::Mat& descriptors, int n_words, int seed,
                             int max_samples) {
  if (descriptors.rows < n_words) {
    throw std::invalid_argument("need at least " + std::to_string(n_words) +
                                " descriptors for the vocabulary, got " +
                                std::to_string(descriptors.rows));
  }
  cv::Mat data = descriptors;
  if (descriptors.rows > max_samples) {
    std::vector<int> idx(descriptors.rows);
    std::iota(idx.begin(), idx.end(), 0);
    std::mt19937 rng(seed);
    std::shuffle(idx.begin(), idx.end(), rng);
    data = cv::Mat(max_samples, descriptors.cols, CV_32F);
    for (int i = 0; i < max_samples; ++i) descriptors.row(idx[i]).copyTo(data.row(i));
  }
  cv::setRNGSeed(seed);
  cv::Mat labels;
  Vocabulary v;
  cv::kmeans(data, n_words, labels,
             cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 30, 1e-4), 1,
             cv::KMEANS_PP_CENTERS, v.words_);
  return v;
}

cv::Mat Vocabulary::histogram(const cv::Mat& descriptors) const {
  cv::Mat h = cv::Mat::zeros(1, size(), CV_32F);
  if (descriptors.empty()) return h;
  // |d - w|^2 = |d|^2 - 2 d.w + |w|^2; one matrix product instead of a loop over words.
  cv::Mat dots = descriptors * words_.t();
  cv::Mat wn;
  cv::reduce(words_.mul(words_), wn, 1, cv::REDUCE_SUM);
  float* hp = h.ptr<float>();
  for (int i = 0; i < dots.rows; ++i) {
    const float* dp = dots.ptr<float>(i);
    int best = 0;
    float best_d = std::numeric_limits<float>::max();
    for (int w = 0; w < size(); ++w) {
      const float d = wn.at<float>(w) - 2.0f * dp[w];
      if (d < best_d) {
        best_d = d;
        best = w;
      }
    }
    hp[best] += 1.0f;
  }
  h /= static_cast<float>(descriptors.rows);
  return h;
}

std::string Vocabulary::checksum() const {
  // FNV-1a over the word bytes.
  unsigned long long hash = 1469598103934665603ULL;
  cv::Mat w = words_.isContinuous() ? words_ : words_.clone();
  const unsigned char* p = w.ptr<unsigned char>();
  for (size_t i = 0; i < w.total() * w.elemSize(); ++i) {
    hash ^= p[i];
    hash *= 1099511628211ULL;
  }
  std::ostringstream os;
  os << std::hex << hash;
  return os.str();
}

void Vocabulary::save(const std::string& path, const Provenance& provenance) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw ModelError("cannot write " + path);
  writeHeader(fs, "sos_near_vocabulary", provenance);
  fs << "n_words" << size() << "dim" << dim() << "checksum" << checksum();
  fs << "words" << words_;
}

Vocabulary Vocabulary::load(const std::string& path, Provenance* provenance) {
  cv::FileStorage fs = openModel(path, "sos_near_vocabulary", provenance);
  Vocabulary v;
  fs["words"] >> v.words_;
  if (v.words_.empty() || v.words_.type() != CV_32F) throw ModelError(path + " has no words");
  return v;
}

void fitSigmoid(const std::vector<double>& f, const std::vector<int>& y, double* a,
                double* b) {
  // Lin, Lin and Weng (2007), "A note on Platt's probabilistic outputs for SVMs", Alg. 1.
  double prior1 = 0, prior0 = 0;
  for (int v : y) (v > 0 ? prior1 : prior0) += 1;
  const int max_iter = 100;
  const double min_step = 1e-10, sigma = 1e-12, eps = 1e-5;
  const double hi = (prior1 + 1.0) / (prior1 + 2.0), lo = 1.0 / (prior0 + 2.0);
  const size_t n = f.size();
  std::vector<double> t(n);
  for (size_t i = 0; i < n; ++i) t[i] = y[i] > 0 ? hi : lo;
  double A = 0.0, B = std::log((prior0 + 1.0) / (prior1 + 1.0)), fval = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double fApB = f[i] * A + B;
    fval += fApB >= 0 ? t[i] * fApB + std::log1p(std::exp(-fApB))
                      : (t[i] - 1) * fApB + std::log1p(std::exp(fApB));
  }
  for (int iter = 0; iter < max_iter; ++iter) {
    double h11 = sigma, h22 = sigma, h21 = 0, g1 = 0, g2 = 0;
    for (size_t i = 0; i < n; ++i) {
      const double fApB = f[i] * A + B;
      double p, q;
      if (fApB >= 0) {
        p = std::exp(-fApB) / (1.0 + std::exp(-fApB));
        q = 1.0 / (1.0 + std::exp(-fApB));
      } else {
        p = 1.0 / (1.0 + std::exp(fApB));
        q = std::exp(fApB) / (1.0 + std::exp(fApB));
      }
      const double d2 = p * q;
      h11 += f[i] * f[i] * d2;
      h22 += d2;
      h21 += f[i] * d2;
      const double d1 = t[i] - p;
      g1 += f[i] * d1;
      g2 += d1;
    }
    if (std::fabs(g1) < eps && std::fabs(g2) < eps) break;
    const double det = h11 * h22 - h21 * h21;
    const double dA = -(h22 * g1 - h21 * g2) / det, dB = -(-h21 * g1 + h11 * g2) / det;
    const double gd = g1 * dA + g2 * dB;
    double step = 1.0;
    while (step >= min_step) {
      const double nA = A + step * dA, nB = B + step * dB;
      double nf = 0.0;
      for (size_t i = 0; i < n; ++i) {
        const double fApB = f[i] * nA + nB;
        nf += fApB >= 0 ? t[i] * fApB + std::log1p(std::exp(-fApB))
                        : (t[i] - 1) * fApB + std::log1p(std::exp(fApB));
      }
      if (nf < fval + 0.0001 * step * gd) {
        A = nA;
        B = nB;
        fval = nf;
        break;
      }
      step /= 2.0;
    }
    if (step < min_step) break;
  }
  *a = A;
  *b = B;
}

Classifier Classifier::train(const cv::Mat& x, const std::vector<int>& labels,
                             const std::vector<std::string>& classes, const SvmParams& params,
                             std::string* report) {
  const int n = x.rows, k = static_cast<int>(classes.size());
  if (n != static_cast<int>(labels.size()) || n == 0) {
    throw std::invalid_argument("histograms and labels differ in number or are empty");
  }
  if (k < 2) throw std::invalid_argument("need at least two classes");
  // Stratified folds.
  std::vector<int> fold(n);
  {
    std::mt19937 rng(params.seed);
    std::vector<std::vector<int>> by_class(k);
    for (int i = 0; i < n; ++i) by_class[labels[i]].push_back(i);
    for (auto& members : by_class) {
      std::shuffle(members.begin(), members.end(), rng);
      for (size_t j = 0; j < members.size(); ++j) fold[members[j]] = j % params.folds;
    }
  }
  auto y01 = [&](int c, const std::vector<int>& rows) {
    cv::Mat y(static_cast<int>(rows.size()), 1, CV_32S);
    for (size_t i = 0; i < rows.size(); ++i) y.at<int>(i) = labels[rows[i]] == c ? 1 : 0;
    return y;
  };
  auto subset = [&](const std::vector<int>& rows) {
    cv::Mat s(static_cast<int>(rows.size()), x.cols, CV_32F);
    for (size_t i = 0; i < rows.size(); ++i) x.row(rows[i]).copyTo(s.row(i));
    return s;
  };

  Classifier best;
  best.classes_ = classes;
  double best_acc = -1.0;
  std::vector<std::vector<double>> best_cv_dec;  // [class][sample]
  std::ostringstream log;
  for (double c : params.c_values) {
    for (double g : params.gamma_values) {
      std::vector<std::vector<double>> dec(k, std::vector<double>(n, 0.0));
      for (int f = 0; f < params.folds; ++f) {
        std::vector<int> tr, te;
        for (int i = 0; i < n; ++i) (fold[i] == f ? te : tr).push_back(i);
        if (te.empty() || tr.empty()) continue;
        cv::Mat xtr = subset(tr);
        for (int cl = 0; cl < k; ++cl) {
          cv::Mat ytr = y01(cl, tr);
          if (cv::countNonZero(ytr) == 0) continue;
          auto svm = makeSvm(c, g);
          svm->train(xtr, cv::ml::ROW_SAMPLE, ytr);
          const double sign = learnSign(*svm, xtr, ytr);
          for (int i : te) dec[cl][i] = decision(*svm, x.row(i), sign);
        }
      }
      int correct = 0;
      for (int i = 0; i < n; ++i) {
        int arg = 0;
        for (int cl = 1; cl < k; ++cl) {
          if (dec[cl][i] > dec[arg][i]) arg = cl;
        }
        correct += arg == labels[i];
      }
      const double acc = static_cast<double>(correct) / n;
      log << "C=" << c << " gamma=" << g << " cv_accuracy=" << acc << "\n";
      if (acc > best_acc) {
        best_acc = acc;
        best.c_ = c;
        best.gamma_ = g;
        best_cv_dec = dec;
      }
    }
  }
  best.cv_accuracy_ = best_acc;
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  for (int cl = 0; cl < k; ++cl) {
    cv::Mat y = y01(cl, all);
    auto svm = makeSvm(best.c_, best.gamma_);
    svm->train(x, cv::ml::ROW_SAMPLE, y);
    best.signs_.push_back(learnSign(*svm, x, y));
    // Platt on cross-validated decision values, not on training ones (those saturate).
    std::vector<int> yy(n);
    for (int i = 0; i < n; ++i) yy[i] = labels[i] == cl ? 1 : -1;
    double a, b;
    fitSigmoid(best_cv_dec[cl], yy, &a, &b);
    best.svms_.push_back(svm);
    best.platt_a_.push_back(a);
    best.platt_b_.push_back(b);
  }
  if (report) *report = log.str();
  return best;
}

std::vector<double> Classifier::probabilities(const cv::Mat& h) const {
  std::vector<double> p(svms_.size());
  double sum = 0.0;
  for (size_t c = 0; c < svms_.size(); ++c) {
    const double f = decision(*svms_[c], h, signs_[c]);
    p[c] = 1.0 / (1.0 + std::exp(platt_a_[c] * f + platt_b_[c]));
    sum += p[c];
  }
  for (double& v : p) v = sum > 0 ? v / sum : 1.0 / p.size();
  return p;
}

void Classifier::save(const std::string& path, const Provenance& provenance,
                      const std::string& vocabulary_checksum) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw ModelError("cannot write " + path);
  writeHeader(fs, "sos_near_classifier", provenance);
  fs << "vocabulary_checksum" << vocabulary_checksum;
  fs << "kernel" << "chi2" << "C" << c_ << "gamma" << gamma_ << "cv_accuracy" << cv_accuracy_;
  fs << "classes" << "[";
  for (const auto& c : classes_) fs << c;
  fs << "]";
  fs << "platt_a" << platt_a_ << "platt_b" << platt_b_ << "signs" << signs_;
  for (size_t c = 0; c < svms_.size(); ++c) {
    fs << ("svm_" + std::to_string(c)) << "{";
    svms_[c]->write(fs);
    fs << "}";
  }
}

Classifier Classifier::load(const std::string& path, Provenance* provenance,
                            std::string* vocabulary_checksum) {
  cv::FileStorage fs = openModel(path, "sos_near_classifier", provenance);
  Classifier c;
  if (vocabulary_checksum) fs["vocabulary_checksum"] >> *vocabulary_checksum;
  fs["C"] >> c.c_;
  fs["gamma"] >> c.gamma_;
  fs["cv_accuracy"] >> c.cv_accuracy_;
  cv::FileNode cls = fs["classes"];
  for (auto it = cls.begin(); it != cls.end(); ++it) c.classes_.push_back((std::string)*it);
  fs["platt_a"] >> c.platt_a_;
  fs["platt_b"] >> c.platt_b_;
  fs["signs"] >> c.signs_;
  for (size_t i = 0; i < c.classes_.size(); ++i) {
    cv::FileNode node = fs["svm_" + std::to_string(i)];
    if (node.empty()) throw ModelError(path + " lacks svm_" + std::to_string(i));
    auto svm = cv::ml::SVM::create();
    svm->read(node);
    if (!svm->isTrained()) throw ModelError(path + ": svm_" + std::to_string(i) + " is empty");
    c.svms_.push_back(svm);
  }
  if (c.classes_.size() < 2 || c.platt_a_.size() != c.classes_.size() ||
      c.platt_b_.size() != c.classes_.size() || c.signs_.size() != c.classes_.size()) {
    throw ModelError(path + " is inconsistent (classes vs sigmoids)");
  }
  return c;
}

}  // namespace near
}  // namespace sos
