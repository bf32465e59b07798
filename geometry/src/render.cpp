#include "grainpack/geometry/render.hpp"

#include "grainpack/geometry/convex_mesh.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

namespace grainpack {
namespace {

// A perceptually ordered colour map (samples of a viridis-like ramp), t in [0, 1].
Eigen::Vector3d ramp(double t) {
  static const std::array<Eigen::Vector3d, 6> stops = {
      Eigen::Vector3d(0.267, 0.005, 0.329), Eigen::Vector3d(0.253, 0.265, 0.530), Eigen::Vector3d(0.164, 0.471, 0.558),
      Eigen::Vector3d(0.135, 0.659, 0.518), Eigen::Vector3d(0.478, 0.821, 0.318), Eigen::Vector3d(0.993, 0.906, 0.144)};
  t = std::clamp(t, 0.0, 1.0) * (stops.size() - 1);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(t), stops.size() - 2);
  const double f = t - static_cast<double>(k);
  return (1.0 - f) * stops[k] + f * stops[k + 1];
}

Eigen::Vector3d categorical(std::size_t k) {
  static const std::array<Eigen::Vector3d, 8> palette = {
      Eigen::Vector3d(0.122, 0.467, 0.706), Eigen::Vector3d(1.000, 0.498, 0.055), Eigen::Vector3d(0.173, 0.627, 0.173),
      Eigen::Vector3d(0.839, 0.153, 0.157), Eigen::Vector3d(0.580, 0.404, 0.741), Eigen::Vector3d(0.549, 0.337, 0.294),
      Eigen::Vector3d(0.890, 0.467, 0.761), Eigen::Vector3d(0.498, 0.498, 0.498)};
  return palette[k % palette.size()];
}

// Meshes scale linearly with the major semi-length, so one unit mesh per distinct ratio set serves
// every particle of that shape (an assembly has one ratio set and N sizes).
const ConvexMesh& unit_mesh(std::map<SemiAxes, ConvexMesh>& cache, const PolyEllipsoid& shape, int vertices) {
  SemiAxes ratios = shape.semi_axes();
  for (double& a : ratios) a /= shape.max_semi_axis();
  auto it = cache.find(ratios);
  if (it == cache.end()) {
    MeshOptions options;
    options.vertices = vertices;
    options.check_convexity = false;  // rendering only; the mesh tests check convexity
    it = cache.emplace(ratios, make_convex_mesh(PolyEllipsoid(ratios), options)).first;
  }
  return it->second;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xFFu));
}

void put_chunk(std::string& out, const char type[4], const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  out += body;
  put_u32(out, crc32(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()));
}

}  // namespace

RgbImage render_packing(const Packing& packing, const RenderOptions& options) {
  if (options.width <= 0 || options.height <= 0)
    throw std::invalid_argument("render: image size must be positive, got " + std::to_string(options.width) + "x" +
                                std::to_string(options.height));
  RgbImage image;
  image.width = options.width;
  image.height = options.height;
  image.rgb.assign(static_cast<std::size_t>(image.width) * image.height * 3, 255);
  if (packing.size() == 0) return image;

  const Eigen::Vector3d forward = options.view_direction.normalized();
  const Eigen::Vector3d right = forward.cross(options.up).normalized();
  const Eigen::Vector3d camera_up = right.cross(forward);
  const Eigen::Vector3d light = (-forward + 0.6 * camera_up + 0.3 * right).normalized();

  // Fit the view to the particles' bounding spheres.
  double u_min = std::numeric_limits<double>::max(), u_max = -u_min, v_min = u_min, v_max = -u_min;
  double r_min = u_min, r_max = 0.0;
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const Eigen::Vector3d c = packing.poses[i].position;
    const double r = packing.shapes[i].bounding_radius();
    u_min = std::min(u_min, right.dot(c) - r);
    u_max = std::max(u_max, right.dot(c) + r);
    v_min = std::min(v_min, camera_up.dot(c) - r);
    v_max = std::max(v_max, camera_up.dot(c) + r);
    r_min = std::min(r_min, packing.shapes[i].max_semi_axis());
    r_max = std::max(r_max, packing.shapes[i].max_semi_axis());
  }
  const double usable = 1.0 - 2.0 * options.margin;
  const double scale = std::min(usable * image.width / (u_max - u_min), usable * image.height / (v_max - v_min));
  const double u_mid = 0.5 * (u_min + u_max), v_mid = 0.5 * (v_min + v_max);

  std::vector<double> depth(static_cast<std::size_t>(image.width) * image.height, std::numeric_limits<double>::max());
  std::map<SemiAxes, ConvexMesh> meshes;
  std::map<std::string, std::size_t> shape_codes;
  std::vector<Eigen::Vector3d> screen;

  for (std::size_t i = 0; i < packing.size(); ++i) {
    const PolyEllipsoid& shape = packing.shapes[i];
    const ConvexMesh& mesh = unit_mesh(meshes, shape, options.mesh_vertices);
    Eigen::Vector3d colour;
    switch (options.colour_by) {
      case RenderOptions::ColourBy::size:
        colour = ramp(r_max > r_min ? (shape.max_semi_axis() - r_min) / (r_max - r_min) : 0.5);
        break;
      case RenderOptions::ColourBy::shape:
        colour = categorical(shape_codes.emplace(packing.shape_names[i], shape_codes.size()).first->second);
        break;
      case RenderOptions::ColourBy::id:
        colour = categorical(static_cast<std::size_t>(packing.ids[i]));
        break;
    }
    const double size = shape.max_semi_axis();
    screen.resize(mesh.vertices.size());
    std::vector<Eigen::Vector3d> world(mesh.vertices.size());
    for (std::size_t k = 0; k < mesh.vertices.size(); ++k) {
      world[k] = packing.poses[i].to_world(size * mesh.vertices[k]);
      screen[k] = {(right.dot(world[k]) - u_mid) * scale + 0.5 * image.width,
                   0.5 * image.height - (camera_up.dot(world[k]) - v_mid) * scale, forward.dot(world[k])};
    }
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d n = (world[t[1]] - world[t[0]]).cross(world[t[2]] - world[t[0]]);
      if (n.dot(forward) >= 0.0) continue;  // back face of a closed convex mesh
      const double shade = 0.25 + 0.75 * std::max(0.0, n.normalized().dot(light));
      const Eigen::Vector3d& a = screen[t[0]];
      const Eigen::Vector3d& b = screen[t[1]];
      const Eigen::Vector3d& c = screen[t[2]];
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      if (area == 0.0) continue;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
      const int x1 = std::min(image.width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
      const int y1 = std::min(image.height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const double px = x + 0.5, py = y + 0.5;  // pixel centre
          const double w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
          const double w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
          const double w2 = 1.0 - w0 - w1;
          if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
          const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
          const std::size_t p = static_cast<std::size_t>(y) * image.width + x;
          if (z >= depth[p]) continue;
          depth[p] = z;
          for (int ch = 0; ch < 3; ++ch)
            image.rgb[3 * p + ch] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(shade * colour[ch], 0.0, 1.0)));
        }
      }
    }
  }
  return image;
}

void write_png(const std::filesystem::path& file, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::invalid_argument("write_png: image buffer does not match its size");
  // Raw scanlines, each prefixed with filter type 0 (none).
  std::string raw;
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  raw.reserve((row + 1) * image.height);
  for (int y = 0; y < image.height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(image.rgb.data()) + y * row, row);
  }
  // zlib stream of stored (uncompressed) deflate blocks, at most 65535 bytes each.
  std::string z = {'\x78', '\x01'};
  std::uint32_t s1 = 1, s2 = 0;  // Adler-32
  for (unsigned char ch : raw) {
    s1 = (s1 + ch) % 65521u;
    s2 = (s2 + s1) % 65521u;
  }
  for (std::size_t pos = 0; pos < raw.size() || pos == 0; pos += 65535) {
    const std::size_t len = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + len >= raw.size();
    z.push_back(last ? '\x01' : '\x00');
    z.push_back(static_cast<char>(len & 0xFF));
    z.push_back(static_cast<char>(len >> 8));
    z.push_back(static_cast<char>(~len & 0xFF));
    z.push_back(static_cast<char>((~len >> 8) & 0xFF));
    z.append(raw, pos, len);
    if (last) break;
  }
  put_u32(z, (s2 << 16) | s1);

  std::string png = "\x89PNG\r\n\x1a\n";
  std::string header;
  put_u32(header, static_cast<std::uint32_t>(image.width));
  put_u32(header, static_cast<std::uint32_t>(image.height));
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, deflate, no filter, no interlace
  put_chunk(png, "IHDR", header);
  put_chunk(png, "IDAT", z);
  put_chunk(png, "IEND", "");
  write_file_atomically(file, png);
}

}  // namespace grainpack
