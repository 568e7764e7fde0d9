#include "study/study_pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "classifier/ensemble.h"
#include "lib/error.h"

namespace emadiag::detail {
namespace {

/// The windows of one experiment's training or test set.
struct WindowSet {
  std::vector<const BranchWindows*> branch;
  std::vector<std::size_t> window;
  std::vector<int> label;
  std::vector<std::size_t> condition;  ///< index into the study's conditions
};

/// The label of window w of a branch, or -2 when it straddles the onset.
int window_label(const BranchWindows& b, std::size_t w, double onset_s) {
  const double end = b.paper[w].end_s;
  if (b.fault == "nominal" || end <= onset_s + 1e-9) return 0;
  if (end - 1.0 >= onset_s - 1e-9) return diagnosis_class_index(b.fault);
  return -2;
}

/// Training (train = true) or test membership of a window of condition d under a split.
bool in_set(const std::string& split, bool train, const StudyConfig& c, const ConditionData& d,
            double end_s) {
  const bool study_stand = d.stand == c.stand;
  if (split.starts_with("stand:")) return train ? study_stand : d.stand == split.substr(6);
  if (!study_stand) return false;  // the other splits are the study stand's
  if (split == "load") return (d.condition.level == LoadLevel::kLow) == train;
  const double q = c.duration_s / 4.0, start = end_s - 1.0;
  for (int k = 0; k < 4; ++k)
    if (start >= k * q - 1e-9 && end_s <= (k + 1) * q + 1e-9) return (k % 2 == 0) == train;
  return false;  // straddles a block boundary
}

bool branch_in_experiment(const BranchWindows& b, const std::string& sweep_fault, double level) {
  if (sweep_fault.empty()) return b.sweep_fault.empty();
  if (b.sweep_fault.empty()) return b.fault != sweep_fault;
  return b.sweep_fault == sweep_fault && b.sweep_level == level;
}

WindowSet select(const std::vector<ConditionData>& data, const StudyConfig& c,
                 const std::string& split, bool train, const std::string& sweep_fault,
                 double level) {
  WindowSet s;
  for (std::size_t k = 0; k < data.size(); ++k)
    for (const BranchWindows& b : data[k].branches) {
      if (!branch_in_experiment(b, sweep_fault, level)) continue;
      for (std::size_t w = 0; w < b.paper.size(); ++w) {
        const int label = window_label(b, w, c.onset_s);
        if (label < 0 || !in_set(split, train, c, data[k], b.paper[w].end_s)) continue;
        s.branch.push_back(&b), s.window.push_back(w), s.label.push_back(label);
        s.condition.push_back(k);
      }
    }
  return s;
}

/// TD's and DI's references per branch: from the training set's nominal windows, or from the
/// branch's own calibration windows (range and the max |slope| there).
class FeatureReferences {
 public:
  FeatureReferences(const StudyConfig& c, const WindowSet& train) : config_(c) {
    std::vector<PaperWindowStatistics> nominal;
    for (std::size_t j = 0; j < train.branch.size(); ++j)
      if (train.label[j] == 0) nominal.push_back(train.branch[j]->paper[train.window[j]]);
    global_ = PaperFeatureReference::fit(nominal);
  }
  const PaperFeatureReference& operator()(const BranchWindows* b) {
    if (config_.nominal_reference == "training") return global_;
    auto it = per_branch_.find(b);
    if (it != per_branch_.end()) return it->second;
    std::vector<PaperWindowStatistics> calibration;
    for (const auto& w : b->paper)
      if (w.end_s <= config_.calibration_s() + 1e-9) calibration.push_back(w);
    const PaperFeatureReference r = PaperFeatureReference::fit(calibration, 1.0);
    return per_branch_.emplace(b, r).first->second;
  }

 private:
  const StudyConfig& config_;
  PaperFeatureReference global_;
  std::map<const BranchWindows*, PaperFeatureReference> per_branch_;
};

/// The paper features a pipeline uses (kPaperFeatureNames indices): all but the left out.
std::vector<std::size_t> kept_paper_features(const StudyConfig& c) {
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < kPaperFeatureCount; ++i)
    if (std::find(c.leave_out.begin(), c.leave_out.end(), kPaperFeatureNames[i]) ==
        c.leave_out.end())
      kept.push_back(i);
  return kept;
}

/// Inputs x windows: the kept paper features, then (hybrid) every hybrid feature.
Eigen::MatrixXd inputs(const WindowSet& s, FeatureReferences& ref, bool hybrid,
                       const std::vector<std::size_t>& kept) {
  const std::size_t extra = hybrid && !s.branch.empty() ? s.branch[0]->hybrid[0].size() : 0;
  Eigen::MatrixXd X(static_cast<Eigen::Index>(kept.size() + extra),
                    static_cast<Eigen::Index>(s.branch.size()));
  for (std::size_t j = 0; j < s.branch.size(); ++j) {
    const auto f = paper_features(s.branch[j]->paper[s.window[j]], ref(s.branch[j]));
    const auto col = static_cast<Eigen::Index>(j);
    for (std::size_t i = 0; i < kept.size(); ++i) X(static_cast<Eigen::Index>(i), col) = f[kept[i]];
    for (std::size_t i = 0; i < extra; ++i)
      X(static_cast<Eigen::Index>(kept.size() + i), col) = s.branch[j]->hybrid[s.window[j]][i];
  }
  return X;
}

/// Per decision maker (a network or a committee; decided[n][j] the class of test window j): mean
/// detection delay over the test fault runs and the fraction of runs never named. The delay runs
/// from the start of the run's first fault window in the test set (the onset itself under the load
/// split; the next test block under time_blocks) to the end of the first window named right: when
/// the decision is available.
struct DetectionFigures {
  std::vector<double> delay_s, undetected;
};
DetectionFigures detection(const WindowSet& test, const std::vector<std::vector<int>>& decided) {
  std::map<const BranchWindows*, double> from;
  for (std::size_t j = 0; j < test.branch.size(); ++j)
    if (test.label[j] != 0) {
      const double start = test.branch[j]->paper[test.window[j]].end_s - 1.0;
      auto [it, fresh] = from.emplace(test.branch[j], start);
      if (!fresh) it->second = std::min(it->second, start);
    }
  DetectionFigures r;
  for (const auto& d : decided) {
    std::map<const BranchWindows*, double> first;
    for (const auto& [b, t] : from) first[b] = INFINITY;
    for (std::size_t j = 0; j < test.branch.size(); ++j)
      if (test.label[j] != 0 && d[j] == test.label[j]) {
        double& t = first[test.branch[j]];
        t = std::min(t, test.branch[j]->paper[test.window[j]].end_s - from[test.branch[j]]);
      }
    double sum = 0, named = 0;
    for (const auto& [b, t] : first)
      if (std::isfinite(t)) sum += t, named += 1;
    r.delay_s.push_back(named > 0 ? sum / named : NAN);
    r.undetected.push_back(first.empty() ? 0.0 : 1.0 - named / static_cast<double>(first.size()));
  }
  return r;
}

ConfusionMatrix confusion_of(const WindowSet& test, const std::vector<int>& decided) {
  ConfusionMatrix m;
  for (std::size_t j = 0; j < decided.size(); ++j) m.add(test.label[j], decided[j]);
  return m;
}

/// The ensemble's committee on the test windows (its decisions, and its result with committees
/// resampled over the networks; member draws from Rng::derive(seed, "committee")). Y: the
/// networks' outputs on the test windows.
struct CommitteeDecisions {
  CommitteeResult result;
  std::vector<int> decided;
};
CommitteeDecisions committee_of(const WindowSet& test, const std::vector<Eigen::MatrixXd>& Y,
                                double threshold, std::uint64_t seed) {
  const auto members = static_cast<int>(Y.size());
  CommitteeDecisions c;
  c.decided = decide_committee(Y, Eigen::VectorXd::Ones(members), threshold);
  c.result.confusion = confusion_of(test, c.decided);
  const DetectionFigures d = detection(test, {c.decided});
  c.result.delay_s = d.delay_s[0], c.result.undetected = d.undetected[0];
  Rng rng = Rng::derive(seed, "committee");
  Eigen::MatrixXd W(members, kCommitteeResamples);
  for (int b = 0; b < kCommitteeResamples; ++b) W.col(b) = bootstrap_member_weights(members, rng);
  for (const std::vector<int>& resampled : decide_committees(Y, W, threshold))
    c.result.resampled.push_back(confusion_of(test, resampled));
  return c;
}

/// Per test condition: its confusion matrices per network and where its inputs leave the training
/// range (X_train, X_test: inputs x windows).
std::vector<ConditionBreakdown> condition_breakdown(const std::vector<ConditionData>& data,
                                                    const WindowSet& test,
                                                    const std::vector<std::vector<int>>& decided,
                                                    const std::vector<int>& committee,
                                                    const Eigen::MatrixXd& X_train,
                                                    const Eigen::MatrixXd& X_test,
                                                    const std::vector<std::string>& names) {
  const Eigen::VectorXd lo = X_train.rowwise().minCoeff(), hi = X_train.rowwise().maxCoeff();
  std::vector<ConditionBreakdown> all(data.size());  // one per condition; kept if it has windows
  for (std::size_t k = 0; k < data.size(); ++k) {
    all[k].condition = data[k].name();
    all[k].per_network.resize(decided.size());
  }
  for (std::size_t j = 0; j < test.branch.size(); ++j) {
    ConditionBreakdown& b = all[test.condition[j]];
    for (std::size_t n = 0; n < decided.size(); ++n)
      b.per_network[n].add(test.label[j], decided[n][j]);
    b.committee.add(test.label[j], committee[j]);
    const auto col = static_cast<Eigen::Index>(j);
    bool outside = false;
    for (Eigen::Index i = 0; i < X_test.rows(); ++i)
      if (X_test(i, col) < lo(i) || X_test(i, col) > hi(i)) {
        b.inputs_outside[names[static_cast<std::size_t>(i)]] += 1;
        outside = true;
      }
    b.windows += 1;
    b.outside_training_range += outside;
  }
  std::vector<ConditionBreakdown> out;
  for (ConditionBreakdown& b : all) {
    if (b.windows == 0) continue;
    const double n = static_cast<double>(b.windows);
    b.outside_training_range /= n;
    for (auto& [name, share] : b.inputs_outside) share /= n;
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace

PipelineResult run_pipeline(const std::vector<ConditionData>& data, const StudyConfig& c,
                            const std::string& split, const std::string& sweep_fault, double level,
                            bool hybrid, int networks) {
  const auto t0 = std::chrono::steady_clock::now();
  const WindowSet train = select(data, c, split, true, sweep_fault, level);
  const WindowSet test = select(data, c, split, false, sweep_fault, level);
  if (train.branch.empty() || test.branch.empty())
    throw InputError(fmt::format("split '{}' leaves {} training and {} test windows", split,
                                 train.branch.size(), test.branch.size()));
  FeatureReferences ref(c, train);
  PipelineResult r;
  r.pipeline = hybrid ? "hybrid" : "data_driven";
  const std::vector<std::size_t> kept = kept_paper_features(c);
  for (std::size_t i : kept) r.features.push_back(kPaperFeatureNames[i]);
  if (hybrid)
    for (const std::string& f : data.front().hybrid_names) r.features.push_back(f);
  EnsembleOptions o;
  o.networks = networks;
  o.seed = Rng::derive(c.seed, "ensemble:" + split + ":" + sweep_fault).next();  // both pipelines
  o.rprop.epochs = c.epochs;
  o.threads = c.threads;
  o.threshold = c.threshold;
  o.scaling =
      c.input_scaling == "mapminmax" ? InputScaling::kMapMinMax : InputScaling::kStandardize;
  o.validation_fraction = c.validation_fraction;
  o.max_validation_failures = c.max_validation_failures;
  const Eigen::MatrixXd X_train = inputs(train, ref, hybrid, kept),
                        X_test = inputs(test, ref, hybrid, kept);
  const Ensemble e = train_ensemble(X_train, train.label, o);
  const std::vector<Eigen::MatrixXd> Y = e.member_outputs(X_test);
  const auto decided = decide_each(Y, e.threshold);
  for (const auto& d : decided) r.per_network.push_back(confusion_of(test, d));
  DetectionFigures d = detection(test, decided);
  r.delay_s = std::move(d.delay_s), r.undetected = std::move(d.undetected);
  CommitteeDecisions committee = committee_of(test, Y, e.threshold, o.seed);
  r.committee = std::move(committee.result);
  if (sweep_fault.empty())  // the report breaks down the splits, not the sweep points
    r.per_condition =
        condition_breakdown(data, test, decided, committee.decided, X_train, X_test, r.features);
  r.train_windows = train.branch.size();
  r.test_windows = test.branch.size();
  r.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

nlohmann::json pipeline_to_json(const PipelineResult& r) {
  nlohmann::json j;
  j["pipeline"] = r.pipeline;
  j["features"] = r.features;
  j["delay_s"] = r.delay_s;
  j["undetected"] = r.undetected;
  j["train_windows"] = r.train_windows;
  j["test_windows"] = r.test_windows;
  j["train_seconds"] = r.train_seconds;
  for (const ConfusionMatrix& m : r.per_network) j["confusion"].push_back(m.count);
  j["committee"] = {{"confusion", r.committee.confusion.count},
                    {"delay_s", r.committee.delay_s},
                    {"undetected", r.committee.undetected}};
  for (const ConfusionMatrix& m : r.committee.resampled)
    j["committee"]["resampled"].push_back(m.count);
  j["per_condition"] = nlohmann::json::array();
  for (const ConditionBreakdown& b : r.per_condition) {
    nlohmann::json c = {{"condition", b.condition},
                        {"windows", b.windows},
                        {"outside_training_range", b.outside_training_range},
                        {"inputs_outside", b.inputs_outside},
                        {"committee", b.committee.count}};
    for (const ConfusionMatrix& m : b.per_network) c["confusion"].push_back(m.count);
    j["per_condition"].push_back(c);
  }
  return j;
}

PipelineResult pipeline_from_json(const nlohmann::json& j) {
  PipelineResult r;
  r.pipeline = j.at("pipeline");
  r.features = j.at("features").get<std::vector<std::string>>();
  for (const auto& v : j.at("delay_s")) r.delay_s.push_back(v.is_null() ? NAN : v.get<double>());
  r.undetected = j.at("undetected").get<std::vector<double>>();
  r.train_windows = j.at("train_windows");
  r.test_windows = j.at("test_windows");
  r.train_seconds = j.at("train_seconds");
  const auto matrix = [](const nlohmann::json& m) {
    ConfusionMatrix c;
    c.count = m.get<decltype(c.count)>();
    return c;
  };
  const auto matrices = [&](const nlohmann::json& list) {
    std::vector<ConfusionMatrix> out;
    for (const auto& m : list) out.push_back(matrix(m));
    return out;
  };
  r.per_network = matrices(j.at("confusion"));
  const nlohmann::json& committee = j.at("committee");
  r.committee.confusion = matrix(committee.at("confusion"));
  r.committee.delay_s =
      committee.at("delay_s").is_null() ? NAN : committee.at("delay_s").get<double>();
  r.committee.undetected = committee.at("undetected");
  r.committee.resampled = matrices(committee.at("resampled"));
  for (const auto& c : j.at("per_condition")) {
    ConditionBreakdown b;
    b.condition = c.at("condition");
    b.windows = c.at("windows");
    b.outside_training_range = c.at("outside_training_range");
    b.inputs_outside = c.at("inputs_outside").get<std::map<std::string, double>>();
    b.per_network = matrices(c.at("confusion"));
    b.committee = matrix(c.at("committee"));
    r.per_condition.push_back(std::move(b));
  }
  return r;
}

}  // namespace emadiag::detail
