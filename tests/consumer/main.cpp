// Uses the installed library: a carrot's closed-form volume and centroid.
#include <grainpack/geometry/poly_ellipsoid.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const grainpack::PolyEllipsoid carrot = grainpack::make_preset_shape("carrot", 2.0);
  const double pi = 3.14159265358979323846;
  const double expected_volume = pi / 6.0 * (2.0 + 0.8) * 1.6 * 1.6;
  const double expected_centroid = 0.375 * (2.0 - 0.8);
  const bool ok = std::abs(carrot.volume() - expected_volume) < 1e-12 * expected_volume &&
                  std::abs(carrot.centroid().x() - expected_centroid) < 1e-12;
  std::printf("consumer: carrot volume %.15g (expected %.15g) %s\n", carrot.volume(), expected_volume, ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
