#pragma once
/// @file
/// Scene files of the Monte Carlo packer (JSON, docs/scenes-mc.md). Strict: an unknown key, a wrong
/// type or an out-of-range value is a ConfigError naming the file and the key path.
///
///   {"name": "...",
///    "assembly": {AssemblySpec keys, see assembly.hpp} | "assembly_file": "DIR or packing.csv",
///    "mc": {"seed", "threads", "phi0", "boundary", "tolerance", "max_sweeps", "max_seconds",
///           "mass_split", "combine", "rotation", "relaxation",
///           "growth": {"rate", "window", "stall_fraction"},
///           "verlet_margin", "contact_tolerance", "warm_start", "progress_interval"}}

#include "grainpack/geometry/assembly.hpp"
#include "grainpack/packing/mc.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>

namespace grainpack {

struct McScene {
  std::string name = "mc-default";
  AssemblySpec assembly;                                ///< ignored when assembly_file is set
  std::optional<std::filesystem::path> assembly_file;  ///< relative paths are relative to the scene file
  McOptions options;
};

/// The built-in scene: 500 log-normal spheres (r0 = 1 m, sigma = 0.25 on [0.2, 2.5] m), periodic,
/// the spec's defaults; packs in about a second.
McScene default_mc_scene();
/// Parses a scene object; `source` names the file in messages. Throws ConfigError.
McScene mc_scene_from_json(const nlohmann::json& j, const std::string& source,
                           const std::filesystem::path& base_directory = {});
McScene read_mc_scene(const std::filesystem::path& file);
/// The scene as JSON (every key, for meta.json); mc_scene_from_json reads it back.
nlohmann::json mc_scene_to_json(const McScene& scene);
/// The McOptions as JSON (the "mc" object).
nlohmann::json mc_options_to_json(const McOptions& o);

/// The particles of the scene: make_assembly(assembly) or read_packing(assembly_file).
Packing load_mc_assembly(const McScene& scene);

}  // namespace grainpack
