#include "study/study.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "classifier/ensemble.h"
#include "lib/error.h"
#include "lib/io/atomic_file.h"
#include "lib/io/output_directory.h"
#include "lib/model/model_toml.h"
#include "lib/random.h"

namespace emadiag {
namespace {

/// Bumped whenever the features, labels or metrics change meaning: cached results are recomputed.
constexpr const char* kResultsVersion = "results-v5";  // v5: the committee

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string hash_text(const std::string& text) {
  return fmt::format("{:016x}", Rng::fnv1a(text));
}

double peak_memory_mb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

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

/// Training (train = true) or test membership of a window under a split.
bool in_set(const std::string& split, bool train, const TestCondition& cond, double end_s,
            double duration_s) {
  if (split == "load") return (cond.level == LoadLevel::kLow) == train;
  const double q = duration_s / 4.0, start = end_s - 1.0;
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
        if (label < 0 || !in_set(split, train, data[k].condition, b.paper[w].end_s, c.duration_s))
          continue;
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
    all[k].condition = data[k].condition.name();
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

PipelineResult run_pipeline(const std::vector<ConditionData>& data, const StudyConfig& c,
                            const std::string& split, const std::string& sweep_fault, double level,
                            bool hybrid, int networks) {
  const auto t0 = Clock::now();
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
  r.train_seconds = since(t0);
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

/// Generates (or reads) every condition's windows, `threads` conditions at a time.
std::vector<ConditionData> study_data(const StudyConfig& c, const EmaModel& model,
                                      const std::string& cache_dir, const std::string& key,
                                      const StudyProgress& progress, int& cached) {
  std::vector<ConditionData> data(c.conditions.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0}, from_cache{0};
  std::mutex log;
  std::exception_ptr error;
  auto work = [&] {
    try {
      for (std::size_t k; (k = next++) < data.size();) {
        const std::string path = cache_dir + "/" + c.conditions[k].name() + ".windows.csv";
        std::optional<ConditionData> d;
        std::string damaged;  // a cache that cannot be read is generated again, and said so
        try {
          d = read_condition_cache(path, key, condition_branch_names(c, c.conditions[k]));
        } catch (const InputError& e) {
          damaged = fmt::format(" ({}: generated again)", e.what());
        }
        const bool hit = d.has_value();
        if (!hit) {
          d = generate_condition(c, c.conditions[k], model);
          write_condition_cache(path, key, *d);
        }
        data[k] = std::move(*d);
        from_cache += hit;
        std::lock_guard<std::mutex> lock(log);
        if (progress)
          progress(fmt::format("[data {}/{}] {}: {} runs x windows {}{}", ++done, data.size(),
                               c.conditions[k].name(), data[k].branches.size(),
                               hit ? "(cached)" : fmt::format("in {:.1f} s", data[k].seconds),
                               damaged));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(log);
      if (!error) error = std::current_exception();
      next = data.size();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(c.threads, static_cast<int>(data.size())); ++t)
    pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  cached = from_cache;
  return data;
}

/// The identified model, cached as TOML beside its summary. The key names the identification's
/// formulation too: a cache from before its defaults changed (v2: input-noise compensation and
/// outlying rows left out; v3: the step test and the sandwich standard errors) must not be taken
/// for this one's. A cached model that cannot be read is identified again; `damaged` says why.
constexpr const char* kIdentificationVersion = "identification-v3";
EmaModel study_model(const StudyConfig& c, const std::string& cache_dir, std::string& summary,
                     std::string& damaged) {
  const std::string key = hash_text(fmt::format("{} {}", kIdentificationVersion, c.data_key()));
  const std::string toml = cache_dir + "/identified-" + key + ".toml";
  const std::string text = cache_dir + "/identified-" + key + ".txt";
  if (std::filesystem::exists(toml) && std::filesystem::exists(text)) {
    std::ifstream in(text);
    std::getline(in, summary);
    try {
      return load_model(toml);
    } catch (const InputError& e) {  // a damaged cache: identified again, and said so
      summary.clear();
      damaged = fmt::format("{}: identified again", e.what());
    }
  }
  EmaModel m = identify_study_model(c, &summary);
  write_file_atomically(text, summary + "\n");
  save_model(m, toml);
  return m;
}

}  // namespace

namespace {
ConfusionMatrix summed(const std::vector<ConfusionMatrix>& per_network) {
  ConfusionMatrix t;
  for (const ConfusionMatrix& m : per_network) t += m;
  return t;
}
}  // namespace

ConfusionMatrix PipelineResult::total() const {
  return summed(per_network);
}
ConfusionMatrix ConditionBreakdown::total() const {
  return summed(per_network);
}

namespace {
std::map<std::string, std::vector<double>> per_network_metrics(
    const std::vector<ConfusionMatrix>& per_network, const std::string& swept) {
  std::map<std::string, std::vector<double>> v;
  for (const ConfusionMatrix& m : per_network) {
    const DiagnosisMetrics d = diagnosis_metrics(m);
    v["fp"].push_back(d.fp), v["fn"].push_back(d.fn), v["mc"].push_back(d.mc);
    v["ni"].push_back(d.ni), v["accuracy"].push_back(d.accuracy);
    v["isolation_component"].push_back(d.isolation_component);
    v["isolation_sensor"].push_back(d.isolation_sensor);
    if (!swept.empty()) {
      const DiagnosisMetrics s = sensor_fault_metrics(m, diagnosis_class_index(swept));
      v["fp_i"].push_back(s.fp), v["fn_i"].push_back(s.fn), v["mc_i"].push_back(s.mc);
      v["ni_i"].push_back(s.ni);
    }
  }
  return v;
}

std::map<std::string, Spread> spreads(const std::map<std::string, std::vector<double>>& v) {
  std::map<std::string, Spread> out;
  for (const auto& [k, values] : v) out[k] = spread(values);
  return out;
}
}  // namespace

std::map<std::string, Spread> network_spreads(const std::vector<ConfusionMatrix>& per_network,
                                              const std::string& swept_fault) {
  return spreads(per_network_metrics(per_network, swept_fault));
}

std::map<std::string, Spread> PipelineResult::metrics(const std::string& swept) const {
  auto v = per_network_metrics(per_network, swept);
  for (double d : delay_s)
    if (std::isfinite(d)) v["delay_s"].push_back(d);
  v["undetected"] = undetected;
  return spreads(v);
}

std::map<std::string, BootstrapFigure> PipelineResult::committee_metrics(
    const std::string& swept) const {
  const auto whole = per_network_metrics({committee.confusion}, swept);
  const auto resampled = per_network_metrics(committee.resampled, swept);
  std::map<std::string, BootstrapFigure> out;
  for (const auto& [k, v] : whole) {
    const auto it = resampled.find(k);
    out[k] = bootstrap_figure(v[0], it == resampled.end() ? std::vector<double>{} : it->second);
  }
  out["delay_s"] = bootstrap_figure(committee.delay_s, {});
  out["undetected"] = bootstrap_figure(committee.undetected, {});
  return out;
}

std::string ExperimentResult::id() const {
  return sweep_fault.empty() ? split : fmt::format("{}@{}={}", split, sweep_fault, level);
}

namespace {

// The experiments of a study: each split, then each sweep point (on the papers' split when the
// study has it).
std::vector<ExperimentResult> experiment_plan(const StudyConfig& c) {
  std::vector<ExperimentResult> plan;
  for (const std::string& s : c.splits) plan.push_back({s, "", 0, {}, {}});
  const std::string sweep_split =
      std::find(c.splits.begin(), c.splits.end(), "load") != c.splits.end() ? "load"
                                                                            : c.splits.front();
  for (const auto& [fault, levels] : c.sweeps)
    for (double v : levels) plan.push_back({sweep_split, fault, v, {}, {}});
  return plan;
}

// Both pipelines' results of experiment e from its cache file; false when there is none, or it is
// damaged or from an older version (then e is computed again).
bool read_cached_experiment(const std::string& path, ExperimentResult& e) {
  std::ifstream in(path);
  if (!in) return false;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    e.data_driven = pipeline_from_json(j.at("data_driven"));
    e.hybrid = pipeline_from_json(j.at("hybrid"));
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// The progress line of experiment k of n: both pipelines' mean FP, FN, MC, NI over the networks,
// then the two committees' FP.
std::string experiment_line(const ExperimentResult& e, std::size_t k, std::size_t n, bool cached) {
  auto dd = e.data_driven.metrics(), hy = e.hybrid.metrics();
  auto cd = e.data_driven.committee_metrics(), ch = e.hybrid.committee_metrics();
  return fmt::format(
      "[train {}/{}] {:<28} data-driven FP {:.3f} FN {:.3f} MC {:.3f} NI "
      "{:.3f} | hybrid FP {:.3f} FN {:.3f} MC {:.3f} NI {:.3f} | committees FP {:.3f} / {:.3f}{}",
      k + 1, n, e.id(), dd["fp"].mean, dd["fn"].mean, dd["mc"].mean, dd["ni"].mean, hy["fp"].mean,
      hy["fn"].mean, hy["mc"].mean, hy["ni"].mean, cd["fp"].value, ch["fp"].value,
      cached ? " (cached)"
             : fmt::format(" ({:.1f} s)", e.data_driven.train_seconds + e.hybrid.train_seconds));
}

}  // namespace

StudyResult run_study(const StudyConfig& c, const std::string& out_dir,
                      const StudyProgress& progress) {
  c.validate();
  const auto t0 = Clock::now();
  const std::string cache = out_dir + "/cache";
  create_output_directory("the study's cache", cache + "/results");
  StudyResult result;
  result.config = c;

  auto t = Clock::now();
  std::string damaged;
  const EmaModel model = study_model(c, cache, result.identification, damaged);
  result.seconds["identification"] = since(t);
  if (progress && !damaged.empty()) progress("[model] " + damaged);
  if (progress) progress("[model] " + result.identification);

  t = Clock::now();
  const std::string key = c.data_key() + " model=" + hash_text(model_to_toml(model));
  const std::vector<ConditionData> data =
      study_data(c, model, cache, key, progress, result.conditions_cached);
  result.seconds["data"] = since(t);

  t = Clock::now();
  const std::string results_key = hash_text(fmt::format(
      "{} {} networks={} sweep_networks={} epochs={} threshold={} nominal={} leave_out={}{}",
      kResultsVersion, key, c.networks, c.sweep_networks, c.epochs, c.threshold,
      c.nominal_reference, fmt::join(c.leave_out, ","),
      c.validation_fraction > 0  // absent when off: the caches of before it stay valid
          ? fmt::format(" validation={}:{}", c.validation_fraction, c.max_validation_failures)
          : std::string()));
  std::vector<ExperimentResult> plan = experiment_plan(c);
  for (std::size_t k = 0; k < plan.size(); ++k) {
    ExperimentResult& e = plan[k];
    const std::string path = cache + "/results/" + hash_text(results_key + e.id()) + ".json";
    const bool hit = read_cached_experiment(path, e);
    if (!hit) {
      const int n = e.sweep_fault.empty() ? c.networks : c.sweep_networks;
      e.data_driven = run_pipeline(data, c, e.split, e.sweep_fault, e.level, false, n);
      e.hybrid = run_pipeline(data, c, e.split, e.sweep_fault, e.level, true, n);
      write_file_atomically(path, nlohmann::json{{"id", e.id()},
                                                 {"data_driven", pipeline_to_json(e.data_driven)},
                                                 {"hybrid", pipeline_to_json(e.hybrid)}}
                                      .dump());
    }
    result.experiments_cached += hit;
    if (progress) progress(experiment_line(e, k, plan.size(), hit));
    (e.sweep_fault.empty() ? result.splits : result.sweeps).push_back(std::move(e));
  }
  result.seconds["training"] = since(t);
  result.seconds["total"] = since(t0);
  result.peak_memory_mb = peak_memory_mb();
  return result;
}

}  // namespace emadiag
