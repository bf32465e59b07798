#pragma once
/// @file
/// contacts.csv of a DEM packing: one row per active contact of a state, with the pair ids, the
/// contact point, the normal, the overlap and the normal and tangential forces — the input of
/// force chains and fabric (`grainpack analyze --contacts`, metrics/force_chains.hpp).

#include "grainpack/dem/simulation.hpp"

#include <string>
#include <vector>

namespace grainpack {

/// The CSV text: '#' comment lines, then the header
/// id_a,id_b,wall,x,y,z,nx,ny,nz,overlap,normal_force,ft_x,ft_y,ft_z and one row per contact,
/// 17 significant digits. Wall contacts have id_b = -1 - wall.
std::string format_contacts_csv(const std::vector<ContactRecord>& contacts);

}  // namespace grainpack
