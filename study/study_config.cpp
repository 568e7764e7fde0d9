#include "study/study_config.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <toml++/toml.h>
#include <algorithm>

#include "classifier/paper_features.h"
#include "datasets/foreign_stand_run.h"
#include "datasets/scenarios.h"
#include "lib/error.h"
#include "lib/io/toml_file.h"
#include "lib/model/effects_catalog.h"

namespace emadiag {
namespace {

std::vector<TestCondition> all_conditions() {
  std::vector<TestCondition> out;
  for (const Scenario& s : scenario_catalog())
    if (s.fault == "nominal") out.push_back(s.condition);
  return out;
}

/// Reads a TOML table against the keys it may hold: every key is consumed by a reader or named in
/// the error.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string path, std::string prefix)
      : table_(table), path_(std::move(path)), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(fmt::format("{}: '{}{}': {}", path_, prefix_, key, what));
  }
  const toml::node* get(const std::string& key) {
    if (std::find(asked_.begin(), asked_.end(), key) == asked_.end()) asked_.push_back(key);
    return table_.get(key);
  }
  double number(const std::string& key, double value) {
    const toml::node* n = get(key);
    if (!n) return value;
    if (const auto v = n->value<double>()) return *v;
    fail(key, "expected a number");
  }
  long integer(const std::string& key, long value) {
    const toml::node* n = get(key);
    if (!n) return value;
    if (const auto v = n->as_integer()) return static_cast<long>(v->get());
    fail(key, "expected an integer");
  }
  std::vector<std::string> strings(const std::string& key, std::vector<std::string> value) {
    return array_of(key, std::move(value), "strings");
  }
  std::vector<double> numbers(const std::string& key, std::vector<double> value) {
    return array_of(key, std::move(value), "numbers");
  }
  const toml::table* table(const std::string& key) {
    const toml::node* n = get(key);
    if (n && !n->is_table()) fail(key, "expected a table");
    return n ? n->as_table() : nullptr;
  }
  /// Every key not asked for is unknown; the message lists the ones asked for, in that order.
  void finish() const {
    for (const auto& [k, v] : table_) {
      const std::string key(k.str());
      if (std::find(asked_.begin(), asked_.end(), key) == asked_.end())
        fail(key, fmt::format("unknown key (expected one of: {})", fmt::join(asked_, ", ")));
    }
  }

 private:
  template <class T>
  std::vector<T> array_of(const std::string& key, std::vector<T> value, const char* what) {
    const toml::node* n = get(key);
    if (!n) return value;
    const toml::array* a = n->as_array();
    if (!a) fail(key, fmt::format("expected an array of {}", what));
    value.clear();
    for (const auto& e : *a) {
      const auto v = e.value<T>();
      if (!v) fail(key, fmt::format("expected an array of {}", what));
      value.push_back(*v);
    }
    return value;
  }
  const toml::table& table_;
  std::string path_, prefix_;
  std::vector<std::string> asked_;  // in the order asked
};

}  // namespace

StudyConfig StudyConfig::defaults() {
  StudyConfig c;
  c.conditions = all_conditions();
  c.sweeps = {{"tc_bias", {0.0, 0.2, 0.5, 1.0, 2.0, 5.0}},
              {"tc_drift", {0.005, 0.01, 0.02, 0.05, 0.1, 0.25}},
              {"accel_z_scaling", {0.1, 0.5, 0.9, 1.1, 1.5, 2.0, 5.0}}};
  return c;
}

StudyConfig StudyConfig::quick() {
  StudyConfig c = defaults();
  c.conditions.clear();
  for (const char* name :
       {"sine-constant-low", "triangle-spring-low", "sine-constant-high", "triangle-spring-high"})
    c.conditions.push_back(parse_scenario(std::string(name) + "-nominal").condition);
  c.duration_s = 60.0, c.onset_s = 30.0;
  c.identification_s = 5.0;
  c.networks = 5, c.epochs = 100, c.sweep_networks = 3;
  c.sweeps = {{"tc_bias", {0.2, 2.0}}, {"tc_drift", {0.01, 0.1}}, {"accel_z_scaling", {0.5, 2.0}}};
  return c;
}

namespace {

/// Reads table `name` of `top` (when present) with `read`, then rejects its unknown keys.
template <class Read>
void read_table(TableReader& top, const std::string& path, const std::string& name, Read read) {
  if (const toml::table* t = top.table(name)) {
    TableReader r(*t, path, name + ".");
    read(r);
    r.finish();
  }
}

void read_data(TableReader& r, StudyConfig& c) {
  if (const toml::node* n = r.get("stand")) {
    const auto v = n->value<std::string>();
    if (!v) r.fail("stand", "expected a string (\"test_stand\" or \"foreign/VARIATION\")");
    c.stand = *v;
  }
  c.test_stands = r.strings("test_stands", c.test_stands);
  c.effects = r.strings("effects", c.effects);
  std::vector<std::string> names;
  for (const auto& cond : c.conditions) names.push_back(cond.name());
  names = r.strings("conditions", names);
  c.conditions.clear();
  for (const std::string& n : names) {
    try {
      c.conditions.push_back(parse_scenario(n + "-nominal").condition);
    } catch (const InputError& e) {
      r.fail("conditions", fmt::format("'{}' is not a condition (PROFILE-LOAD-LEVEL, e.g. "
                                       "sine-spring-high)",
                                       n));
    }
  }
  c.duration_s = r.number("duration_s", c.duration_s);
  c.onset_s = r.number("onset_s", c.onset_s);
}

void read_classifier(TableReader& r, StudyConfig& c) {
  c.networks = static_cast<int>(r.integer("networks", c.networks));
  c.epochs = static_cast<int>(r.integer("epochs", c.epochs));
  c.threshold = r.number("threshold", c.threshold);
  c.validation_fraction = r.number("validation_fraction", c.validation_fraction);
  c.max_validation_failures =
      static_cast<int>(r.integer("max_validation_failures", c.max_validation_failures));
  if (const toml::node* n = r.get("nominal_reference")) {
    const auto v = n->value<std::string>();
    if (!v || (*v != "recording" && *v != "training"))
      r.fail("nominal_reference", "expected \"recording\" or \"training\"");
    c.nominal_reference = *v;
  }
  c.leave_out = r.strings("leave_out", c.leave_out);
  if (const toml::node* n = r.get("input_scaling")) {
    const auto v = n->value<std::string>();
    if (!v || (*v != "standardize" && *v != "mapminmax"))
      r.fail("input_scaling", "expected \"standardize\" or \"mapminmax\"");
    c.input_scaling = *v;
  }
}

}  // namespace

StudyConfig StudyConfig::from_toml(const std::string& path, StudyConfig c) {
  const toml::table root = read_toml_file(path, "study configuration");
  TableReader top(root, path, "");
  c.seed = static_cast<std::uint64_t>(top.integer("seed", static_cast<long>(c.seed)));
  c.threads = static_cast<int>(top.integer("threads", c.threads));
  read_table(top, path, "data", [&](TableReader& r) { read_data(r, c); });
  read_table(top, path, "identification",
             [&](TableReader& r) { c.identification_s = r.number("seconds", c.identification_s); });
  read_table(top, path, "classifier", [&](TableReader& r) { read_classifier(r, c); });
  read_table(top, path, "hybrid",
             [&](TableReader& r) { c.models = r.strings("models", c.models); });
  read_table(top, path, "splits", [&](TableReader& r) { c.splits = r.strings("names", c.splits); });
  read_table(top, path, "sweeps", [&](TableReader& r) {
    c.sweep_networks = static_cast<int>(r.integer("networks", c.sweep_networks));
    for (const char* f : kSweepFaults) c.sweeps[f] = r.numbers(f, c.sweeps[f]);
  });
  top.finish();
  try {
    c.validate();
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", path, e.what()));
  }
  return c;
}

namespace {

// A list's first repeated name, or "".
std::string repeated(const std::vector<std::string>& names) {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (std::find(names.begin(), names.begin() + static_cast<long>(k), names[k]) !=
        names.begin() + static_cast<long>(k))
      return names[k];
  return "";
}

// The effects: catalog effects a foreign stand can hide, not a component fault's; the models:
// known, and each possible on the study's stand with its effects.
void validate_effects_and_models(const StudyConfig& c) {
  const auto fail = [](const std::string& key, const std::string& what) {
    throw InputError(fmt::format("'{}': {}", key, what));
  };
  const std::vector<std::string> stands = c.stands();
  const bool foreign = std::any_of(stands.begin(), stands.end(), [](const std::string& s) {
    return !foreign_variation(s).empty();
  });
  const std::vector<std::string> hideable = foreign_stand_effects();
  for (const std::string& e : c.effects) {
    if (is_component_fault(e))
      fail("data.effects", fmt::format("'{}' is a component fault, not a stand's effect", e));
    try {
      find_effect(e);
    } catch (const InputError& error) {
      fail("data.effects", error.what());
    }
    if (foreign && std::find(hideable.begin(), hideable.end(), e) == hideable.end())
      fail("data.effects", fmt::format("the foreign stand cannot hide '{}' (it hides: {})", e,
                                       fmt::join(hideable, ", ")));
  }
  if (const std::string e = repeated(c.effects); !e.empty())
    fail("data.effects", fmt::format("'{}' is listed twice", e));
  if (c.models.empty()) fail("hybrid.models", "no models");
  for (const std::string& m : c.models) {
    if (std::find(std::begin(kStudyModels), std::end(kStudyModels), m) == std::end(kStudyModels))
      fail("hybrid.models", fmt::format("'{}' is not a model kind (expected one of: {})", m,
                                        fmt::join(kStudyModels, ", ")));
    if (m == "true" && !foreign_variation(c.stand).empty())
      fail("hybrid.models", "the foreign stand has no true model in emadiag's terms");
    if (m == "identified_with_effects" && c.effects.empty())
      fail("hybrid.models", "identified_with_effects adds data.effects, which is empty");
  }
  if (const std::string m = repeated(c.models); !m.empty())
    fail("hybrid.models", fmt::format("'{}' is listed twice", m));
}

// The stand names: known, none twice, the stand split there exactly when test stands are.
void validate_stands(const StudyConfig& c) {
  const auto fail = [](const std::string& key, const std::string& what) {
    throw InputError(fmt::format("'{}': {}", key, what));
  };
  const std::vector<std::string> variations = foreign_stand_variations();
  const auto check = [&](const std::string& key, const std::string& name) {
    const std::string v = foreign_variation(name);
    if (name == kTestStand ||
        (!v.empty() && std::find(variations.begin(), variations.end(), v) != variations.end()))
      return;
    fail(key, fmt::format("'{}' is not a stand (expected \"{}\" or \"foreign/VARIATION\", the "
                          "variations: {})",
                          name, kTestStand, fmt::join(variations, ", ")));
  };
  check("data.stand", c.stand);
  for (const std::string& t : c.test_stands) check("data.test_stands", t);
  if (const std::string t = repeated(c.stands()); !t.empty())
    fail("data.test_stands", fmt::format("'{}' is listed twice or is the study's stand", t));
  validate_effects_and_models(c);
  const bool stand_split = std::find(c.splits.begin(), c.splits.end(), "stand") != c.splits.end();
  if (stand_split && c.test_stands.empty())
    fail("splits.names", "the stand split tests on data.test_stands, which is empty");
  if (!stand_split && !c.test_stands.empty())
    fail("data.test_stands", "only the stand split uses them: add \"stand\" to splits.names");
}

}  // namespace

void StudyConfig::validate() const {
  const auto fail = [](const std::string& key, const std::string& what) {
    throw InputError(fmt::format("'{}': {}", key, what));
  };
  if (threads < 1 || threads > kMaxThreads)
    fail("threads", fmt::format("between 1 and {}", kMaxThreads));
  if (conditions.empty()) fail("data.conditions", "no conditions");
  if (!(duration_s >= 20.0)) fail("data.duration_s", "runs shorter than 20 s leave no windows");
  if (!(duration_s <= kMaxDurationS))
    fail("data.duration_s",
         fmt::format("at most {} s per run (the default study's 180 s take about 3 minutes)",
                     kMaxDurationS));
  if (!(onset_s >= 10.0 && onset_s <= duration_s - 5.0))
    fail("data.onset_s", fmt::format("the onset must leave 10 s before and 5 s after it in a {} s "
                                     "run",
                                     duration_s));
  if (!(identification_s >= 1.0 && identification_s <= duration_s))
    fail("identification.seconds", "between 1 s and the run length");
  if (networks < 1) fail("classifier.networks", "an ensemble needs at least one network");
  if (epochs < 1) fail("classifier.epochs", "need at least one epoch");
  if (!(validation_fraction >= 0.0 && validation_fraction < 0.5))
    fail("classifier.validation_fraction", "0 (no early stopping) to below 0.5");
  if (max_validation_failures < 1) fail("classifier.max_validation_failures", "at least 1 epoch");
  if (!(threshold > 0 && threshold < 1)) fail("classifier.threshold", "in (0, 1)");
  for (std::size_t k = 0; k < leave_out.size(); ++k) {
    const std::string& f = leave_out[k];
    if (std::find(kPaperFeatureNames.begin(), kPaperFeatureNames.end(), f) ==
        kPaperFeatureNames.end())
      fail("classifier.leave_out", fmt::format("'{}' is not one of the papers' features ({})", f,
                                               fmt::join(kPaperFeatureNames, ", ")));
    if (std::find(leave_out.begin(), leave_out.begin() + static_cast<long>(k), f) !=
        leave_out.begin() + static_cast<long>(k))
      fail("classifier.leave_out", fmt::format("'{}' is listed twice", f));
  }
  if (leave_out.size() >= kPaperFeatureCount)
    fail("classifier.leave_out", "leaves the data-driven pipeline no inputs");
  if (sweep_networks < 1) fail("sweeps.networks", "need at least one network per sweep point");
  if (splits.empty()) fail("splits.names", "no splits");
  bool low = false, high = false;
  for (const auto& cond : conditions) (cond.level == LoadLevel::kLow ? low : high) = true;
  for (const std::string& s : splits) {
    if (std::find(std::begin(kStudySplits), std::end(kStudySplits), s) == std::end(kStudySplits))
      fail("splits.names",
           fmt::format("unknown split '{}' (expected load, time_blocks or stand)", s));
    if (s == "load" && !(low && high))
      fail("splits.names",
           "the load split trains on low load and tests on high load: the "
           "conditions need both levels");
  }
  for (const auto& [fault, levels] : sweeps)
    for (double v : levels)
      if (!(std::isfinite(v) && v >= 0) || (fault != "tc_bias" && v <= 0))
        fail("sweeps." + fault, fmt::format("level {} is not a valid fault size", v));
  validate_stands(*this);
}

std::vector<std::string> StudyConfig::stands() const {
  std::vector<std::string> out = {stand};
  out.insert(out.end(), test_stands.begin(), test_stands.end());
  return out;
}

std::string foreign_variation(const std::string& stand) {
  constexpr std::string_view kPrefix = "foreign/";
  return stand.starts_with(kPrefix) ? stand.substr(kPrefix.size()) : std::string();
}

double StudyConfig::calibration_s() const {
  return std::min(40.0, 0.8 * onset_s);
}

std::string StudyConfig::data_key() const {
  // the stand and effects only when not the default, so that the default study's caches stay
  // valid
  return fmt::format(
      "v1 seed={} duration={} onset={} identification={}{}{}", seed, duration_s, onset_s,
      identification_s, stand == kTestStand ? "" : " stand=" + stand,
      effects.empty() ? std::string() : fmt::format(" effects={}", fmt::join(effects, ",")));
}

}  // namespace emadiag
