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
#include "study/study_pipeline.h"

namespace emadiag {
namespace {

using detail::pipeline_from_json;
using detail::pipeline_to_json;
using detail::run_pipeline;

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

/// Generates (or reads) every condition's windows on every stand (the study's first),
/// `threads` conditions at a time.
std::vector<ConditionData> study_data(const StudyConfig& c, const EmaModel& model,
                                      const std::string& cache_dir, const std::string& key,
                                      const StudyProgress& progress, int& cached) {
  struct Job {
    std::string stand;
    TestCondition condition;
  };
  std::vector<Job> jobs;
  for (const std::string& stand : c.stands())
    for (const TestCondition& cond : c.conditions) jobs.push_back({stand, cond});
  std::vector<ConditionData> data(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0}, from_cache{0};
  std::mutex log;
  std::exception_ptr error;
  auto work = [&] {
    try {
      for (std::size_t k; (k = next++) < data.size();) {
        const Job& job = jobs[k];
        const std::string path = condition_cache_path(cache_dir, job.stand, job.condition);
        // the stand in the key when not the default, as in StudyConfig::data_key
        const std::string file_key = job.stand == c.stand ? key : key + " stand=" + job.stand;
        std::optional<ConditionData> d;
        std::string damaged;  // a cache that cannot be read is generated again, and said so
        try {
          d = read_condition_cache(path, file_key, condition_branch_names(c, job.condition));
        } catch (const InputError& e) {
          damaged = fmt::format(" ({}: generated again)", e.what());
        }
        const bool hit = d.has_value();
        if (!hit) {
          d = generate_condition(c, job.stand, job.condition, model);
          write_condition_cache(path, file_key, *d);
        }
        data[k] = std::move(*d);
        from_cache += hit;
        std::lock_guard<std::mutex> lock(log);
        if (progress)
          progress(fmt::format("[data {}/{}] {}: {} runs x windows {}{}", ++done, data.size(),
                               data[k].name(), data[k].branches.size(),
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
EmaModel study_model(const StudyConfig& c, const std::string& kind, const std::string& cache_dir,
                     std::string& summary, std::string& damaged) {
  // the identified kind's key and name as before the other kinds were, so its caches stay valid
  const std::string key = hash_text(fmt::format("{} {}{}", kIdentificationVersion, c.data_key(),
                                                kind == "identified" ? "" : " kind=" + kind));
  const std::string stem = cache_dir + "/" + kind + "-" + key;
  const std::string toml = stem + ".toml", text = stem + ".txt";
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
  EmaModel m = study_model_of_kind(c, kind, &summary);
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

std::string ExperimentResult::test_stand(const StudyConfig& c) const {
  return split.starts_with("stand:") ? split.substr(6) : c.stand;
}

std::string ExperimentResult::id() const {
  return sweep_fault.empty() ? split : fmt::format("{}@{}={}", split, sweep_fault, level);
}

namespace {

// The experiments of a study: each split, then each sweep point (on the papers' split when the
// study has it).
std::vector<ExperimentResult> experiment_plan(const StudyConfig& c) {
  std::vector<ExperimentResult> plan;
  for (const std::string& s : c.splits)
    if (s == "stand")  // one experiment per test stand
      for (const std::string& t : c.test_stands) plan.push_back({"stand:" + t, "", 0, {}, {}});
    else
      plan.push_back({s, "", 0, {}, {}});
  const std::string sweep_split =
      std::find(c.splits.begin(), c.splits.end(), "load") != c.splits.end() ? "load"
                                                                            : plan.front().split;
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

namespace {

// The cache key of the experiments' results on data whose key is `key`.
std::string results_key(const StudyConfig& c, const std::string& key) {
  return hash_text(fmt::format(
      "{} {} networks={} sweep_networks={} epochs={} threshold={} nominal={} leave_out={}{}{}{}",
      kResultsVersion, key, c.networks, c.sweep_networks, c.epochs, c.threshold,
      c.nominal_reference, fmt::join(c.leave_out, ","),
      c.validation_fraction > 0  // absent when off: the caches of before it stay valid
          ? fmt::format(" validation={}:{}", c.validation_fraction, c.max_validation_failures)
          : std::string(),
      c.test_stands.empty() ? std::string()  // likewise
                            : fmt::format(" test_stands={}", fmt::join(c.test_stands, ",")),
      c.input_scaling == "standardize" ? std::string() : " scaling=" + c.input_scaling));
}

// Runs (or reads) the experiments of `plan` on `data`; `data_driven` (when not null) holds the
// data-driven pipeline's results of the same experiments, which do not depend on the model.
void run_experiments(const StudyConfig& c, const std::vector<ConditionData>& data,
                     const std::string& results_dir, const std::string& key,
                     std::vector<ExperimentResult>& plan,
                     const std::vector<ExperimentResult>* data_driven, const std::string& tag,
                     const StudyProgress& progress, int& cached) {
  for (std::size_t k = 0; k < plan.size(); ++k) {
    ExperimentResult& e = plan[k];
    const std::string path = results_dir + "/" + hash_text(key + e.id()) + ".json";
    const bool hit = read_cached_experiment(path, e);
    if (!hit) {
      const int n = e.sweep_fault.empty() ? c.networks : c.sweep_networks;
      e.data_driven = data_driven
                          ? (*data_driven)[k].data_driven
                          : run_pipeline(data, c, e.split, e.sweep_fault, e.level, false, n);
      e.hybrid = run_pipeline(data, c, e.split, e.sweep_fault, e.level, true, n);
      write_file_atomically(path, nlohmann::json{{"id", e.id()},
                                                 {"data_driven", pipeline_to_json(e.data_driven)},
                                                 {"hybrid", pipeline_to_json(e.hybrid)}}
                                      .dump());
    }
    cached += hit;
    if (progress) progress(experiment_line(e, k, plan.size(), hit) + tag);
  }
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
  for (const char* part : {"identification", "data", "training"}) result.seconds[part] = 0;
  for (std::size_t m = 0; m < c.models.size(); ++m) {
    // the study's own model in cache/ as it always was; each other kind in a folder of its own
    const std::string& kind = c.models[m];
    const std::string dir = m == 0 ? cache : cache + "/model_" + kind;
    if (m > 0) create_output_directory("the study's cache", dir + "/results");
    const std::string tag = m == 0 ? "" : " [model " + kind + "]";
    ModelQuality q;
    q.model = kind;
    auto t = Clock::now();
    std::string damaged;
    const EmaModel model = study_model(c, kind, cache, q.identification, damaged);
    for (const std::string& stand : c.stands())
      q.fit_percent[stand] = study_model_fit_percent(c, model, stand);
    result.seconds["identification"] += since(t);
    if (progress && !damaged.empty()) progress("[model] " + damaged);
    if (progress)
      progress(fmt::format("[model {}] {} (speed fit over {} s: {:.2f} %)", kind, q.identification,
                           kModelFitHorizonS, q.fit_percent[c.stand]));

    t = Clock::now();
    const std::string key = c.data_key() + " model=" + hash_text(model_to_toml(model));
    int cached = 0;
    const std::vector<ConditionData> data = study_data(c, model, dir, key, progress, cached);
    result.conditions_cached += cached;
    result.seconds["data"] += since(t);

    t = Clock::now();
    std::vector<ExperimentResult> plan = experiment_plan(c);
    const auto splits = static_cast<std::size_t>(std::count_if(
        plan.begin(), plan.end(), [](const ExperimentResult& e) { return e.sweep_fault.empty(); }));
    if (m > 0) plan.resize(splits);  // the other models: the splits, not the sweeps
    run_experiments(c, data, dir + "/results", results_key(c, key), plan,
                    m == 0 ? nullptr : &result.splits, tag, progress, result.experiments_cached);
    result.seconds["training"] += since(t);
    if (m == 0) {
      result.identification = q.identification;
      for (ExperimentResult& e : plan)
        (e.sweep_fault.empty() ? result.splits : result.sweeps).push_back(e);
    }
    plan.resize(splits);
    q.splits = std::move(plan);
    result.models.push_back(std::move(q));
  }
  result.seconds["total"] = since(t0);
  result.peak_memory_mb = peak_memory_mb();
  return result;
}

}  // namespace emadiag
