// The packing renderer: projected sizes against closed form, occlusion, and a PNG that decodes
// back to the same pixels (chunk CRCs and Adler-32 checked with independent bitwise code).
#include "grainpack/geometry/render.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

using namespace grainpack;

namespace {

std::size_t count_non_white(const RgbImage& image) {
  std::size_t n = 0;
  for (std::size_t p = 0; p < image.rgb.size(); p += 3)
    if (image.rgb[p] != 255 || image.rgb[p + 1] != 255 || image.rgb[p + 2] != 255) ++n;
  return n;
}

// Bitwise CRC-32 (no table): independent of the table-driven code under test.
std::uint32_t bitwise_crc32(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char ch : bytes) {
    crc ^= ch;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::uint32_t be32(const std::string& s, std::size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

Packing one_sphere(double r) {
  Packing p;
  p.add(0, "sphere", PolyEllipsoid::sphere(r), Pose());
  return p;
}

}  // namespace

TEST(Render, SphereSilhouetteAreaMatchesTheProjectedDisk) {
  RenderOptions options;
  options.width = options.height = 400;
  options.margin = 0.25;  // the unit sphere's diameter spans half the image: 100 px per metre
  options.mesh_vertices = 2562;
  options.view_direction = -Eigen::Vector3d::UnitZ();
  options.up = Eigen::Vector3d::UnitY();
  const RgbImage image = render_packing(one_sphere(1.0), options);
  const double expected = 3.14159265358979 * 100.0 * 100.0;
  // 1 %: the inscribed mesh loses ~0.1 % of the disk area at 2562 vertices and pixel quantisation
  // along the rim adds ~0.3 %; a wrong scale or missing triangles would be off by far more.
  EXPECT_NEAR(count_non_white(image) / expected, 1.0, 0.01);
}

TEST(Render, NearerParticleHidesTheFartherOne) {
  Packing p;
  p.add(0, "sphere", PolyEllipsoid::sphere(1.0), Pose(Eigen::Vector3d(0, 0, 5), Eigen::Quaterniond::Identity()));
  p.add(1, "sphere", PolyEllipsoid::sphere(2.0), Pose(Eigen::Vector3d(0, 0, 0), Eigen::Quaterniond::Identity()));
  RenderOptions options;
  options.width = options.height = 101;
  options.view_direction = -Eigen::Vector3d::UnitZ();  // looking down: particle 0 is in front
  options.up = Eigen::Vector3d::UnitY();
  options.colour_by = RenderOptions::ColourBy::id;  // id 0 blue, id 1 orange
  const RgbImage image = render_packing(p, options);
  const std::size_t centre = 3 * (50 * 101 + 50);
  EXPECT_GT(image.rgb[centre + 2], image.rgb[centre]) << "centre pixel should be the blue front sphere";
  const std::size_t rim = 3 * (50 * 101 + 50 + 35);  // inside the big sphere only
  EXPECT_GT(image.rgb[rim], image.rgb[rim + 2]) << "off-centre pixel should be the orange back sphere";
}

TEST(Render, PngDecodesToTheSamePixels) {
  RgbImage image;
  image.width = 300;  // 300 * 3 + 1 bytes per row, 250 rows: several 64 KiB stored blocks
  image.height = 250;
  image.rgb.resize(300 * 250 * 3);
  for (std::size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = static_cast<std::uint8_t>((i * 7919u) % 251u);
  const auto path = std::filesystem::temp_directory_path() / "grainpack_test_render.png";
  write_png(path, image);
  std::ifstream in(path, std::ios::binary);
  const std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);

  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n"));
  std::string idat;
  std::size_t at = 8;
  bool saw_end = false;
  while (at + 12 <= png.size()) {
    const std::uint32_t len = be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    const std::string body = png.substr(at + 4, 4 + len);
    EXPECT_EQ(be32(png, at + 8 + len), bitwise_crc32(body)) << "CRC of chunk " << type;
    if (type == "IHDR") {
      EXPECT_EQ(be32(png, at + 8), 300u);
      EXPECT_EQ(be32(png, at + 12), 250u);
    }
    if (type == "IDAT") idat += png.substr(at + 8, len);
    if (type == "IEND") saw_end = true;
    at += 12 + len;
  }
  ASSERT_TRUE(saw_end);
  // Inflate the stored blocks.
  ASSERT_GE(idat.size(), 6u);
  std::string raw;
  std::size_t pos = 2;
  for (;;) {
    const bool last = idat[pos] & 1;
    ASSERT_EQ((idat[pos] >> 1) & 3, 0) << "only stored blocks are expected";
    const std::size_t len = std::uint8_t(idat[pos + 1]) | (std::uint8_t(idat[pos + 2]) << 8);
    const std::size_t nlen = std::uint8_t(idat[pos + 3]) | (std::uint8_t(idat[pos + 4]) << 8);
    ASSERT_EQ(len ^ 0xFFFFu, nlen);
    raw += idat.substr(pos + 5, len);
    pos += 5 + len;
    if (last) break;
  }
  std::uint32_t a = 1, b = 0;
  for (unsigned char ch : raw) {
    a = (a + ch) % 65521u;
    b = (b + a) % 65521u;
  }
  EXPECT_EQ(be32(idat, pos), (b << 16) | a) << "Adler-32";
  ASSERT_EQ(raw.size(), 250u * (300u * 3u + 1u));
  for (int y = 0; y < 250; ++y) {
    ASSERT_EQ(raw[y * 901], '\0') << "filter byte of row " << y;
    ASSERT_EQ(0, std::memcmp(raw.data() + y * 901 + 1, image.rgb.data() + y * 900, 900)) << "row " << y;
  }
}

TEST(Render, RejectsAnEmptyImage) {
  RenderOptions options;
  options.width = 0;
  EXPECT_THROW(render_packing(one_sphere(1.0), options), std::invalid_argument);
}
