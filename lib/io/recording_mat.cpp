#include "lib/io/recording_mat.h"

#include <fmt/format.h>
#include <matio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <system_error>

#include "lib/channels.h"
#include "lib/error.h"
#include "lib/io/input_file.h"
#include "lib/io/part_files.h"
#include "lib/io/recording_column.h"
#include "lib/io/sample_clock.h"

namespace emadiag {
namespace {

constexpr std::size_t kClockStamps = 256;  // the first stamps set the reference period

// matio reports through a log function; the last message goes into the exception.
thread_local std::string matio_message;

void capture_matio_message(int /*level*/, char* message) {
  matio_message = message ? message : "";
}

void route_matio_messages() {
  static const bool routed = (Mat_LogInitFunc("emadiag", capture_matio_message), true);
  (void)routed;
}

std::string matio_says() {
  std::string m = std::exchange(matio_message, {});
  return m.empty() ? "" : " (matio: " + m + ")";
}

struct FreeVar {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using VarPtr = std::unique_ptr<matvar_t, FreeVar>;

class MatFile {
 public:
  MatFile(mat_t* mat) : mat_(mat) {}
  ~MatFile() { close(); }
  MatFile(const MatFile&) = delete;
  MatFile& operator=(const MatFile&) = delete;
  mat_t* get() const { return mat_; }
  int close() { return mat_ ? Mat_Close(std::exchange(mat_, nullptr)) : 0; }

 private:
  mat_t* mat_;
};

// --- text ---------------------------------------------------------------------------------------

// UTF-8 to UTF-16 (MATLAB's char); a malformed byte becomes U+FFFD.
std::u16string utf16_of(const std::string& s) {
  std::u16string out;
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  for (std::size_t k = 0; k < s.size();) {
    const unsigned char c = byte(k);
    const int extra = c < 0x80           ? 0
                      : (c >> 5) == 0x6  ? 1
                      : (c >> 4) == 0xE  ? 2
                      : (c >> 3) == 0x1E ? 3
                                         : -1;
    bool ok = extra >= 0 && k + static_cast<std::size_t>(extra) < s.size();
    for (int j = 1; ok && j <= extra; ++j) ok = (byte(k + j) >> 6) == 0x2;
    if (!ok) {
      out.push_back(u'\uFFFD');
      ++k;
      continue;
    }
    char32_t cp = extra == 0 ? c : c & (0x3F >> extra);
    for (int j = 1; j <= extra; ++j) cp = (cp << 6) | (byte(k + j) & 0x3F);
    k += static_cast<std::size_t>(extra) + 1;
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out.push_back(static_cast<char16_t>(0xD800 + (cp >> 10)));
      out.push_back(static_cast<char16_t>(0xDC00 + (cp & 0x3FF)));
    } else {
      out.push_back(static_cast<char16_t>(cp));
    }
  }
  return out;
}

void append_utf8(std::string& out, char32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

std::size_t element_count(const matvar_t& v) {
  std::size_t n = 1;
  for (int d = 0; d < v.rank; ++d) n *= v.dims[d];
  return n;
}

// A char array's text (a row; a char matrix is read column-major, as MATLAB stores it), or
// nothing when `v` is not text.
std::optional<std::string> text_of(const matvar_t* v) {
  if (!v || v->class_type != MAT_C_CHAR) return std::nullopt;
  const std::size_t n = element_count(*v);
  std::string out;
  if (n == 0 || !v->data) return out;
  if (v->data_size == 2) {
    const auto* u = static_cast<const std::uint16_t*>(v->data);
    for (std::size_t k = 0; k < n; ++k) {
      char32_t cp = u[k];
      if (cp >= 0xD800 && cp < 0xDC00 && k + 1 < n && u[k + 1] >= 0xDC00 && u[k + 1] < 0xE000)
        cp = 0x10000 + ((cp - 0xD800) << 10) + (u[++k] - 0xDC00);
      append_utf8(out, cp);
    }
  } else {
    out.assign(static_cast<const char*>(v->data), n);
  }
  return out;
}

// --- reading ------------------------------------------------------------------------------------

bool is_real_numeric(const matvar_t& v) {
  switch (v.class_type) {
    case MAT_C_DOUBLE:
    case MAT_C_SINGLE:
    case MAT_C_INT8:
    case MAT_C_UINT8:
    case MAT_C_INT16:
    case MAT_C_UINT16:
    case MAT_C_INT32:
    case MAT_C_UINT32:
    case MAT_C_INT64:
    case MAT_C_UINT64:
      return !v.isComplex && v.data != nullptr;
    default:
      return false;
  }
}

template <class T>
void widen(const void* data, std::size_t n, std::vector<double>& out) {
  const auto* p = static_cast<const T*>(data);
  out.assign(p, p + n);
}

std::vector<double> numbers_of(const matvar_t& v) {
  const std::size_t n = element_count(v);
  std::vector<double> out;
  switch (v.class_type) {
    case MAT_C_DOUBLE:
      widen<double>(v.data, n, out);
      break;
    case MAT_C_SINGLE:
      widen<float>(v.data, n, out);
      break;
    case MAT_C_INT8:
      widen<std::int8_t>(v.data, n, out);
      break;
    case MAT_C_UINT8:
      widen<std::uint8_t>(v.data, n, out);
      break;
    case MAT_C_INT16:
      widen<std::int16_t>(v.data, n, out);
      break;
    case MAT_C_UINT16:
      widen<std::uint16_t>(v.data, n, out);
      break;
    case MAT_C_INT32:
      widen<std::int32_t>(v.data, n, out);
      break;
    case MAT_C_UINT32:
      widen<std::uint32_t>(v.data, n, out);
      break;
    case MAT_C_INT64:
      widen<std::int64_t>(v.data, n, out);
      break;
    case MAT_C_UINT64:
      widen<std::uint64_t>(v.data, n, out);
      break;
    default:
      EMADIAG_CHECK(false, "numbers_of needs a real numeric variable");
  }
  return out;
}

std::string dims_text(const matvar_t& v) {
  std::string s;
  for (int d = 0; d < v.rank; ++d) s += (d ? " x " : "") + std::to_string(v.dims[d]);
  return s;
}

bool is_vector(const matvar_t& v) {
  std::size_t longer = 0;
  for (int d = 0; d < v.rank; ++d)
    if (v.dims[d] != 1) ++longer;
  return longer <= 1;
}

// The variables of one time base: (name, variable) pairs, borrowed from their owner.
using Fields = std::vector<std::pair<std::string, const matvar_t*>>;

class GroupReader {
 public:
  GroupReader(const std::string& path, std::string where, const CsvReadOptions& options,
              std::vector<std::string>& notices)
      : path_(path), where_(std::move(where)), options_(options), notices_(notices) {}

  RateGroup read(const Fields& fields) const {
    const matvar_t* time = nullptr;
    for (const auto& [name, v] : fields)
      if (name == "time_s") time = v;
    if (!time) throw InputError(at("time_s", "the required time variable is missing"));
    const std::vector<double> t = vector_of("time_s", *time);
    const double rate = check_time(t);
    RateGroup group(rate, t.front());
    for (const auto& [name, v] : fields) {
      if (name == "time_s") continue;
      const RecordingColumn role = classify_recording_column(name);
      if (role.kind == RecordingColumn::Kind::kInvalid) throw InputError(at(name, role.message));
      if (role.kind == RecordingColumn::Kind::kIgnored) {
        notices_.push_back(at(name, role.message));
        continue;
      }
      if (!is_real_numeric(*v)) {
        notices_.push_back(
            at(name, fmt::format("a {} variable, not numbers; ignored", class_name(*v))));
        continue;
      }
      if (group.has(role.quantity))
        throw InputError(at(name, "channel '" + role.quantity + "' appears twice"));
      group.add(Channel{role.quantity, std::string(si_unit(role.unit.dimension).suffix),
                        channel_values(name, *v, role.unit, t.size())});
    }
    return group;
  }

 private:
  std::string at(const std::string& variable, const std::string& what,
                 std::size_t element = 0) const {
    const std::string in = where_.empty() ? "" : where_ + ".";
    return element ? fmt::format("{}: variable '{}{}', element {}: {}", path_, in, variable,
                                 element, what)
                   : fmt::format("{}: variable '{}{}': {}", path_, in, variable, what);
  }

  static std::string class_name(const matvar_t& v) {
    switch (v.class_type) {
      case MAT_C_CHAR:
        return "char";
      case MAT_C_CELL:
        return "cell";
      case MAT_C_STRUCT:
        return "struct";
      case MAT_C_SPARSE:
        return "sparse";
      case MAT_C_FUNCTION:
        return "function handle";
      case MAT_C_OBJECT:
      case MAT_C_OPAQUE:
        return "object";
      default:
        return v.isComplex ? "complex" : "empty";
    }
  }

  std::vector<double> vector_of(const std::string& name, const matvar_t& v) const {
    if (!is_real_numeric(v))
      throw InputError(
          at(name, fmt::format("a {} variable; expected a vector of real numbers", class_name(v))));
    if (!is_vector(v))
      throw InputError(at(name, fmt::format("a {} matrix; expected a vector (one variable per "
                                            "channel; a table of columns is read by emadiag "
                                            "import --map)",
                                            dims_text(v))));
    std::vector<double> x = numbers_of(v);
    for (std::size_t k = 0; k < x.size(); ++k)
      if (!std::isfinite(x[k]))
        throw InputError(at(name, "NaN and infinite values are not allowed", k + 1));
    return x;
  }

  // The stamps' rate; refuses fewer than two stamps, a step that does not rise, or one off the
  // uniform grid (lib/io/sample_clock.h, resolution 0: doubles carry no rounding of text).
  double check_time(const std::vector<double>& t) const {
    if (t.size() < 2)
      throw InputError(at("time_s", "fewer than two stamps; a sample rate cannot be known"));
    for (std::size_t k = 1; k < t.size(); ++k)
      if (!(t[k] > t[k - 1]))
        throw InputError(
            at("time_s", fmt::format("time must increase strictly ({} after {})", t[k], t[k - 1]),
               k + 1));
    const std::span<const double> first(t.data(), std::min(kClockStamps, t.size()));
    const SampleClock clock(first, 0.0, options_.max_time_jitter);
    for (std::size_t k = 1; k < t.size(); ++k)
      if (const auto why = clock.reject_step(t[k - 1], t[k]))
        throw InputError(at("time_s", *why, k + 1));
    const double rate = clock.sample_rate_over(t.front(), t.back(), t.size());
    if (!(std::isfinite(rate) && rate > 0.0))
      throw InputError(at("time_s", fmt::format("the stamps give a sample rate of {:g} Hz", rate)));
    return rate;
  }

  std::vector<double> channel_values(const std::string& name, const matvar_t& v, const Unit& unit,
                                     std::size_t n) const {
    std::vector<double> x = vector_of(name, v);
    if (x.size() == 1 && n > 1) {
      notices_.push_back(at(name, fmt::format("a scalar: the channel held constant at {:g} {}",
                                              to_si(unit, x[0]), si_unit(unit.dimension).suffix)));
      x.assign(n, x[0]);
    }
    if (x.size() != n)
      throw InputError(at(name, fmt::format("{} values; time_s has {}", x.size(), n)));
    for (std::size_t k = 0; k < n; ++k) {
      x[k] = to_si(unit, x[k]);
      if (const auto why = options_.refuse_implausible ? implausible_reading(unit.dimension, x[k])
                                                       : std::nullopt)
        throw InputError(at(name, *why, k + 1));
    }
    return x;
  }

  const std::string& path_;
  std::string where_;
  const CsvReadOptions& options_;
  std::vector<std::string>& notices_;
};

// `metadata` as a K x 2 cell of char, or a struct of char or scalar fields.
void read_metadata(const std::string& path, const matvar_t& v, Metadata& out,
                   std::vector<std::string>& notices) {
  auto* var = const_cast<matvar_t*>(&v);  // matio's getters take non-const; nothing is changed
  if (v.class_type == MAT_C_CELL && v.rank == 2 && v.dims[1] == 2) {
    const std::size_t rows = v.dims[0];
    for (std::size_t r = 0; r < rows; ++r) {
      const auto key = text_of(Mat_VarGetCell(var, static_cast<int>(r)));
      const auto value = text_of(Mat_VarGetCell(var, static_cast<int>(r + rows)));
      if (!key || !value)
        throw InputError(
            fmt::format("{}: variable 'metadata', row {}: expected {{key, value}} as "
                        "two char arrays",
                        path, r + 1));
      out.set(*key, *value);
    }
    return;
  }
  if (v.class_type == MAT_C_STRUCT && element_count(v) == 1) {
    const unsigned n = Mat_VarGetNumberOfFields(var);
    char* const* names = Mat_VarGetStructFieldnames(var);
    for (unsigned f = 0; f < n; ++f) {
      const matvar_t* field = Mat_VarGetStructFieldByIndex(var, f, 0);
      if (auto text = text_of(field)) {
        out.set(names[f], *text);
      } else if (field && is_real_numeric(*field) && element_count(*field) == 1) {
        out.set(names[f], fmt::format("{}", numbers_of(*field)[0]));
      } else {
        notices.push_back(
            fmt::format("{}: variable 'metadata.{}': neither text nor a number; "
                        "ignored",
                        path, names[f]));
      }
    }
    return;
  }
  throw InputError(
      fmt::format("{}: variable 'metadata' is {}; expected a K x 2 cell of "
                  "{{key, value}} char pairs or a struct of char fields",
                  path, dims_text(v)));
}

mat_t* open_for_reading(const std::string& path) {
  check_input_file(path, "recording");
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat)
    throw InputError(
        fmt::format("{}: not a MAT-file (v5 or v7.3) that matio can open{}", path, matio_says()));
  return mat;
}

// Every variable of the file, in file order, read whole.
std::vector<VarPtr> read_all_variables(mat_t* mat, const std::string& path) {
  size_t n = 0;
  char** dir = Mat_GetDir(mat, &n);
  if (!dir && n > 0)
    throw InputError(fmt::format("{}: cannot list the variables{}", path, matio_says()));
  const std::vector<std::string> names(dir, dir + n);
  std::vector<VarPtr> vars;
  for (const std::string& name : names) {
    VarPtr v(Mat_VarRead(mat, name.c_str()));
    if (!v)
      throw InputError(fmt::format("{}: variable '{}' cannot be read{}", path, name, matio_says()));
    vars.push_back(std::move(v));
  }
  return vars;
}

std::size_t canonical_rank(const std::string& name) {
  const auto all = canonical_channels();
  for (std::size_t k = 0; k < all.size(); ++k)
    if (all[k].name == name) return k;
  return all.size();
}

bool holds_time(matvar_t* v) {
  return v->class_type == MAT_C_STRUCT && element_count(*v) == 1 &&
         Mat_VarGetStructFieldByName(v, "time_s", 0) != nullptr;
}

// --- writing ------------------------------------------------------------------------------------

class MatWriter {
 public:
  MatWriter(mat_t* mat, const std::string& path, const MatWriteOptions& options)
      : mat_(mat), path_(path), options_(options) {}

  void group(const RateGroup& g, const std::string& struct_name) {
    std::vector<VarPtr> vars;
    std::vector<double> t(g.size());
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = g.time(k);
    vars.push_back(column("time_s", std::move(t)));
    for (const Channel& c : g.channels()) {
      const auto si = find_unit(c.unit);
      EMADIAG_CHECK(si.has_value(), "an SI unit on channel " + c.name);
      const auto it = options_.units.find(c.name);
      const Unit& u = it == options_.units.end() ? *si : it->second;
      EMADIAG_CHECK(u.dimension == si->dimension, "the unit written for " + c.name);
      const std::string name = c.name + "_" + std::string(u.suffix);
      if (it == options_.units.end()) {
        vars.push_back(borrowed_column(name, c.samples));  // SI: written as it is held
        continue;
      }
      std::vector<double> x = c.samples;
      for (double& v : x) v = from_si(u, v);
      vars.push_back(column(name, std::move(x)));
    }
    if (struct_name.empty()) {
      for (VarPtr& v : vars) write(v.get());
      return;
    }
    std::vector<const char*> names;
    for (const VarPtr& v : vars) names.push_back(v->name);
    names.push_back(nullptr);
    size_t dims[2] = {1, 1};
    VarPtr s(Mat_VarCreateStruct2(struct_name.c_str(), 2, dims, names.data()));
    if (!s) fail("cannot make the struct " + struct_name);
    for (VarPtr& v : vars) {
      const std::string field = v->name;
      Mat_VarSetStructFieldByName(s.get(), field.c_str(), 0, v.release());
    }
    write(s.get());
  }

  void metadata(const Metadata& m) {
    if (m.entries().empty()) return;
    size_t dims[2] = {m.entries().size(), 2};
    VarPtr cell(Mat_VarCreate("metadata", MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0));
    if (!cell) fail("cannot make the metadata cell");
    const std::size_t rows = m.entries().size();
    for (std::size_t r = 0; r < rows; ++r) {
      Mat_VarSetCell(cell.get(), static_cast<int>(r), text(m.entries()[r].first).release());
      Mat_VarSetCell(cell.get(), static_cast<int>(r + rows), text(m.entries()[r].second).release());
    }
    write(cell.get());
  }

 private:
  // Keeps the data alive until the variable is written (matio borrows it).
  VarPtr column(const std::string& name, std::vector<double> x) {
    data_.push_back(std::make_unique<std::vector<double>>(std::move(x)));
    return borrowed_column(name, *data_.back());
  }

  // `x` must outlive the write; matio only reads it.
  VarPtr borrowed_column(const std::string& name, const std::vector<double>& x) {
    size_t dims[2] = {x.size(), 1};
    VarPtr v(Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                           const_cast<double*>(x.data()), MAT_F_DONT_COPY_DATA));
    if (!v) fail("cannot make the variable " + name);
    return v;
  }

  VarPtr text(const std::string& s) {
    const std::u16string u = utf16_of(s);
    texts_.push_back(std::make_unique<std::u16string>(u));
    size_t dims[2] = {1, u.size()};
    VarPtr v(Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT16, 2, dims, texts_.back()->data(),
                           MAT_F_DONT_COPY_DATA));
    if (!v) fail("cannot make a char array");
    return v;
  }

  void write(matvar_t* v) {
    const auto z = options_.compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
    if (Mat_VarWrite(mat_, v, z) != 0) fail(fmt::format("cannot write the variable {}", v->name));
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}: {}{}", path_, what, matio_says()));
  }

  mat_t* mat_;
  const std::string& path_;
  const MatWriteOptions& options_;
  std::vector<std::unique_ptr<std::vector<double>>> data_;
  std::vector<std::unique_ptr<std::u16string>> texts_;
};

std::string struct_name_of(const RateGroup& g, std::vector<std::string>& taken) {
  std::string name = fmt::format("rate_{}Hz", std::llround(g.sample_rate_hz()));
  const std::string base = name;
  for (int k = 2; std::find(taken.begin(), taken.end(), name) != taken.end(); ++k)
    name = fmt::format("{}_{}", base, k);
  taken.push_back(name);
  return name;
}

}  // namespace

bool is_mat_path(const std::string& path) {
  if (path.size() < 4) return false;
  std::string tail = path.substr(path.size() - 4);
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ".mat";
}

Recording read_recording_mat(const std::string& path, std::vector<std::string>* notices,
                             CsvReadOptions options) {
  route_matio_messages();
  std::vector<std::string> local_notices;
  std::vector<std::string>& said = notices ? *notices : local_notices;
  MatFile mat(open_for_reading(path));
  std::vector<VarPtr> vars = read_all_variables(mat.get(), path);
  Recording recording;
  Fields top;
  std::vector<std::pair<std::string, matvar_t*>> structs;
  for (VarPtr& v : vars) {
    const std::string name = v->name ? v->name : "";
    if (name == "metadata") {
      read_metadata(path, *v, recording.metadata, said);
    } else if (holds_time(v.get())) {
      structs.emplace_back(name, v.get());
    } else {
      top.emplace_back(name, v.get());
    }
  }
  const bool top_has_time =
      std::any_of(top.begin(), top.end(), [](const auto& f) { return f.first == "time_s"; });
  if (top_has_time || structs.empty())
    recording.groups.push_back(GroupReader(path, "", options, said).read(top));
  else
    for (const auto& [name, v] : top)
      said.push_back(fmt::format("{}: variable '{}' is outside the rate groups' structs; ignored",
                                 path, name));
  for (const auto& [name, s] : structs) {
    Fields fields;
    const unsigned nf = Mat_VarGetNumberOfFields(s);
    char* const* fnames = Mat_VarGetStructFieldnames(s);
    for (unsigned f = 0; f < nf; ++f)
      fields.emplace_back(fnames[f], Mat_VarGetStructFieldByIndex(s, f, 0));
    recording.groups.push_back(GroupReader(path, name, options, said).read(fields));
  }
  // A v7.3 file (HDF5) lists variables and fields by name, not as written: one order for both.
  std::stable_sort(recording.groups.begin(), recording.groups.end(),
                   [](const RateGroup& a, const RateGroup& b) {
                     return a.sample_rate_hz() < b.sample_rate_hz();
                   });
  for (RateGroup& g : recording.groups)
    std::stable_sort(g.channels().begin(), g.channels().end(),
                     [](const Channel& a, const Channel& b) {
                       return canonical_rank(a.name) < canonical_rank(b.name);
                     });
  return recording;
}

void write_recording_mat(const std::string& path, const Recording& recording,
                         const MatWriteOptions& options) {
  route_matio_messages();
  const std::string part = path + ".part";
  PartFileRegistration removed_on_a_signal(part);
  std::error_code ec;
  std::filesystem::remove(part, ec);
  const auto version = options.version == MatFileVersion::kV73 ? MAT_FT_MAT73 : MAT_FT_MAT5;
  try {
    MatFile mat(Mat_CreateVer(part.c_str(), nullptr, version));
    if (!mat.get())
      throw InputError(fmt::format("{}: cannot create the file{}", part, matio_says()));
    MatWriter writer(mat.get(), part, options);
    std::vector<std::string> taken;
    for (const RateGroup& g : recording.groups)
      writer.group(g, recording.groups.size() == 1 ? "" : struct_name_of(g, taken));
    writer.metadata(recording.metadata);
    if (mat.close() != 0)
      throw InputError(fmt::format("{}: cannot complete the file{}", part, matio_says()));
  } catch (...) {
    std::filesystem::remove(part, ec);
    throw;
  }
  std::filesystem::rename(part, path, ec);
  if (ec) {
    std::filesystem::remove(part, ec);
    throw InputError(
        fmt::format("{}: cannot move the written file into place: {}", path, ec.message()));
  }
}

namespace {

// One source table: the columns' names and values, the table's name (empty: top level).
void add_table(std::vector<MatTable>& tables, const std::string& path, MatTable table,
               const std::string& what) {
  for (std::size_t c = 1; c < table.values.size(); ++c)
    if (table.values[c].size() != table.values[0].size())
      throw InputError(fmt::format(
          "{}: {} '{}' has {} values and '{}' {}: a table's columns must be of one length", path,
          what, table.columns[c], table.values[c].size(), table.columns[0],
          table.values[0].size()));
  if (!table.values.empty()) tables.push_back(std::move(table));
}

MatTable matrix_table(const std::string& path, const matvar_t& v,
                      const std::vector<std::string>& matrix_columns) {
  const std::size_t rows = v.dims[0], cols = v.dims[1];
  if (!matrix_columns.empty() && matrix_columns.size() != cols)
    throw InputError(
        fmt::format("{}: variable '{}' is a {} matrix; the mapping's [matrix] columns "
                    "names {}",
                    path, v.name, dims_text(v), matrix_columns.size()));
  const std::vector<double> x = numbers_of(v);  // column-major, as MATLAB stores it
  MatTable t{v.name, {}, {}};
  for (std::size_t c = 0; c < cols; ++c) {
    t.columns.push_back(matrix_columns.empty() ? fmt::format("column{}", c + 1)
                                               : matrix_columns[c]);
    t.values.emplace_back(x.begin() + static_cast<std::ptrdiff_t>(c * rows),
                          x.begin() + static_cast<std::ptrdiff_t>((c + 1) * rows));
  }
  return t;
}

}  // namespace

std::vector<MatTable> read_mat_tables(const std::string& path,
                                      const std::vector<std::string>& matrix_columns,
                                      Metadata* metadata, std::vector<std::string>* notices) {
  route_matio_messages();
  MatFile mat(open_for_reading(path));
  std::vector<MatTable> tables;
  MatTable top;
  std::vector<std::string> local_notices;
  std::vector<std::string>& said = notices ? *notices : local_notices;
  Metadata local;
  Metadata& md = metadata ? *metadata : local;
  for (VarPtr& v : read_all_variables(mat.get(), path)) {
    const std::string name = v->name ? v->name : "";
    if (name == "metadata") {
      read_metadata(path, *v, md, said);
    } else if (is_real_numeric(*v) && element_count(*v) == 1) {
      md.set(name, fmt::format("{}", numbers_of(*v)[0]));  // a test's load, its run number
    } else if (is_real_numeric(*v) && is_vector(*v)) {
      top.columns.push_back(name);
      top.values.push_back(numbers_of(*v));
    } else if (is_real_numeric(*v) && v->rank == 2) {
      tables.push_back(matrix_table(path, *v, matrix_columns));
    } else if (v->class_type == MAT_C_STRUCT && element_count(*v) == 1) {
      MatTable t{name, {}, {}};
      const unsigned nf = Mat_VarGetNumberOfFields(v.get());
      char* const* fnames = Mat_VarGetStructFieldnames(v.get());
      for (unsigned f = 0; f < nf; ++f) {
        const matvar_t* field = Mat_VarGetStructFieldByIndex(v.get(), f, 0);
        if (field && is_real_numeric(*field) && is_vector(*field) && element_count(*field) > 1) {
          t.columns.emplace_back(fnames[f]);
          t.values.push_back(numbers_of(*field));
        }
      }
      add_table(tables, path, std::move(t), "in struct '" + name + "', field");
    } else {
      said.push_back(fmt::format("{}: variable '{}' is not a table's column; ignored", path, name));
    }
  }
  add_table(tables, path, std::move(top), "variable");
  if (tables.empty())
    throw InputError(
        fmt::format("{}: no table: expected numeric vectors of one length, a matrix "
                    "of columns, or a struct of vectors{}",
                    path, matio_says()));
  return tables;
}

Recording read_recording_file(const std::string& path, std::vector<std::string>* notices,
                              CsvReadOptions options) {
  if (is_mat_path(path)) return read_recording_mat(path, notices, options);
  return read_recording_csv({path}, notices, options);
}

}  // namespace emadiag
