// grainpack validate-contacts: the contact validation suite a user can run on any two shapes:
// N random relative poses across the hard regimes, every method against the analytic answer and
// the exact construction (see docs/contact-methods.md), as a table or JSON.
#include "cli_util.hpp"
#include "commands.hpp"

#include "grainpack/geometry/contact_validation.hpp"

#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace grainpack::cli {
namespace {

struct ValidateArgs {
  std::vector<std::string> shapes;
  std::vector<double> sizes;
  int pairs = 1000;
  std::uint64_t seed = 1;
  bool json = false;
  int mesh_vertices = 1024;
  double tolerance = 1e-12;
  double libccd_tolerance = 1e-10;
  double fcl_tolerance = 1e-6;
  std::vector<std::string> regimes;
};

void run_validate(const ValidateArgs& a) {
  if (a.shapes.empty() || a.shapes.size() > 2)
    throw UsageError("--shape: give one shape (used for both) or two (A and B), got " + std::to_string(a.shapes.size()));
  if (a.sizes.size() > 2) throw UsageError("--size: give at most two sizes (A and B)");
  if (a.pairs < 1) throw UsageError("--pairs: expected a positive number of pairs, got " + std::to_string(a.pairs));
  require_mesh_resolution(a.mesh_vertices, "--mesh-vertices");
  require_positive(a.tolerance, "--tolerance");
  require_positive(a.libccd_tolerance, "--libccd-tolerance");
  require_positive(a.fcl_tolerance, "--fcl-tolerance");
  const double size_a = a.sizes.empty() ? 1.0 : a.sizes[0];
  const double size_b = a.sizes.size() < 2 ? size_a : a.sizes[1];
  const ShapeArgument sa = parse_shape_argument(a.shapes[0], size_a, "--shape");
  const ShapeArgument sb = parse_shape_argument(a.shapes.size() == 2 ? a.shapes[1] : a.shapes[0], size_b, "--shape");

  std::vector<ContactRegime> regimes;
  for (const auto& name : a.regimes) {
    ContactRegime r{};
    if (!parse_contact_regime(name, r)) {
      std::string valid;
      for (ContactRegime x : all_contact_regimes()) valid += std::string(valid.empty() ? "" : ", ") + to_string(x);
      throw UsageError("--regime: unknown regime '" + name + "', expected one of " + valid);
    }
    regimes.push_back(r);
  }
  if (regimes.empty()) regimes = all_contact_regimes();
  const auto cases = make_validation_cases(sa.shape, sb.shape, a.pairs, a.seed, regimes);
  ValidationOptions opt;
  opt.contact.relative_tolerance = a.tolerance;
  opt.contact.libccd_relative_tolerance = a.libccd_tolerance;
  opt.contact.fcl_relative_tolerance = a.fcl_tolerance;
  opt.contact.fcl_mesh_vertices = a.mesh_vertices;
  ValidationReport report = validate_contacts(cases, opt);
  report.seed = a.seed;
  if (a.json) {
    nlohmann::json j = to_json(report);
    j["shape_a_name"] = sa.name;
    j["shape_b_name"] = sb.name;
    j["options"] = {{"relative_tolerance", a.tolerance},
                    {"libccd_relative_tolerance", a.libccd_tolerance},
                    {"fcl_relative_tolerance", a.fcl_tolerance},
                    {"fcl_mesh_vertices", a.mesh_vertices}};
    nlohmann::json names = nlohmann::json::array();
    for (ContactRegime r : regimes) names.push_back(to_string(r));
    j["options"]["regimes"] = names;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "A = " << sa.name << ", B = " << sb.name << "\n" << format_table(report);
    std::cout << "\nvs exact: only the cases whose answer the Minkowski construction guarantees; fail = status failed;"
                 " sign = opposite sign where |P_ref| > 1e-6 L; nc = not converged\n";
    std::cout << "per regime: the same statistics over the cases of each regime (cycled through in the order of"
                 " --regime, default all); L, sign and nc as above\n";
  }
}

}  // namespace

void register_validate_contacts_command(CLI::App& app) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate-contacts",
      "Cross-validate every contact method against the analytic and exact answers on random hard-regime poses");
  cmd->add_option("--shape", args->shapes,
                  "shape A, then shape B (once: both): preset (sphere, prolate, oblate, carrot, half-dome) or six "
                  "ratios a1+,a1-,a2+,a2-,a3+,a3-")
      ->required();
  cmd->add_option("--size", args->sizes, "major semi-length of A, then of B, in metres (default 1; once: both)");
  cmd->add_option("--pairs", args->pairs, "number of random relative poses N")->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed")->capture_default_str();
  cmd->add_flag("--json", args->json, "print JSON instead of a table");
  cmd->add_option("--mesh-vertices", args->mesh_vertices, "FCL mesh vertices per shape")->capture_default_str();
  cmd->add_option("--tolerance", args->tolerance, "analytic relative tolerance")->capture_default_str();
  cmd->add_option("--libccd-tolerance", args->libccd_tolerance, "libccd EPA/MPR tolerance, relative to L")
      ->capture_default_str();
  cmd->add_option("--regime", args->regimes,
                  "restrict the poses to these regimes (repeat; default all): grazing_overlap, grazing_separated, "
                  "shallow, moderate, deep, separated, near_coincident, seam, flat_on_flat");
  cmd->add_option("--fcl-tolerance", args->fcl_tolerance, "FCL distance tolerance, relative to L (clamped >= 1e-6)")
      ->capture_default_str();
  cmd->callback([args] { run_validate(*args); });
}

}  // namespace grainpack::cli
