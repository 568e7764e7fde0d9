#include "lib/model/model_toml.h"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <charconv>
#include <filesystem>

#include "lib/error.h"
#include "lib/io/atomic_file.h"
#include "lib/io/toml_file.h"

namespace emadiag {
namespace {

std::string where(const std::string& source, const toml::source_region& region) {
  return region.begin.line > 0 ? fmt::format("{}:{}", source, region.begin.line) : source;
}

double number_of(const toml::node& node, const std::string& source, const std::string& what) {
  if (const auto v = node.value<double>()) return *v;
  throw InputError(fmt::format("{}: {} must be a number", where(source, node.source()), what));
}

std::string shortest(double v) {
  char text[64];
  const auto res = std::to_chars(text, text + sizeof text, v);
  std::string s(text, res.ptr);
  // TOML needs a float to look like one.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// [model]: effects = [...], each added to `model` in order.
void add_model_effects(EmaModel& model, const toml::node& m, const std::string& source) {
  const toml::table* table = m.as_table();
  if (!table)
    throw InputError(fmt::format("{}: 'model' must be a table", where(source, m.source())));
  for (const auto& [key, node] : *table) {
    if (key != "effects")
      throw InputError(fmt::format("{}: unknown key 'model.{}' (allowed: effects)",
                                   where(source, node.source()), key.str()));
    const toml::array* effects = node.as_array();
    if (!effects)
      throw InputError(fmt::format("{}: model.effects must be an array of effect names",
                                   where(source, node.source())));
    for (const toml::node& e : *effects) {
      const auto name = e.value<std::string>();
      if (!name)
        throw InputError(
            fmt::format("{}: model.effects holds a non-string", where(source, e.source())));
      try {
        model.add_effect(*name);
      } catch (const InputError& err) {
        throw InputError(
            fmt::format("{}: model.effects: {}", where(source, e.source()), err.what()));
      }
    }
  }
}

// One entry of [parameters]: NAME = VALUE or NAME = { value, min, max }, each field optional.
void set_model_parameter(EmaModel& model, const std::string& name, const toml::node& node,
                         const std::string& source) {
  const std::string at = where(source, node.source());
  const Parameter* known = model.parameters().find(name);
  if (!known)
    throw InputError(
        fmt::format("{}: unknown parameter '{}' for a model with effects [{}]; "
                    "allowed: {}",
                    at, name, fmt::join(model.effect_names(), ", "), model.parameters().names()));
  double value = known->value, lo = known->min, hi = known->max;
  if (const toml::table* spec = node.as_table()) {
    for (const auto& [field, v] : *spec) {
      const std::string f(field.str());
      if (f == "value")
        value = number_of(v, source, name + ".value");
      else if (f == "min")
        lo = number_of(v, source, name + ".min");
      else if (f == "max")
        hi = number_of(v, source, name + ".max");
      else
        throw InputError(
            fmt::format("{}: unknown field '{}.{}' (allowed: value, min, max)", at, name, f));
    }
  } else {
    value = number_of(node, source, name);
  }
  try {
    model.parameters().set(name, value, lo, hi);
  } catch (const InputError& err) {
    throw InputError(fmt::format("{}: {}", at, err.what()));
  }
}

}  // namespace

namespace {

EmaModel model_from_toml(const toml::table& root, const std::string& source) {
  for (const auto& [key, node] : root)
    if (key != "model" && key != "parameters")
      throw InputError(fmt::format("{}: unknown table '{}' (allowed: model, parameters)",
                                   where(source, node.source()), key.str()));
  EmaModel model;
  if (const toml::node* m = root.get("model")) add_model_effects(model, *m, source);
  if (const toml::node* p = root.get("parameters")) {
    const toml::table* table = p->as_table();
    if (!table)
      throw InputError(fmt::format("{}: 'parameters' must be a table", where(source, p->source())));
    for (const auto& [key, node] : *table)
      set_model_parameter(model, std::string(key.str()), node, source);
  }
  return model;
}

}  // namespace

EmaModel parse_model_toml(const std::string& text, const std::string& source) {
  return model_from_toml(parse_toml_text(text, source), source);
}

EmaModel load_model(const std::string& path_or_base) {
  if (path_or_base == "base") return EmaModel();
  if (!std::filesystem::exists(path_or_base))
    throw InputError(
        fmt::format("{}: cannot open the model file (or give the word 'base')", path_or_base));
  return model_from_toml(read_toml_file(path_or_base, "model file"), path_or_base);
}

std::string model_to_toml(const EmaModel& model) {
  std::string out = "# emadiag EMA model: the base model plus the effects listed (doc/model.md).\n";
  out += "# Every parameter is SI; its unit is the suffix of its name.\n[model]\neffects = [";
  const auto names = model.effect_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    out += fmt::format("{}\"{}\"", k ? ", " : "", names[k]);
  out += "]\n\n[parameters]\n";
  for (const Parameter& p : model.parameters().all()) {
    out += fmt::format("# {} [{}]\n", p.description, p.unit);
    out += fmt::format("{} = {{ value = {}, min = {}, max = {} }}\n", p.name, shortest(p.value),
                       shortest(p.min), shortest(p.max));
  }
  return out;
}

void save_model(const EmaModel& model, const std::string& path) {
  write_file_atomically(path, model_to_toml(model));
}

}  // namespace emadiag
