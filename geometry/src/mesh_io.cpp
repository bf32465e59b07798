// Mesh export (OBJ, PLY, STL, VTP) of single meshes and whole packings, and a reader for the same
// formats used by the round-trip tests. I/O sits at the edge of the geometry module: nothing in
// the numerical core includes this.

#include "grainpack/geometry/mesh_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <unordered_map>

namespace grainpack {
namespace {

namespace fs = std::filesystem;

// --- small utilities -------------------------------------------------------------------------

/// Shortest decimal that reads back to the same double (std::to_chars), so text formats
/// round-trip exactly without the bulk of 17 fixed digits.
void append_number(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

std::string number(double x) {
  std::string s;
  append_number(s, x);
  return s;
}

std::string join_axes(const SemiAxes& a) {
  std::string s;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (k > 0) s += ',';
    append_number(s, a[k]);
  }
  return s;
}

/// Little-endian bytes of a trivially copyable value (byte-swapped on a big-endian host).
template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
T get(const char* p) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

/// Keeps a header line on one line: formats with line-based headers cannot hold newlines.
std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

/// Text that may sit inside an XML comment, which must not contain "--".
std::string xml_comment_text(std::string s) {
  for (std::size_t i = s.find("--"); i != std::string::npos; i = s.find("--", i)) s.replace(i, 2, "- -");
  if (!s.empty() && s.back() == '-') s += ' ';
  return s;
}

/// Binary-safe atomic write: temp file in the target's directory, flushed and closed, then
/// renamed over the target (rename is atomic within one file system). On any failure the temp
/// file is removed and the target is untouched.
void write_atomically(const fs::path& file, const std::string& bytes) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) {
    throw std::runtime_error(file.string() + ": directory " + dir.string() + " does not exist");
  }
  const fs::path tmp = dir / ("." + file.filename().string() + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(file.string() + ": cannot create temporary file " + tmp.string());
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(file.string() + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error(file.string() + ": cannot rename temporary file into place: " + ec.message());
  }
}

// --- what the writers write ------------------------------------------------------------------

struct ParticleAttributes {
  std::vector<std::int64_t> ids;
  std::vector<int> shape_codes;
  std::vector<double> sizes;              // major semi-length, m
  std::vector<double> equivalent_radii;   // m
  std::vector<SemiAxes> semi_axes;        // m
  std::vector<std::string> code_names;    // shape name of each code
  std::vector<std::size_t> vertex_begin;  // particles + 1
  std::vector<std::size_t> triangle_begin;
};

struct ExportData {
  const std::vector<Eigen::Vector3d>* vertices = nullptr;
  const std::vector<std::array<int, 3>>* triangles = nullptr;
  std::vector<std::string> header;       // provenance lines
  std::string object_name;               // OBJ group of a single mesh
  const ParticleAttributes* particles = nullptr;  // null for a single mesh
  SemiAxes single_axes{};                // single mesh: field data
  int resolution = 0;
};

void validate_indices(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& t) {
  const auto n = static_cast<long long>(v.size());
  for (std::size_t f = 0; f < t.size(); ++f) {
    for (const int i : t[f]) {
      if (i < 0 || i >= n) {
        throw std::invalid_argument("mesh export: triangle " + std::to_string(f) + " has vertex index " +
                                    std::to_string(i) + " outside [0, " + std::to_string(n) + ")");
      }
    }
  }
}

std::string particle_comment(const ExportData& d, std::size_t p) {
  const ParticleAttributes& a = *d.particles;
  const int code = a.shape_codes[p];
  return "particle id=" + std::to_string(a.ids[p]) + " shape=" + a.code_names[static_cast<std::size_t>(code)] +
         " shape_code=" + std::to_string(code) + " size=" + number(a.sizes[p]) +
         " equivalent_radius=" + number(a.equivalent_radii[p]) + " semi_axes=" + join_axes(a.semi_axes[p]);
}

std::string write_obj(const ExportData& d) {
  const auto& v = *d.vertices;
  const auto& t = *d.triangles;
  std::string out;
  out.reserve(v.size() * 64 + t.size() * 24);
  for (const auto& line : d.header) out += "# " + line + "\n";
  const auto emit_range = [&](std::size_t v0, std::size_t v1, std::size_t t0, std::size_t t1) {
    for (std::size_t i = v0; i < v1; ++i) {
      out += "v ";
      append_number(out, v[i].x());
      out += ' ';
      append_number(out, v[i].y());
      out += ' ';
      append_number(out, v[i].z());
      out += '\n';
    }
    for (std::size_t f = t0; f < t1; ++f) {
      out += "f " + std::to_string(t[f][0] + 1) + ' ' + std::to_string(t[f][1] + 1) + ' ' +
             std::to_string(t[f][2] + 1) + '\n';
    }
  };
  if (d.particles == nullptr) {
    out += "o " + d.object_name + "\n";
    emit_range(0, v.size(), 0, t.size());
  } else {
    const ParticleAttributes& a = *d.particles;
    for (std::size_t p = 0; p < a.ids.size(); ++p) {
      out += "# " + particle_comment(d, p) + "\n";
      out += "o particle_" + std::to_string(a.ids[p]) + "\n";
      emit_range(a.vertex_begin[p], a.vertex_begin[p + 1], a.triangle_begin[p], a.triangle_begin[p + 1]);
    }
  }
  return out;
}

std::string write_ply(const ExportData& d) {
  const auto& v = *d.vertices;
  const auto& t = *d.triangles;
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& line : d.header) out += "comment " + line + "\n";
  out += "element vertex " + std::to_string(v.size()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(t.size()) + "\n";
  out += "property list uchar int vertex_indices\n";
  // PLY has no 64-bit integer type: ids go out as int32 when they all fit, else as float64
  // (exact up to 2^53).
  bool ids_fit = true;
  if (d.particles != nullptr) {
    for (const auto id : d.particles->ids) {
      if (id < std::numeric_limits<std::int32_t>::min() || id > std::numeric_limits<std::int32_t>::max()) {
        ids_fit = false;
      }
    }
    out += ids_fit ? "property int id\n" : "property double id\n";
    out += "property int shape\nproperty double size\nproperty double equivalent_radius\n";
    for (const char* name : {"a1_pos", "a1_neg", "a2_pos", "a2_neg", "a3_pos", "a3_neg"}) {
      out += std::string("property double ") + name + "\n";
    }
  }
  out += "end_header\n";
  out.reserve(out.size() + v.size() * 24 + t.size() * (13 + (d.particles ? 80 : 0)));
  for (const auto& x : v) {
    put(out, x.x());
    put(out, x.y());
    put(out, x.z());
  }
  std::size_t p = 0;
  for (std::size_t f = 0; f < t.size(); ++f) {
    put(out, static_cast<std::uint8_t>(3));
    for (const int i : t[f]) put(out, static_cast<std::int32_t>(i));
    if (d.particles != nullptr) {
      const ParticleAttributes& a = *d.particles;
      while (f >= a.triangle_begin[p + 1]) ++p;
      if (ids_fit) {
        put(out, static_cast<std::int32_t>(a.ids[p]));
      } else {
        put(out, static_cast<double>(a.ids[p]));
      }
      put(out, static_cast<std::int32_t>(a.shape_codes[p]));
      put(out, a.sizes[p]);
      put(out, a.equivalent_radii[p]);
      for (const double x : a.semi_axes[p]) put(out, x);
    }
  }
  return out;
}

std::string write_stl(const ExportData& d) {
  const auto& v = *d.vertices;
  const auto& t = *d.triangles;
  // 80-byte header; must not start with "solid" (readers would take the file for ASCII STL).
  std::string header = "grainpack";
  for (const auto& line : d.header) {
    if (header.size() >= 80) break;
    header += " | " + line;
  }
  header.resize(80, ' ');
  std::string out = header;
  out.reserve(84 + 50 * t.size());
  if (t.size() > std::numeric_limits<std::uint32_t>::max()) throw std::invalid_argument("STL: too many triangles");
  put(out, static_cast<std::uint32_t>(t.size()));
  for (const auto& f : t) {
    const Eigen::Vector3d& a = v[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d& b = v[static_cast<std::size_t>(f[1])];
    const Eigen::Vector3d& c = v[static_cast<std::size_t>(f[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (int k = 0; k < 3; ++k) put(out, static_cast<float>(n[k]));
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      for (int k = 0; k < 3; ++k) put(out, static_cast<float>((*p)[k]));
    }
    put(out, static_cast<std::uint16_t>(0));  // "attribute byte count": no standard meaning
  }
  return out;
}

/// VTK XML string array in ascii: each string's bytes as decimal numbers, each string ended by 0.
std::string vtk_string_array(const std::string& name, const std::vector<std::string>& values) {
  std::string s = "      <Array type=\"String\" Name=\"" + name + "\" NumberOfTuples=\"" + std::to_string(values.size()) +
                  "\" format=\"ascii\">\n        ";
  for (const auto& v : values) {
    for (const unsigned char c : v) s += std::to_string(static_cast<int>(c)) + ' ';
    s += "0 ";
  }
  s += "\n      </Array>\n";
  return s;
}

std::string write_vtp(const ExportData& d) {
  const auto& v = *d.vertices;
  const auto& t = *d.triangles;
  std::string blocks;  // the raw appended data: per array a UInt64 byte count, then the bytes
  std::string xml;
  const auto begin_block = [&](std::uint64_t nbytes) {
    const std::size_t offset = blocks.size();
    put(blocks, nbytes);
    return offset;
  };
  const auto array_tag = [&](const std::string& type, const std::string& name, int components, std::size_t offset) {
    return "        <DataArray type=\"" + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
           std::to_string(components) + "\" format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
  };

  xml += "<?xml version=\"1.0\"?>\n";
  for (const auto& line : d.header) xml += "<!-- " + xml_comment_text(line) + " -->\n";
  xml += "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  xml += "  <PolyData>\n    <FieldData>\n";
  xml += vtk_string_array("provenance", d.header);
  if (d.particles != nullptr) {
    xml += vtk_string_array("shape_names", d.particles->code_names);
  } else {
    xml += vtk_string_array("shape_names", {d.object_name});
    xml += "      <DataArray type=\"Float64\" Name=\"semi_axes\" NumberOfComponents=\"6\" NumberOfTuples=\"1\" "
           "format=\"ascii\">\n        " +
           [&] {
             std::string s;
             for (const double x : d.single_axes) {
               append_number(s, x);
               s += ' ';
             }
             return s;
           }() +
           "\n      </DataArray>\n";
    xml += "      <DataArray type=\"Int32\" Name=\"resolution\" NumberOfTuples=\"1\" format=\"ascii\">\n        " +
           std::to_string(d.resolution) + "\n      </DataArray>\n";
  }
  xml += "    </FieldData>\n";
  xml += "    <Piece NumberOfPoints=\"" + std::to_string(v.size()) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(t.size()) +
         "\">\n";

  std::string cell_xml;
  if (d.particles != nullptr) {
    const ParticleAttributes& a = *d.particles;
    const std::size_t nf = t.size();
    // per-triangle owner, expanded once
    std::vector<std::size_t> owner(nf);
    for (std::size_t p = 0; p < a.ids.size(); ++p) {
      for (std::size_t f = a.triangle_begin[p]; f < a.triangle_begin[p + 1]; ++f) owner[f] = p;
    }
    std::size_t off = begin_block(8 * nf);
    for (std::size_t f = 0; f < nf; ++f) put(blocks, static_cast<std::int64_t>(a.ids[owner[f]]));
    cell_xml += array_tag("Int64", "id", 1, off);
    off = begin_block(4 * nf);
    for (std::size_t f = 0; f < nf; ++f) put(blocks, static_cast<std::int32_t>(a.shape_codes[owner[f]]));
    cell_xml += array_tag("Int32", "shape", 1, off);
    off = begin_block(8 * nf);
    for (std::size_t f = 0; f < nf; ++f) put(blocks, a.sizes[owner[f]]);
    cell_xml += array_tag("Float64", "size", 1, off);
    off = begin_block(8 * nf);
    for (std::size_t f = 0; f < nf; ++f) put(blocks, a.equivalent_radii[owner[f]]);
    cell_xml += array_tag("Float64", "equivalent_radius", 1, off);
    off = begin_block(48 * nf);
    for (std::size_t f = 0; f < nf; ++f) {
      for (const double x : a.semi_axes[owner[f]]) put(blocks, x);
    }
    cell_xml += array_tag("Float64", "semi_axes", 6, off);
  }
  xml += "      <PointData>\n      </PointData>\n";
  xml += d.particles != nullptr ? "      <CellData Scalars=\"id\">\n" + cell_xml + "      </CellData>\n"
                                : "      <CellData>\n      </CellData>\n";

  std::size_t off = begin_block(24 * v.size());
  for (const auto& x : v) {
    put(blocks, x.x());
    put(blocks, x.y());
    put(blocks, x.z());
  }
  xml += "      <Points>\n" + array_tag("Float64", "Points", 3, off) + "      </Points>\n";
  const std::size_t conn = begin_block(24 * t.size());
  for (const auto& f : t) {
    for (const int i : f) put(blocks, static_cast<std::int64_t>(i));
  }
  const std::size_t offs = begin_block(8 * t.size());
  for (std::size_t f = 0; f < t.size(); ++f) put(blocks, static_cast<std::int64_t>(3 * (f + 1)));
  xml += "      <Polys>\n" + array_tag("Int64", "connectivity", 1, conn) + array_tag("Int64", "offsets", 1, offs) +
         "      </Polys>\n";
  xml += "    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  std::string out;
  out.reserve(xml.size() + blocks.size() + 32);
  out += xml;
  out += blocks;
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return out;
}

void write_export(const fs::path& file, MeshFormat format, const ExportData& d) {
  validate_indices(*d.vertices, *d.triangles);
  std::string bytes;
  switch (format) {
    case MeshFormat::obj: bytes = write_obj(d); break;
    case MeshFormat::ply: bytes = write_ply(d); break;
    case MeshFormat::stl: bytes = write_stl(d); break;
    case MeshFormat::vtp: bytes = write_vtp(d); break;
  }
  write_atomically(file, bytes);
}

std::string canonical_shape_name(const std::string& name) {
  try {
    return shape_preset(name).name;
  } catch (const std::invalid_argument&) {
    return name;
  }
}

// --- readers ---------------------------------------------------------------------------------

std::string read_all(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw std::runtime_error(file.string() + ": " + what);
}

MeshFileData read_obj(const fs::path& file, const std::string& text) {
  MeshFileData d;
  std::istringstream in(text);
  std::string line;
  std::string group;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "#") {
      const auto pos = line.find_first_not_of(" \t", line.find('#') + 1);
      d.comments.push_back(pos == std::string::npos ? std::string() : line.substr(pos));
    } else if (key == "v") {
      Eigen::Vector3d x;
      if (!(ls >> x.x() >> x.y() >> x.z())) fail(file, "line " + std::to_string(line_no) + ": expected 'v x y z'");
      d.vertices.push_back(x);
    } else if (key == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) {
        const long i = std::strtol(tok.c_str(), nullptr, 10);  // "i", "i/t", "i//n", "i/t/n"
        if (i == 0) fail(file, "line " + std::to_string(line_no) + ": bad face index '" + tok + "'");
        idx.push_back(i > 0 ? static_cast<int>(i - 1) : static_cast<int>(d.vertices.size()) + static_cast<int>(i));
      }
      if (idx.size() < 3) fail(file, "line " + std::to_string(line_no) + ": face with fewer than 3 vertices");
      for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
        d.triangles.push_back({idx[0], idx[k], idx[k + 1]});
        d.triangle_group.push_back(group);
      }
    } else if (key == "o" || key == "g") {
      ls >> group;
    }
  }
  return d;
}

struct PlyProperty {
  std::string name;
  std::string type;        // scalar type, or the index type of a list
  std::string count_type;  // non-empty for a list
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

std::size_t ply_size(const fs::path& file, const std::string& type) {
  static const std::unordered_map<std::string, std::size_t> sizes = {
      {"char", 1},   {"uchar", 1},  {"int8", 1},   {"uint8", 1},  {"short", 2},   {"ushort", 2},
      {"int16", 2},  {"uint16", 2}, {"int", 4},    {"uint", 4},   {"int32", 4},   {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(type);
  if (it == sizes.end()) fail(file, "PLY: unknown property type '" + type + "'");
  return it->second;
}

double ply_value(const std::string& type, const char* p) {
  if (type == "char" || type == "int8") return get<std::int8_t>(p);
  if (type == "uchar" || type == "uint8") return get<std::uint8_t>(p);
  if (type == "short" || type == "int16") return get<std::int16_t>(p);
  if (type == "ushort" || type == "uint16") return get<std::uint16_t>(p);
  if (type == "int" || type == "int32") return get<std::int32_t>(p);
  if (type == "uint" || type == "uint32") return get<std::uint32_t>(p);
  if (type == "float" || type == "float32") return get<float>(p);
  return get<double>(p);
}

MeshFileData read_ply(const fs::path& file, const std::string& bytes) {
  MeshFileData d;
  const std::size_t end = bytes.find("end_header\n");
  if (bytes.rfind("ply", 0) != 0 || end == std::string::npos) fail(file, "not a PLY file (no 'ply' ... 'end_header')");
  std::istringstream header(bytes.substr(0, end));
  std::string line;
  std::vector<PlyElement> elements;
  int line_no = 0;
  while (std::getline(header, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "binary_little_endian") fail(file, "PLY line " + std::to_string(line_no) + ": only binary_little_endian is read, got " + fmt);
    } else if (key == "comment") {
      d.comments.push_back(line.size() > 8 ? line.substr(8) : std::string());
    } else if (key == "element") {
      PlyElement e;
      ls >> e.name >> e.count;
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) fail(file, "PLY line " + std::to_string(line_no) + ": property before element");
      PlyProperty p;
      std::string type;
      ls >> type;
      if (type == "list") {
        ls >> p.count_type >> p.type >> p.name;
      } else {
        p.type = type;
        ls >> p.name;
      }
      elements.back().properties.push_back(p);
    }
  }
  const char* p = bytes.data() + end + std::strlen("end_header\n");
  const char* const stop = bytes.data() + bytes.size();
  const auto need = [&](std::size_t n) {
    if (static_cast<std::size_t>(stop - p) < n) fail(file, "PLY: file ends inside the binary data");
  };
  for (const PlyElement& e : elements) {
    for (std::size_t r = 0; r < e.count; ++r) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (const PlyProperty& prop : e.properties) {
        if (!prop.count_type.empty()) {
          const std::size_t cs = ply_size(file, prop.count_type);
          need(cs);
          const auto n = static_cast<std::size_t>(ply_value(prop.count_type, p));
          p += cs;
          const std::size_t is = ply_size(file, prop.type);
          need(n * is);
          std::vector<int> idx(n);
          for (std::size_t k = 0; k < n; ++k, p += is) idx[k] = static_cast<int>(ply_value(prop.type, p));
          if (e.name == "face") {
            for (std::size_t k = 1; k + 1 < n; ++k) d.triangles.push_back({idx[0], idx[k], idx[k + 1]});
          }
          continue;
        }
        const std::size_t s = ply_size(file, prop.type);
        need(s);
        const double value = ply_value(prop.type, p);
        p += s;
        if (e.name == "vertex") {
          if (prop.name == "x") x.x() = value;
          if (prop.name == "y") x.y() = value;
          if (prop.name == "z") x.z() = value;
        } else if (e.name == "face") {
          d.cell_data[prop.name].push_back(value);
        }
      }
      if (e.name == "vertex") d.vertices.push_back(x);
    }
  }
  return d;
}

MeshFileData read_stl(const fs::path& file, const std::string& bytes) {
  MeshFileData d;
  if (bytes.size() < 84) fail(file, "STL: shorter than the 84-byte binary header");
  std::string header = bytes.substr(0, 80);
  while (!header.empty() && (header.back() == ' ' || header.back() == '\0')) header.pop_back();
  d.comments.push_back(header);
  const auto n = get<std::uint32_t>(bytes.data() + 80);
  if (bytes.size() < 84 + 50ULL * n) fail(file, "STL: " + std::to_string(n) + " triangles announced, file too short");
  std::map<std::array<float, 3>, int> weld;
  for (std::uint32_t f = 0; f < n; ++f) {
    const char* rec = bytes.data() + 84 + 50ULL * f;
    std::array<int, 3> tri{};
    for (int c = 0; c < 3; ++c) {
      std::array<float, 3> x{};
      for (int k = 0; k < 3; ++k) x[static_cast<std::size_t>(k)] = get<float>(rec + 12 + 12 * c + 4 * k);
      const auto [it, inserted] = weld.emplace(x, static_cast<int>(d.vertices.size()));
      if (inserted) d.vertices.emplace_back(x[0], x[1], x[2]);
      tri[static_cast<std::size_t>(c)] = it->second;
    }
    d.triangles.push_back(tri);
  }
  return d;
}

/// Attributes of one XML start tag (no entities beyond the five XML ones are expected).
std::map<std::string, std::string> xml_attributes(const std::string& tag) {
  std::map<std::string, std::string> out;
  std::size_t i = 0;
  while (true) {
    const std::size_t eq = tag.find('=', i);
    if (eq == std::string::npos) break;
    std::size_t k = eq;
    while (k > 0 && std::isspace(static_cast<unsigned char>(tag[k - 1]))) --k;
    std::size_t b = k;
    while (b > 0 && !std::isspace(static_cast<unsigned char>(tag[b - 1]))) --b;
    const std::size_t q0 = tag.find('"', eq);
    const std::size_t q1 = tag.find('"', q0 + 1);
    if (q0 == std::string::npos || q1 == std::string::npos) break;
    out[tag.substr(b, k - b)] = tag.substr(q0 + 1, q1 - q0 - 1);
    i = q1 + 1;
  }
  return out;
}

std::size_t vtk_type_size(const fs::path& file, const std::string& type) {
  if (type == "Int8" || type == "UInt8") return 1;
  if (type == "Int16" || type == "UInt16") return 2;
  if (type == "Int32" || type == "UInt32" || type == "Float32") return 4;
  if (type == "Int64" || type == "UInt64" || type == "Float64") return 8;
  fail(file, "VTP: unsupported DataArray type '" + type + "'");
}

double vtk_value(const std::string& type, const char* p) {
  if (type == "Int8") return get<std::int8_t>(p);
  if (type == "UInt8") return get<std::uint8_t>(p);
  if (type == "Int16") return get<std::int16_t>(p);
  if (type == "UInt16") return get<std::uint16_t>(p);
  if (type == "Int32") return get<std::int32_t>(p);
  if (type == "UInt32") return get<std::uint32_t>(p);
  if (type == "Float32") return get<float>(p);
  if (type == "Int64") return static_cast<double>(get<std::int64_t>(p));
  if (type == "UInt64") return static_cast<double>(get<std::uint64_t>(p));
  return get<double>(p);
}

MeshFileData read_vtp(const fs::path& file, const std::string& bytes) {
  MeshFileData d;
  const std::size_t appended_tag = bytes.find("<AppendedData");
  const char* base = nullptr;
  if (appended_tag != std::string::npos) {
    const std::size_t open_end = bytes.find('>', appended_tag);
    const auto attrs = xml_attributes(bytes.substr(appended_tag, open_end - appended_tag));
    const auto enc = attrs.find("encoding");
    if (enc == attrs.end() || enc->second != "raw") fail(file, "VTP: only raw appended data is read");
    const std::size_t underscore = bytes.find('_', open_end);
    if (underscore == std::string::npos) fail(file, "VTP: AppendedData without '_' marker");
    base = bytes.data() + underscore + 1;
  }
  const std::string xml = bytes.substr(0, appended_tag);
  {
    const std::size_t root = xml.find("<VTKFile");
    const auto attrs = xml_attributes(xml.substr(root, xml.find('>', root) - root));
    const auto ht = attrs.find("header_type");
    if (ht != attrs.end() && ht->second != "UInt64") fail(file, "VTP: only header_type UInt64 is read");
    const auto bo = attrs.find("byte_order");
    if (bo != attrs.end() && bo->second != "LittleEndian") fail(file, "VTP: only LittleEndian is read");
    const auto comp = attrs.find("compressor");
    if (comp != attrs.end()) fail(file, "VTP: compressed data is not read");
  }
  std::string section;
  std::vector<double> connectivity;
  std::vector<double> offsets;
  std::string polys_array;
  std::size_t pos = 0;
  while ((pos = xml.find('<', pos)) != std::string::npos) {
    if (xml.compare(pos, 4, "<!--") == 0) {
      const std::size_t e = xml.find("-->", pos);
      std::string c = xml.substr(pos + 4, e - pos - 4);
      const auto a = c.find_first_not_of(' ');
      const auto b = c.find_last_not_of(' ');
      d.comments.push_back(a == std::string::npos ? std::string() : c.substr(a, b - a + 1));
      pos = e + 3;
      continue;
    }
    const std::size_t close = xml.find('>', pos);
    if (close == std::string::npos) break;
    const std::string tag = xml.substr(pos + 1, close - pos - 1);
    pos = close + 1;
    std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (name == "FieldData" || name == "CellData" || name == "PointData" || name == "Points" || name == "Polys" ||
        name == "Verts" || name == "Lines" || name == "Strips") {
      section = name;
      continue;
    }
    if (name != "DataArray" && name != "Array") continue;
    const auto attrs = xml_attributes(tag);
    const std::string type = attrs.count("type") ? attrs.at("type") : "";
    const std::string array_name = attrs.count("Name") ? attrs.at("Name") : "";
    const int ncomp = attrs.count("NumberOfComponents") ? std::stoi(attrs.at("NumberOfComponents")) : 1;
    const std::string format = attrs.count("format") ? attrs.at("format") : "ascii";
    std::vector<double> values;
    if (type == "String") {
      const std::size_t e = xml.find("</Array>", pos);
      std::istringstream in(xml.substr(pos, e - pos));
      std::vector<std::string> strings;
      std::string current;
      int c = 0;
      while (in >> c) {
        if (c == 0) {
          strings.push_back(current);
          current.clear();
        } else {
          current += static_cast<char>(c);
        }
      }
      if (section == "FieldData") {
        if (array_name == "provenance") {
          d.comments = strings;  // the same lines as the XML comments, without escaping
        }
        d.field_strings[array_name] = strings;
      }
      continue;
    }
    if (format == "appended") {
      if (base == nullptr) fail(file, "VTP: appended array '" + array_name + "' without AppendedData");
      const std::size_t offset = std::stoull(attrs.at("offset"));
      const char* p = base + offset;
      if (p + 8 > bytes.data() + bytes.size()) fail(file, "VTP: offset of '" + array_name + "' past the end");
      const auto nbytes = get<std::uint64_t>(p);
      p += 8;
      if (p + nbytes > bytes.data() + bytes.size()) fail(file, "VTP: data of '" + array_name + "' past the end");
      const std::size_t s = vtk_type_size(file, type);
      values.resize(nbytes / s);
      for (std::size_t i = 0; i < values.size(); ++i) values[i] = vtk_value(type, p + i * s);
    } else if (format == "ascii") {
      if (tag.back() == '/') continue;
      const std::size_t e = xml.find("</DataArray>", pos);
      std::istringstream in(xml.substr(pos, e - pos));
      double x = 0.0;
      while (in >> x) values.push_back(x);
    } else {
      fail(file, "VTP: array '" + array_name + "' has format '" + format + "' (only appended raw and ascii are read)");
    }
    if (section == "Points") {
      for (std::size_t i = 0; i + 2 < values.size(); i += 3) d.vertices.emplace_back(values[i], values[i + 1], values[i + 2]);
    } else if (section == "Polys") {
      if (array_name == "connectivity") connectivity = values;
      if (array_name == "offsets") offsets = values;
    } else if (section == "CellData") {
      if (ncomp == 1) {
        d.cell_data[array_name] = values;
      } else {
        for (int c = 0; c < ncomp; ++c) {
          auto& col = d.cell_data[array_name + "_" + std::to_string(c)];
          for (std::size_t i = static_cast<std::size_t>(c); i < values.size(); i += static_cast<std::size_t>(ncomp)) {
            col.push_back(values[i]);
          }
        }
      }
    }
  }
  std::size_t start = 0;
  for (const double o : offsets) {
    const auto stop = static_cast<std::size_t>(o);
    if (stop > connectivity.size() || stop < start + 3) fail(file, "VTP: inconsistent Polys offsets");
    for (std::size_t k = start + 1; k + 1 < stop; ++k) {
      d.triangles.push_back({static_cast<int>(connectivity[start]), static_cast<int>(connectivity[k]),
                             static_cast<int>(connectivity[k + 1])});
    }
    start = stop;
  }
  return d;
}

}  // namespace

const char* mesh_format_name(MeshFormat format) {
  switch (format) {
    case MeshFormat::obj: return "obj";
    case MeshFormat::ply: return "ply";
    case MeshFormat::stl: return "stl";
    case MeshFormat::vtp: return "vtp";
  }
  return "?";
}

MeshFormat parse_mesh_format(std::string_view name) {
  std::string s(name);
  if (!s.empty() && s.front() == '.') s.erase(0, 1);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const MeshFormat f : {MeshFormat::obj, MeshFormat::ply, MeshFormat::stl, MeshFormat::vtp}) {
    if (s == mesh_format_name(f)) return f;
  }
  throw std::invalid_argument("unknown mesh format '" + std::string(name) + "' (expected obj, ply, stl or vtp)");
}

std::optional<MeshFormat> mesh_format_from_extension(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext.empty()) return std::nullopt;
  try {
    return parse_mesh_format(ext);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

void write_mesh(const std::filesystem::path& file, const ConvexMesh& mesh, MeshFormat format,
                const MeshProvenance& provenance) {
  ExportData d;
  d.vertices = &mesh.vertices;
  d.triangles = &mesh.triangles;
  d.object_name = provenance.shape_name.empty() ? std::string("mesh") : provenance.shape_name;
  d.single_axes = provenance.semi_axes;
  d.resolution = provenance.resolution;
  d.header.push_back("grainpack convex mesh (format 1), body frame: origin at the geometric centre, units m");
  d.header.push_back("shape " + d.object_name + " semi_axes (a1+,a1-,a2+,a2-,a3+,a3-) = " +
                     join_axes(provenance.semi_axes));
  d.header.push_back("resolution " + std::to_string(provenance.resolution) + " vertices requested; " +
                     std::to_string(mesh.vertices.size()) + " vertices, " + std::to_string(mesh.triangles.size()) +
                     " triangles, " +
                     (provenance.rescaled_to_volume ? "rescaled to the analytic volume" : "inscribed (vertices on the surface)"));
  for (const auto& c : provenance.comments) d.header.push_back(one_line(c));
  write_export(file, format, d);
}

int shape_code(const std::string& name, std::vector<std::string>& names) {
  const std::string canonical = canonical_shape_name(name);
  const auto& presets = shape_presets();
  for (std::size_t i = 0; i < presets.size(); ++i) {
    if (presets[i].name == canonical) return static_cast<int>(i);
  }
  const auto it = std::find(names.begin(), names.end(), canonical);
  if (it != names.end()) return static_cast<int>(presets.size() + static_cast<std::size_t>(it - names.begin()));
  names.push_back(canonical);
  return static_cast<int>(presets.size() + names.size() - 1);
}

PackingMesh make_packing_mesh(const Packing& packing, const MeshOptions& options) {
  PackingMesh out;
  const std::size_t n = packing.size();
  // A packing usually holds a few distinct shapes (presets at one or a few sizes): mesh each once.
  std::map<SemiAxes, ConvexMesh> cache;
  std::vector<const ConvexMesh*> body(n);
  std::size_t nv = 0;
  std::size_t nt = 0;
  for (std::size_t p = 0; p < n; ++p) {
    auto it = cache.find(packing.shapes[p].semi_axes());
    if (it == cache.end()) {
      it = cache.emplace(packing.shapes[p].semi_axes(), make_convex_mesh(packing.shapes[p], options)).first;
    }
    body[p] = &it->second;
    nv += it->second.vertices.size();
    nt += it->second.triangles.size();
  }
  if (nv > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("mesh export: " + std::to_string(nv) +
                                " vertices in total exceed the 32-bit index range; lower the resolution");
  }
  out.unique_shapes = cache.size();
  out.vertices.reserve(nv);
  out.triangles.reserve(nt);
  out.vertex_begin.reserve(n + 1);
  out.triangle_begin.reserve(n + 1);
  for (std::size_t p = 0; p < n; ++p) {
    const auto base = static_cast<int>(out.vertices.size());
    out.vertex_begin.push_back(out.vertices.size());
    out.triangle_begin.push_back(out.triangles.size());
    const Pose& pose = packing.poses[p];
    for (const auto& x : body[p]->vertices) out.vertices.push_back(pose.to_world(x));
    for (const auto& t : body[p]->triangles) out.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  out.vertex_begin.push_back(out.vertices.size());
  out.triangle_begin.push_back(out.triangles.size());
  return out;
}

PackingExportSummary write_packing_mesh(const std::filesystem::path& file, const Packing& packing, MeshFormat format,
                                        const PackingExportOptions& options) {
  const PackingMesh mesh = make_packing_mesh(packing, options.mesh);
  ParticleAttributes a;
  std::vector<std::string> extra_names;
  const std::size_t n = packing.size();
  a.ids = packing.ids;
  a.shape_codes.reserve(n);
  for (std::size_t p = 0; p < n; ++p) {
    a.shape_codes.push_back(shape_code(p < packing.shape_names.size() ? packing.shape_names[p] : "custom", extra_names));
    a.sizes.push_back(packing.shapes[p].max_semi_axis());
    a.equivalent_radii.push_back(packing.shapes[p].equivalent_radius());
    a.semi_axes.push_back(packing.shapes[p].semi_axes());
  }
  for (const auto& pr : shape_presets()) a.code_names.push_back(pr.name);
  a.code_names.insert(a.code_names.end(), extra_names.begin(), extra_names.end());
  a.vertex_begin = mesh.vertex_begin;
  a.triangle_begin = mesh.triangle_begin;

  ExportData d;
  d.vertices = &mesh.vertices;
  d.triangles = &mesh.triangles;
  d.particles = &a;
  d.resolution = options.mesh.vertices;
  d.header.push_back("grainpack packing mesh export (format 1), world frame: x_world = position + R(q) x_body, units m");
  d.header.push_back(std::to_string(n) + " particles, " + std::to_string(mesh.unique_shapes) +
                     " distinct shapes, resolution " + std::to_string(options.mesh.vertices) +
                     " vertices per particle, " +
                     (options.mesh.rescale_to_volume ? "rescaled to the analytic volume" : "inscribed (vertices on the surface)"));
  std::string codes = "shape codes:";
  for (std::size_t c = 0; c < a.code_names.size(); ++c) codes += " " + std::to_string(c) + "=" + a.code_names[c];
  d.header.push_back(codes);
  d.header.push_back(
      "per-particle attributes: id, shape (code), size = major semi-length [m], equivalent_radius [m], "
      "semi_axes (a1+,a1-,a2+,a2-,a3+,a3-) [m]");
  for (const auto& c : options.comments) d.header.push_back(one_line(c));
  write_export(file, format, d);
  return {n, mesh.vertices.size(), mesh.triangles.size(), mesh.unique_shapes};
}

MeshFileData read_mesh_file(const std::filesystem::path& file) {
  const auto format = mesh_format_from_extension(file);
  if (!format) fail(file, "unknown mesh extension (expected .obj, .ply, .stl or .vtp)");
  const std::string bytes = read_all(file);
  switch (*format) {
    case MeshFormat::obj: return read_obj(file, bytes);
    case MeshFormat::ply: return read_ply(file, bytes);
    case MeshFormat::stl: return read_stl(file, bytes);
    case MeshFormat::vtp: return read_vtp(file, bytes);
  }
  fail(file, "unreachable");
}

}  // namespace grainpack
