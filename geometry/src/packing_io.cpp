// The packing interchange format (packing.csv + meta.json), see packing_io.hpp and
// docs/file-formats.md. The reader is strict (every malformed field is an error carrying
// file:line:column) and allocation-light: the file is read in one piece and scanned with
// string_views and std::from_chars, so 10^6 particles read in about a second.
#include "grainpack/geometry/packing_io.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>
#include <unordered_map>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace grainpack {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view format_line = "grainpack-packing 1";
constexpr std::string_view format_name = "grainpack-packing";
constexpr int format_version = 1;

// Required columns, in the order the writer emits them. Index = slot in ColumnMap.
constexpr std::array<std::string_view, 15> required_columns = {
    "id", "shape", "a1_pos", "a1_neg", "a2_pos", "a2_neg", "a3_pos", "a3_neg",
    "x",  "y",     "z",      "qw",     "qx",     "qy",     "qz"};
constexpr std::array<const char*, 6> axis_names = {"a1+", "a1-", "a2+", "a2-", "a3+", "a3-"};

// A quaternion whose norm is within this of 1 is normalised silently: 17-digit text round-trips
// exactly, but hand-edited or single-precision producers (e.g. ParaView exports) carry ~1e-7 errors.
// Anything farther from 1 is not a rotation someone meant, so it is rejected.
constexpr double quaternion_norm_tolerance = 1e-6;
// Below this the norm error is round-off of an already normalised quaternion (8 ulps of 1).
constexpr double quaternion_roundoff = 8.0 * 2.220446049250313e-16;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// For messages: the offending text, shortened so that a runaway line does not flood the terminal.
std::string shown(std::string_view s) {
  constexpr std::size_t max_shown = 80;
  if (s.size() <= max_shown) return std::string(s);
  return std::string(s.substr(0, max_shown)) + "...";
}

[[noreturn]] void fail(const fs::path& file, std::size_t line, std::size_t column, std::string_view expected,
                       std::string_view got) {
  std::string msg = file.string();
  msg += ':';
  msg += std::to_string(line);
  msg += ':';
  msg += std::to_string(column);
  msg += ": expected ";
  msg += expected;
  msg += ", got '";
  msg += shown(got);
  msg += '\'';
  throw PackingFileError(msg);
}

// One field of a row: its trimmed text and its 1-based column (character position in the line).
struct Field {
  std::string_view text;
  std::size_t column = 1;
};

// Splits `line` at commas into `out` (reused between rows: no allocation once warmed up).
void split_fields(std::string_view line, std::vector<Field>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view raw = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    // Column of the first non-blank character of the field (or of the field start if blank).
    std::size_t lead = 0;
    while (lead < raw.size() && (raw[lead] == ' ' || raw[lead] == '\t')) ++lead;
    if (lead == raw.size()) lead = 0;
    out.push_back({trim(raw), start + lead + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

bool parse_double(std::string_view s, double& value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);  // from_chars rejects a leading '+'
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(value);
}

bool parse_int64(std::string_view s, std::int64_t& value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

// A shape name is a bare token: it must survive a CSV round trip without quoting.
bool valid_shape_name(std::string_view s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return c != ',' && c != '"' && c != '\n' && c != '\r' && c != '#' && c != ' ' && c != '\t' &&
           static_cast<unsigned char>(c) >= 0x20;
  });
}

// Appends v with 17 significant digits (%.17g): enough for an exact binary64 round trip.
void append_double(std::string& out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, end);
}

void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, end);
}

std::string read_whole_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw PackingFileError(file.string() + ": cannot open for reading: " + std::strerror(errno));
  std::string contents;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size > 0) {
    contents.resize(static_cast<std::size_t>(size));
    in.seekg(0, std::ios::beg);
    in.read(contents.data(), size);
    if (!in) throw PackingFileError(file.string() + ": read error");
  }
  return contents;
}

// Reads a text file line by line through a fixed-size buffer (no copy of the whole file, no
// per-line allocation). A returned line is valid until the next call to next().
class LineReader {
 public:
  explicit LineReader(const fs::path& file) : file_name_(file.string()) {
    file_ = std::fopen(file_name_.c_str(), "rb");
    if (file_ == nullptr) throw PackingFileError(file_name_ + ": cannot open for reading: " + std::strerror(errno));
    std::error_code ec;
    size_ = static_cast<std::size_t>(fs::file_size(file, ec));
    if (ec) size_ = 0;
    buffer_.resize(chunk);
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;
  ~LineReader() { std::fclose(file_); }

  [[nodiscard]] std::size_t file_size() const { return size_; }

  /// The next line without its '\n'; false at end of file.
  bool next(std::string_view& line) {
    while (true) {
      const char* begin = buffer_.data() + start_;
      const void* nl = std::memchr(begin, '\n', end_ - start_);
      if (nl != nullptr) {
        const std::size_t len = static_cast<std::size_t>(static_cast<const char*>(nl) - begin);
        line = std::string_view(begin, len);
        start_ += len + 1;
        return true;
      }
      if (eof_) {
        if (start_ == end_) return false;
        line = std::string_view(begin, end_ - start_);  // last line without a newline
        start_ = end_;
        return true;
      }
      // Move the partial line to the front and refill; grow if one line exceeds the buffer.
      const std::size_t partial = end_ - start_;
      std::memmove(buffer_.data(), begin, partial);
      start_ = 0;
      end_ = partial;
      if (buffer_.size() - end_ < chunk / 2) buffer_.resize(buffer_.size() * 2);
      const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
      if (got == 0) {
        if (std::ferror(file_)) throw PackingFileError(file_name_ + ": read error: " + std::strerror(errno));
        eof_ = true;
      }
      end_ += got;
    }
  }

 private:
  static constexpr std::size_t chunk = 1 << 20;
  std::string file_name_;
  std::FILE* file_ = nullptr;
  std::size_t size_ = 0;
  std::vector<char> buffer_;
  std::size_t start_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
};

// A temporary file beside the target that becomes the target on commit() and disappears otherwise.
class AtomicFile {
 public:
  explicit AtomicFile(const fs::path& target) : target_(target) {
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    // Hidden name beside the target, so a directory listing never shows a partial packing.csv.
    std::string name = ".";
    name += target.filename().string();
    name += ".tmp-XXXXXX";
    std::string pattern = (dir / name).string();
    const int fd = ::mkstemp(pattern.data());
    if (fd < 0)
      throw std::runtime_error("cannot write " + target.string() + ": cannot create a temporary file in " +
                               dir.string() + ": " + std::strerror(errno));
    temp_ = pattern;
    // mkstemp creates mode 0600; a data file should be readable like any other output.
    ::fchmod(fd, 0644);
    file_ = ::fdopen(fd, "wb");
    if (file_ == nullptr) {
      const int err = errno;
      ::close(fd);
      ::unlink(temp_.c_str());
      throw std::runtime_error("cannot write " + target.string() + ": " + std::strerror(err));
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (file_ != nullptr) std::fclose(file_);
    if (!committed_) ::unlink(temp_.c_str());
  }

  void write(std::string_view data) {
    if (data.empty()) return;
    if (std::fwrite(data.data(), 1, data.size(), file_) != data.size())
      throw std::runtime_error("cannot write " + target_.string() + ": " + std::strerror(errno));
  }

  void commit() {
    // fflush + fsync before the rename: otherwise a crash can leave the new name pointing at
    // an empty file on some file systems, which is exactly what the rename is meant to prevent.
    if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) {
      const int err = errno;
      throw std::runtime_error("cannot write " + target_.string() + ": " + std::strerror(err));
    }
    const int close_result = std::fclose(file_);
    file_ = nullptr;
    if (close_result != 0) throw std::runtime_error("cannot write " + target_.string() + ": " + std::strerror(errno));
    if (std::rename(temp_.c_str(), target_.c_str()) != 0)
      throw std::runtime_error("cannot rename " + temp_ + " to " + target_.string() + ": " + std::strerror(errno));
    committed_ = true;
  }

 private:
  fs::path target_;
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// --- JSON helpers for the domain --------------------------------------------------------------------

[[noreturn]] void json_fail(const std::string& where, const std::string& what) {
  throw PackingFileError(where + ": " + what);
}

Eigen::Vector3d vector3_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) json_fail(where, "expected an array of three numbers, got " + j.dump());
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) json_fail(where, "expected an array of three numbers, got " + j.dump());
    v[k] = j[k].get<double>();
    if (!std::isfinite(v[k])) json_fail(where, "expected finite numbers, got " + j.dump());
  }
  return v;
}

nlohmann::json vector3_to_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v[0], v[1], v[2]}); }

const char* domain_kind_name(Domain::Kind kind) {
  switch (kind) {
    case Domain::Kind::unbounded: return "unbounded";
    case Domain::Kind::periodic_box: return "periodic_box";
    case Domain::Kind::box_container: return "box_container";
    case Domain::Kind::cylinder_container: return "cylinder_container";
  }
  return "unbounded";
}

}  // namespace

// --- packing.csv ------------------------------------------------------------------------------------

Packing read_packing_csv(const fs::path& file) {
  LineReader reader(file);

  Packing packing;
  // Rough row count for reserve(): a row with 17-digit numbers is ~270 bytes; over-reserving a
  // little is cheaper than regrowing six arrays of a million entries.
  const std::size_t expected_rows = reader.file_size() / 200 + 1;
  packing.reserve(expected_rows);

  std::array<std::size_t, required_columns.size()> slot{};  // column index of each required field
  std::size_t field_count = 0;
  bool have_header = false;
  std::size_t line_no = 0;
  std::vector<Field> fields;
  fields.reserve(32);
  std::unordered_map<std::int64_t, std::size_t> id_line;  // id -> line of first use
  id_line.reserve(expected_rows);

  std::size_t declared_rows = static_cast<std::size_t>(-1);  // from '# particles: N', if present
  std::size_t declared_line = 0;

  std::string_view line;
  while (reader.next(line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view content = trim(line);
    if (content.empty()) continue;

    if (content.front() == '#') {
      if (have_header) fail(file, line_no, 1, "a data row (comments belong before the header)", content);
      // Recognised comment lines: the format version and the units. Anything else is free text.
      std::string_view c = trim(content.substr(1));
      if (c.substr(0, format_name.size()) == format_name) {
        std::string_view v = trim(c.substr(format_name.size()));
        int version = 0;
        const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), version);
        if (ec != std::errc() || end != v.data() + v.size() || version != format_version)
          fail(file, line_no, 1, "format version '# grainpack-packing 1'", content);
      } else if (c.substr(0, 6) == "units:") {
        std::string_view u = trim(c.substr(6));
        const std::size_t stop = u.find_first_of(" \t(;,");
        const std::string_view unit = u.substr(0, stop);
        if (unit != "m") fail(file, line_no, 1, "length units 'm' (SI metres)", unit);
      } else if (c.substr(0, 10) == "particles:") {
        // The writer's row count: lets the reader detect a truncated file (interrupted copy).
        const std::string_view v = trim(c.substr(10));
        std::size_t n = 0;
        const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
        if (ec != std::errc() || end != v.data() + v.size())
          fail(file, line_no, 1, "a particle count '# particles: N'", content);
        declared_rows = n;
        declared_line = line_no;
      }
      continue;
    }

    split_fields(line, fields);
    if (!have_header) {
      // The first non-comment line is the header: column names, any order, extra ones ignored.
      double probe = 0.0;
      if (parse_double(fields[0].text, probe))
        fail(file, line_no, fields[0].column, "a header line starting 'id,shape,a1_pos,...'", content);
      slot.fill(static_cast<std::size_t>(-1));
      for (std::size_t f = 0; f < fields.size(); ++f) {
        const auto it = std::find(required_columns.begin(), required_columns.end(), fields[f].text);
        if (fields[f].text.empty()) fail(file, line_no, fields[f].column, "a column name", fields[f].text);
        for (std::size_t g = 0; g < f; ++g)
          if (fields[g].text == fields[f].text)
            fail(file, line_no, fields[f].column, "unique column names", fields[f].text);
        if (it != required_columns.end()) slot[static_cast<std::size_t>(it - required_columns.begin())] = f;
      }
      for (std::size_t r = 0; r < required_columns.size(); ++r)
        if (slot[r] == static_cast<std::size_t>(-1))
          fail(file, line_no, 1, "a header with column '" + std::string(required_columns[r]) + "'", content);
      field_count = fields.size();
      have_header = true;
      continue;
    }

    if (fields.size() != field_count)
      fail(file, line_no, fields.size() > field_count ? fields[field_count].column : line.size() + 1,
           std::to_string(field_count) + " comma-separated fields as in the header",
           std::to_string(fields.size()) + " fields: " + std::string(content));

    const Field& id_field = fields[slot[0]];
    std::int64_t id = 0;
    if (!parse_int64(id_field.text, id)) fail(file, line_no, id_field.column, "an integer id", id_field.text);
    const auto [it, inserted] = id_line.emplace(id, line_no);
    if (!inserted)
      fail(file, line_no, id_field.column, "a unique id (first used on line " + std::to_string(it->second) + ")",
           id_field.text);

    const Field& shape_field = fields[slot[1]];
    if (!valid_shape_name(shape_field.text))
      fail(file, line_no, shape_field.column, "a shape name (a preset name or 'custom')", shape_field.text);

    double v[13];
    for (int k = 0; k < 13; ++k) {
      const Field& f = fields[slot[2 + k]];
      if (!parse_double(f.text, v[k]))
        fail(file, line_no, f.column, "a finite number for " + std::string(required_columns[2 + k]), f.text);
    }
    SemiAxes axes;
    for (int k = 0; k < 6; ++k) {
      if (!(v[k] > 0.0)) {
        const Field& f = fields[slot[2 + k]];
        fail(file, line_no, f.column,
             std::string("a positive semi-axis ") + axis_names[k] + " (column " + std::string(required_columns[2 + k]) +
                 ")",
             f.text);
      }
      axes[k] = v[k];
    }
    Eigen::Quaterniond q(v[9], v[10], v[11], v[12]);
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= quaternion_norm_tolerance)) {
      const Field& f = fields[slot[11]];
      std::ostringstream expected;
      expected.precision(17);
      expected << "a unit quaternion qw,qx,qy,qz (norm within 1e-6 of 1; this one has norm " << norm << ")";
      // Show qw..qz as written when they are adjacent in that order (the usual layout).
      std::string_view got = f.text;
      if (slot[14] == slot[11] + 3) {
        const Field& last = fields[slot[14]];
        got = std::string_view(f.text.data(), static_cast<std::size_t>(last.text.data() + last.text.size() - f.text.data()));
      }
      fail(file, line_no, f.column, expected.str(), got);
    }
    // Renormalise only what is not already unit to round-off: a quaternion normalised in binary64
    // has |norm - 1| of a few ulps, and dividing by that norm would change its bits and break the
    // exact write/read round trip without making it any more unit.
    if (std::abs(norm - 1.0) > quaternion_roundoff) q.coeffs() /= norm;
    packing.add(id, std::string(shape_field.text), PolyEllipsoid(axes), Pose({v[6], v[7], v[8]}, q));
  }

  if (!have_header) {
    fail(file, line_no == 0 ? 1 : line_no + 1, 1, "a header line 'id,shape,a1_pos,a1_neg,...,qz'",
         line_no == 0 ? "end of file (the file is empty)" : "end of file");
  }
  if (declared_rows != static_cast<std::size_t>(-1) && declared_rows != packing.size())
    fail(file, line_no + 1, 1,
         std::to_string(declared_rows) + " data rows (as declared on line " + std::to_string(declared_line) +
             "; the file may be truncated)",
         "end of file after " + std::to_string(packing.size()) + " rows");
  return packing;
}

namespace {

std::string packing_csv_prefix(const Packing& packing, const std::vector<std::string>& comments) {
  std::string out;
  out += "# ";
  out += format_line;
  out += "\n# units: m (lengths and positions); quaternion qw,qx,qy,qz rotates body to world\n";
  out += "# x,y,z = world position of the geometric centre (origin of the six semi-axes), not the centroid\n";
  out += "# particles: ";
  out += std::to_string(packing.size());
  out += '\n';
  for (const auto& c : comments) {
    if (c.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("packing.csv comment must be a single line, got '" + shown(c) + "'");
    out += "# ";
    out += c;
    out += '\n';
  }
  for (std::size_t k = 0; k < required_columns.size(); ++k) {
    if (k != 0) out += ',';
    out += required_columns[k];
  }
  out += '\n';
  return out;
}

}  // namespace

void write_packing_csv(const fs::path& file, const Packing& packing, const std::vector<std::string>& comments) {
  const std::size_t n = packing.size();
  if (packing.ids.size() != n || packing.shape_names.size() != n || packing.poses.size() != n)
    throw std::invalid_argument("write_packing_csv: packing arrays have different lengths (ids " +
                                std::to_string(packing.ids.size()) + ", shape_names " +
                                std::to_string(packing.shape_names.size()) + ", shapes " + std::to_string(n) +
                                ", poses " + std::to_string(packing.poses.size()) + ")");
  for (std::size_t i = 0; i < n; ++i)
    if (!valid_shape_name(packing.shape_names[i]))
      throw std::invalid_argument("write_packing_csv: particle " + std::to_string(packing.ids[i]) +
                                  ": shape name '" + shown(packing.shape_names[i]) +
                                  "' must be a non-empty token without commas, quotes, blanks or '#'");

  AtomicFile out(file);
  std::string buffer = packing_csv_prefix(packing, comments);
  constexpr std::size_t flush_size = 1 << 20;
  buffer.reserve(flush_size + 1024);
  for (std::size_t i = 0; i < n; ++i) {
    append_int(buffer, packing.ids[i]);
    buffer += ',';
    buffer += packing.shape_names[i];
    for (double a : packing.shapes[i].semi_axes()) {
      buffer += ',';
      append_double(buffer, a);
    }
    const Pose& p = packing.poses[i];
    for (int k = 0; k < 3; ++k) {
      buffer += ',';
      append_double(buffer, p.position[k]);
    }
    const Eigen::Quaterniond& q = p.orientation;
    for (double c : {q.w(), q.x(), q.y(), q.z()}) {
      buffer += ',';
      append_double(buffer, c);
    }
    buffer += '\n';
    if (buffer.size() >= flush_size) {
      out.write(buffer);
      buffer.clear();
    }
  }
  out.write(buffer);
  out.commit();
}

// --- domain JSON ------------------------------------------------------------------------------------

nlohmann::json domain_to_json(const Domain& domain) {
  nlohmann::json j;
  j["kind"] = domain_kind_name(domain.kind);
  if (domain.kind == Domain::Kind::unbounded) return j;
  j["lower"] = vector3_to_json(domain.lower);
  j["upper"] = vector3_to_json(domain.upper);
  if (domain.kind == Domain::Kind::box_container) j["periodic_sides"] = domain.periodic_sides;
  if (domain.kind == Domain::Kind::cylinder_container) j["cylinder_radius"] = domain.cylinder_radius;
  return j;
}

Domain domain_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) json_fail(where, "expected an object {\"kind\": ...}, got " + j.dump());
  if (!j.contains("kind") || !j["kind"].is_string())
    json_fail(where, "expected key \"kind\" (one of unbounded, periodic_box, box_container, cylinder_container)");
  const std::string kind = j["kind"].get<std::string>();
  Domain d;
  std::vector<std::string> allowed = {"kind"};
  if (kind == "unbounded") {
    d.kind = Domain::Kind::unbounded;
  } else if (kind == "periodic_box") {
    d.kind = Domain::Kind::periodic_box;
    allowed = {"kind", "lower", "upper"};
  } else if (kind == "box_container") {
    d.kind = Domain::Kind::box_container;
    allowed = {"kind", "lower", "upper", "periodic_sides"};
  } else if (kind == "cylinder_container") {
    d.kind = Domain::Kind::cylinder_container;
    allowed = {"kind", "lower", "upper", "cylinder_radius"};
  } else {
    json_fail(where + ".kind",
              "expected one of unbounded, periodic_box, box_container, cylinder_container, got '" + kind + "'");
  }
  for (const auto& item : j.items())
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end())
      json_fail(where + "." + item.key(), "unknown key for a domain of kind '" + kind + "'");
  if (d.kind == Domain::Kind::unbounded) return d;

  for (const char* key : {"lower", "upper"})
    if (!j.contains(key)) json_fail(where, std::string("expected key \"") + key + "\" for a domain of kind '" + kind + "'");
  d.lower = vector3_from_json(j["lower"], where + ".lower");
  d.upper = vector3_from_json(j["upper"], where + ".upper");
  for (int k = 0; k < 3; ++k)
    if (!(d.upper[k] > d.lower[k]))
      json_fail(where + ".upper", "expected upper > lower on every axis, got lower " + j["lower"].dump() +
                                      ", upper " + j["upper"].dump());
  if (d.kind == Domain::Kind::box_container && j.contains("periodic_sides")) {
    if (!j["periodic_sides"].is_boolean())
      json_fail(where + ".periodic_sides", "expected true or false, got " + j["periodic_sides"].dump());
    d.periodic_sides = j["periodic_sides"].get<bool>();
  }
  if (d.kind == Domain::Kind::cylinder_container) {
    if (!j.contains("cylinder_radius")) json_fail(where, "expected key \"cylinder_radius\" for a cylinder_container");
    const auto& r = j["cylinder_radius"];
    if (!r.is_number() || !(r.get<double>() > 0.0) || !std::isfinite(r.get<double>()))
      json_fail(where + ".cylinder_radius", "expected a positive number (m), got " + r.dump());
    d.cylinder_radius = r.get<double>();
  }
  return d;
}

// --- directory level --------------------------------------------------------------------------------

Packing read_packing(const fs::path& path, nlohmann::json* meta) {
  const fs::path csv = fs::is_directory(path) ? path / "packing.csv" : path;
  if (!fs::exists(csv)) throw PackingFileError(csv.string() + ": no such file");
  Packing packing = read_packing_csv(csv);
  const fs::path meta_file = csv.parent_path() / "meta.json";
  nlohmann::json j = nlohmann::json::object();
  if (fs::exists(meta_file)) {
    const std::string text = read_whole_file(meta_file);
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw PackingFileError(meta_file.string() + ": invalid JSON: " + e.what());
    }
    if (!j.is_object()) throw PackingFileError(meta_file.string() + ": expected a JSON object at the top level");
    if (j.contains("format")) {
      if (!j["format"].is_string() || j["format"].get<std::string>() != format_line)
        throw PackingFileError(meta_file.string() + ": format: expected \"" + std::string(format_line) + "\", got " +
                               j["format"].dump());
    }
    if (j.contains("domain")) packing.domain = domain_from_json(j["domain"], meta_file.string() + ": domain");
  }
  if (meta != nullptr) *meta = std::move(j);
  return packing;
}

void write_packing(const fs::path& directory, const Packing& packing, nlohmann::json meta) {
  if (meta.is_null()) meta = nlohmann::json::object();
  if (!meta.is_object()) throw std::invalid_argument("write_packing: meta must be a JSON object");
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw std::runtime_error("cannot create directory " + directory.string() + ": " + ec.message());
  meta["format"] = std::string(format_line);
  meta["domain"] = domain_to_json(packing.domain);
  meta["particle_count"] = packing.size();
  write_packing_csv(directory / "packing.csv", packing);
  write_file_atomically(directory / "meta.json", meta.dump(2) + "\n");
}

void write_file_atomically(const fs::path& file, const std::string& contents) {
  AtomicFile out(file);
  out.write(contents);
  out.commit();
}

}  // namespace grainpack
