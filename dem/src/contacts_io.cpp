#include "grainpack/dem/contacts_io.hpp"

#include <cstdio>

namespace grainpack {

std::string format_contacts_csv(const std::vector<ContactRecord>& contacts) {
  std::string out;
  out.reserve(contacts.size() * 200 + 256);
  out += "# grainpack DEM contacts: one row per active contact of the settled state.\n";
  out += "# id_b < 0 is a wall (wall = its index: 0 floor, then x-, x+, y-, y+ or the cylinder).\n";
  out += "# normal from a to b; normal_force >= 0 N (repulsive); tangential force on b, N; overlap m.\n";
  out += "id_a,id_b,wall,x,y,z,nx,ny,nz,overlap,normal_force,ft_x,ft_y,ft_z\n";
  char buf[512];
  for (const auto& c : contacts) {
    std::snprintf(buf, sizeof buf, "%lld,%lld,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                  static_cast<long long>(c.id_a), static_cast<long long>(c.id_b), c.wall, c.point.x(), c.point.y(),
                  c.point.z(), c.normal.x(), c.normal.y(), c.normal.z(), c.overlap, c.normal_force,
                  c.tangential_force.x(), c.tangential_force.y(), c.tangential_force.z());
    out += buf;
  }
  return out;
}

}  // namespace grainpack
