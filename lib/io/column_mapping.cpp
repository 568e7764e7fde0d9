#include "lib/io/column_mapping.h"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>

#include "lib/channels.h"
#include "lib/error.h"
#include "lib/io/csv_fields.h"
#include "lib/io/toml_file.h"
#include "lib/parse_number.h"

namespace emadiag {
namespace {

std::string canonical_names() {
  std::string out;
  for (const ChannelSpec& c : canonical_channels())
    out += (out.empty() ? "" : ", ") + std::string(c.name);
  return out;
}

// "position_mm" -> position in mm; an error naming `where` and what is allowed otherwise.
std::pair<std::string, Unit> channel_and_unit(const std::string& key, const std::string& where) {
  const auto parsed = parse_column_name(key);
  const auto spec = find_canonical_channel(parsed ? parsed->quantity : key);
  if (!parsed) {
    if (spec)
      throw InputError(fmt::format("{}: '{}' needs a unit suffix: {}_<unit>, one of {}", where, key,
                                   key, allowed_suffixes(spec->dimension)));
    throw InputError(fmt::format("{}: '{}' is not <channel>_<unit>; the channels are {}", where,
                                 key, canonical_names()));
  }
  if (!spec)
    throw InputError(fmt::format("{}: '{}' is not a channel emadiag knows; the channels are {}",
                                 where, parsed->quantity, canonical_names()));
  if (spec->dimension != parsed->unit.dimension)
    throw InputError(fmt::format("{}: '{}' is a {} unit but {} is a {}; allowed: {}", where,
                                 parsed->unit.suffix, dimension_name(parsed->unit.dimension),
                                 spec->name, dimension_name(spec->dimension),
                                 allowed_suffixes(spec->dimension)));
  return {parsed->quantity, parsed->unit};
}

// Where an operator joins two terms: " + " or " - " outside backquotes.
std::vector<std::string_view> split_terms(std::string_view text, std::vector<bool>& negated) {
  std::vector<std::string_view> terms;
  bool quoted = false, negative = false;
  std::size_t start = 0;
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '`') quoted = !quoted;
    if (quoted || k == 0 || k + 1 >= text.size()) continue;
    if ((text[k] == '+' || text[k] == '-') && text[k - 1] == ' ' && text[k + 1] == ' ') {
      terms.push_back(text.substr(start, k - start));
      negated.push_back(negative);
      negative = text[k] == '-';
      start = k + 1;
    }
  }
  terms.push_back(text.substr(start));
  negated.push_back(negative);
  return terms;
}

std::string column_of(std::string_view text) {
  text = trim_csv_blank(text);
  if (text.size() >= 2 && text.front() == '`' && text.back() == '`')
    text = text.substr(1, text.size() - 2);
  return std::string(text);
}

std::vector<LinearTerm> parse_expression(const std::string& text, const std::string& where) {
  std::vector<bool> negated;
  std::vector<LinearTerm> out;
  for (std::string_view term : split_terms(text, negated)) {
    LinearTerm t;
    t.coefficient = negated[out.size()] ? -1.0 : 1.0;
    term = trim_csv_blank(term);
    if (out.empty() && !term.empty() && term.front() == '-') {
      t.coefficient = -t.coefficient;
      term.remove_prefix(1);
    }
    const std::size_t star = term.find('*');
    if (star != std::string_view::npos && term.find('`') > star) {
      const auto c = parse_whole_number(trim_csv_blank(term.substr(0, star)));
      if (!c || !std::isfinite(*c))
        throw InputError(
            fmt::format("{}: in '{}', '{}' is not a number (a term is [coefficient *] column)",
                        where, text, trim_csv_blank(term.substr(0, star))));
      t.coefficient *= *c;
      term = term.substr(star + 1);
    }
    t.column = column_of(term);
    if (t.column.empty())
      throw InputError(
          fmt::format("{}: '{}' has an empty term (terms are joined by ' + ' or ' - ', "
                      "blanks around the operator)",
                      where, text));
    out.push_back(std::move(t));
  }
  return out;
}

// "name=value" split at the first '='.
std::pair<std::string, std::string> key_value(const std::string& spec, const std::string& where,
                                              const char* form) {
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("{}: '{}' is not of the form {}", where, spec, form));
  return {std::string(trim_csv_blank(spec.substr(0, eq))),
          std::string(trim_csv_blank(spec.substr(eq + 1)))};
}

template <class T>
void replace_or_add(std::vector<T>& list, T item) {
  for (T& existing : list)
    if (existing.channel == item.channel) {
      existing = std::move(item);
      return;
    }
  list.push_back(std::move(item));
}

void set_channel(ColumnMapping& m, const std::string& key, const std::string& expression,
                 const std::string& where) {
  auto [channel, unit] = channel_and_unit(key, where);
  std::erase_if(m.constants,
                [&name = channel](const ConstantChannel& c) { return c.channel == name; });
  replace_or_add(m.channels,
                 MappedChannel{channel, unit, parse_expression(expression, where), expression});
}

void set_constant(ColumnMapping& m, const std::string& key, double value,
                  const std::string& where) {
  auto [channel, unit] = channel_and_unit(key, where);
  if (!std::isfinite(value)) throw InputError(fmt::format("{}: {} must be finite", where, key));
  // init-captures: clang before 16 does not capture a structured binding itself
  std::erase_if(m.channels,
                [&name = channel](const MappedChannel& c) { return c.channel == name; });
  replace_or_add(m.constants, ConstantChannel{channel, unit, value});
}

double seconds_per(const std::string& unit, const std::string& where) {
  if (unit == "s") return 1.0;
  if (unit == "ms") return 1e-3;
  if (unit == "us") return 1e-6;
  throw InputError(fmt::format("{}: time unit '{}' is not one of s, ms, us", where, unit));
}

std::string where(const std::string& path, const toml::node& node) {
  const auto line = node.source().begin.line;
  return line > 0 ? fmt::format("{}:{}", path, line) : path;
}

std::string text_of(const toml::node& node, const std::string& path, const std::string& key) {
  if (const auto s = node.value_exact<std::string>()) return *s;
  throw InputError(fmt::format("{}: {} must be a string", where(path, node), key));
}

// A cell's text to compare with: a string, or a whole number as it would be written (load = 20).
std::string cell_text_of(const toml::node& node, const std::string& path, const std::string& key) {
  if (node.is_integer()) return std::to_string(*node.value<long long>());
  return text_of(node, path, key);
}

double number_of(const toml::node& node, const std::string& path, const std::string& key) {
  if (const auto v = node.value<double>()) return *v;
  throw InputError(fmt::format("{}: {} must be a number", where(path, node), key));
}

double positive_number_of(const toml::node& node, const std::string& path, const std::string& key) {
  const double v = number_of(node, path, key);
  if (!(v > 0.0 && std::isfinite(v)))
    throw InputError(fmt::format("{}: {} must be a positive number", where(path, node), key));
  return v;
}

const toml::table& table_of(const toml::node& node, const std::string& path,
                            const std::string& key) {
  if (const toml::table* t = node.as_table()) return *t;
  throw InputError(fmt::format("{}: [{}] must be a table", where(path, node), key));
}

void read_segments(ColumnMapping& m, const toml::table& t, const std::string& path) {
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    if (key == "by") {
      m.segment_by = text_of(node, path, "segments.by");
    } else if (key == "select") {
      for (const auto& [column, value] : table_of(node, path, "segments.select"))
        m.select.push_back(
            {std::string(column.str()),
             cell_text_of(value, path, "segments.select." + std::string(column.str()))});
    } else if (key == "metadata") {
      const toml::array* a = node.as_array();
      if (!a)
        throw InputError(
            fmt::format("{}: segments.metadata must be a list of column names", where(path, node)));
      for (const toml::node& c : *a)
        m.metadata_columns.push_back(text_of(c, path, "segments.metadata"));
    } else if (key == "from_s") {
      m.from_s = number_of(node, path, "segments.from_s");
    } else if (key == "to_s") {
      m.to_s = number_of(node, path, "segments.to_s");
    } else {
      throw InputError(
          fmt::format("{}: unknown key segments.{} (by, select, metadata, from_s, to_s)",
                      where(path, node), key));
    }
  }
}

void read_table(ColumnMapping& m, const std::string& name, const toml::node& node,
                const std::string& path) {
  const toml::table& t = table_of(node, path, name);
  if (name == "channels") {
    for (const auto& [k, v] : t)
      set_channel(m, std::string(k.str()), text_of(v, path, "channels." + std::string(k.str())),
                  where(path, v));
  } else if (name == "constants") {
    for (const auto& [k, v] : t)
      set_constant(m, std::string(k.str()), number_of(v, path, "constants." + std::string(k.str())),
                   where(path, v));
  } else if (name == "time") {
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (key == "column")
        m.time_column = text_of(v, path, "time.column");
      else if (key == "unit")
        m.seconds_per_time_unit = seconds_per(text_of(v, path, "time.unit"), where(path, v));
      else if (key == "rate_hz")
        m.rate_hz = positive_number_of(v, path, "time.rate_hz");
      else
        throw InputError(
            fmt::format("{}: unknown key time.{} (column, unit, rate_hz)", where(path, v), key));
    }
  } else if (name == "segments") {
    read_segments(m, t, path);
  } else if (name == "matrix") {
    for (const auto& [k, v] : t) {
      const toml::array* a = v.as_array();
      if (k.str() != "columns" || !a)
        throw InputError(
            fmt::format("{}: [matrix] takes columns = [\"name\", ...], the names of a "
                        "matrix variable's columns",
                        where(path, v)));
      for (const toml::node& c : *a) m.matrix_columns.push_back(text_of(c, path, "matrix.columns"));
    }
  } else if (name == "derived") {
    std::string from;
    double lead_mm = 0.0;
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (key == "velocity_from")
        from = text_of(v, path, "derived.velocity_from");
      else if (key == "lead_mm")
        lead_mm = number_of(v, path, "derived.lead_mm");
      else
        throw InputError(fmt::format("{}: unknown key derived.{} (velocity_from, lead_mm)",
                                     where(path, v), key));
    }
    set_velocity_from(m, from, lead_mm, where(path, node));
  } else if (name == "sampling") {
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (key == "max_time_jitter") {
        m.max_time_jitter = number_of(v, path, "sampling.max_time_jitter");
        if (!(m.max_time_jitter >= 0.0 && m.max_time_jitter < 0.5))
          throw InputError(
              fmt::format("{}: sampling.max_time_jitter must be in [0, 0.5)", where(path, v)));
      } else if (key == "resample") {
        const auto b = v.value<bool>();
        if (!b)
          throw InputError(
              fmt::format("{}: sampling.resample must be true or false", where(path, v)));
        m.resample = *b;
      } else {
        throw InputError(fmt::format("{}: unknown key sampling.{} (max_time_jitter, resample)",
                                     where(path, v), key));
      }
    }
  } else {
    throw InputError(fmt::format(
        "{}: unknown table [{}] (time, channels, constants, segments, matrix, sampling, derived)",
        where(path, node), name));
  }
}

}  // namespace

ColumnMapping read_column_mapping(const std::string& path) {
  const toml::table doc = read_toml_file(path, "column mapping");
  ColumnMapping m;
  m.source = path;
  for (const auto& [k, node] : doc) read_table(m, std::string(k.str()), node, path);
  return m;
}

void add_channel_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where) {
  const auto [key, expression] = key_value(spec, where, "<channel>_<unit>=<expression>");
  set_channel(mapping, key, expression, where);
}

void add_constant_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where) {
  const auto [key, value] = key_value(spec, where, "<channel>_<unit>=<number>");
  const auto v = parse_whole_number(value);
  if (!v) throw InputError(fmt::format("{}: in '{}', '{}' is not a number", where, spec, value));
  set_constant(mapping, key, *v, where);
}

void add_selector_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where) {
  const auto [column, value] = key_value(spec, where, "<column>=<value>");
  mapping.select.push_back({column, value});
}

void set_time_spec(ColumnMapping& mapping, const std::string& spec, const std::string& where) {
  const std::size_t colon = spec.rfind(':');
  mapping.time_column = spec.substr(0, colon);
  mapping.seconds_per_time_unit =
      colon == std::string::npos ? 1.0 : seconds_per(spec.substr(colon + 1), where);
  if (mapping.time_column.empty())
    throw InputError(fmt::format("{}: '{}' names no column (column[:s|ms|us])", where, spec));
}

void set_velocity_from(ColumnMapping& mapping, const std::string& channel, double lead_mm,
                       const std::string& where) {
  if (channel != "position" && channel != "position_cmd")
    throw InputError(fmt::format(
        "{}: the velocity is derived from position or position_cmd, not '{}'", where, channel));
  if (!(lead_mm > 0.0) || !std::isfinite(lead_mm))
    throw InputError(fmt::format(
        "{}: deriving the velocity from {} needs the screw's lead, lead_mm > 0 (got {:g})", where,
        channel, lead_mm));
  mapping.velocity_from = channel;
  mapping.lead_m = lead_mm * 1e-3;
}

std::vector<std::string> source_columns(const ColumnMapping& mapping) {
  std::vector<std::string> out;
  auto add = [&](const std::string& c) {
    if (!c.empty() && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  };
  add(mapping.time_column);
  for (const MappedChannel& c : mapping.channels)
    for (const LinearTerm& t : c.terms) add(t.column);
  add(mapping.segment_by);
  for (const RowSelector& s : mapping.select) add(s.column);
  for (const std::string& c : mapping.metadata_columns) add(c);
  return out;
}

}  // namespace emadiag
