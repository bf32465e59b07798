#pragma once
/// @file
/// The packing interchange format: DIR/packing.csv + DIR/meta.json.
///
/// packing.csv: comment lines starting with '#' (format version, units, free text), then one
/// header line with at least
///   id,shape,a1_pos,a1_neg,a2_pos,a2_neg,a3_pos,a3_neg,x,y,z,qw,qx,qy,qz
/// (extra columns are allowed and ignored by readers that do not know them), then one row per
/// particle. x,y,z is the world position of the origin of the six semi-axes (geometric centre);
/// the unit quaternion rotates body to world. Numbers are written with 17 significant digits so
/// that a round trip is exact. meta.json beside it holds the domain, method, seed and parameters.
///
/// Readers reject malformed input with PackingFileError("file:line:column: what was expected").
/// Writers write to a temporary file in the same directory and rename it into place, so a failed
/// or interrupted write never leaves a half-written file.

#include "grainpack/geometry/packing.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace grainpack {

struct PackingFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads packing.csv. The domain is left unbounded (it lives in meta.json).
Packing read_packing_csv(const std::filesystem::path& file);
/// Writes packing.csv atomically; `comments` become extra '#' lines after the format lines.
void write_packing_csv(const std::filesystem::path& file, const Packing& packing,
                       const std::vector<std::string>& comments = {});

/// Domain <-> JSON ({"kind": "periodic_box", "lower": [..], "upper": [..], ...}).
nlohmann::json domain_to_json(const Domain& domain);
Domain domain_from_json(const nlohmann::json& j, const std::string& where);

/// Reads DIR/packing.csv and, if present, DIR/meta.json (domain). `path` may be the directory or
/// the csv file itself; meta.json is looked up beside the csv.
Packing read_packing(const std::filesystem::path& path, nlohmann::json* meta = nullptr);
/// Writes DIR/packing.csv and DIR/meta.json (meta gets "domain" and "format" added), atomically each.
void write_packing(const std::filesystem::path& directory, const Packing& packing, nlohmann::json meta);

/// Atomic text write: temp file in the same directory + rename. Throws std::runtime_error.
void write_file_atomically(const std::filesystem::path& file, const std::string& contents);

}  // namespace grainpack
