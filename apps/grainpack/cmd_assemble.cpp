// grainpack assemble: N particles of one shape with sizes from a distribution (spec §2.3), written
// as a packing file without poses (DIR/packing.csv + DIR/meta.json, method "assembly") so that the
// Monte Carlo packer and the DEM deposition read the very same particles. Optionally the size
// histogram against the analytic pdf as SVG (spec Fig. 3).
#include "cli_util.hpp"
#include "commands.hpp"

#include "grainpack/geometry/assembly.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace grainpack::cli {
namespace {

struct AssembleArgs {
  std::string shape;
  std::size_t count = 0;
  std::uint64_t seed = 0;
  std::string distribution = "lognormal";
  double r0 = 1.0, sigma = 0.25, r_min = 0.2, r_max = 2.5;
  double radius = 0.0;
  std::string values, weights;
  std::string output;
  std::string histogram;
  int bins = 40;
  // Which options were given (to reject ones that do not apply to the chosen distribution).
  CLI::App* cmd = nullptr;
};

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != field.size())
      throw UsageError(option + ": '" + field + "' is not a number (expected a comma-separated list like 0.5,1,2)");
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(option + ": expected a comma-separated list of numbers");
  return out;
}

// Digits only, value >= min: checked on the text, so that "-3" is an error instead of wrapping
// around in an unsigned target.
CLI::Validator unsigned_integer(unsigned long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        if (!digits) return "expected a non-negative integer, got '" + text + "'";
        errno = 0;
        const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
        if (errno == ERANGE) return "'" + text + "' is too large";
        if (v < min) return "expected an integer >= " + std::to_string(min) + ", got " + text;
        return {};
      },
      min > 0 ? "INT>=" + std::to_string(min) : "UINT");
}

bool given(const AssembleArgs& a, const char* option) { return a.cmd->count(option) > 0; }

void reject_unless(const AssembleArgs& a, std::initializer_list<const char*> options, const std::string& kind) {
  for (const char* o : options)
    if (given(a, o)) throw UsageError(std::string(o) + " does not apply to --distribution " + kind);
}

SizeDistribution size_distribution_from(const AssembleArgs& a) {
  SizeDistribution d;
  if (a.distribution == "lognormal") {
    reject_unless(a, {"--radius", "--values", "--weights"}, a.distribution);
    d.kind = SizeDistribution::Kind::truncated_lognormal;
    d.r0 = a.r0;
    d.sigma = a.sigma;
    d.r_min = a.r_min;
    d.r_max = a.r_max;
  } else if (a.distribution == "constant") {
    reject_unless(a, {"--r0", "--sigma", "--rmin", "--rmax", "--values", "--weights"}, a.distribution);
    if (!given(a, "--radius")) throw UsageError("--distribution constant needs --radius R (m)");
    d.kind = SizeDistribution::Kind::constant;
    d.constant = a.radius;
  } else if (a.distribution == "uniform") {
    reject_unless(a, {"--r0", "--sigma", "--radius", "--values", "--weights"}, a.distribution);
    d.kind = SizeDistribution::Kind::uniform;
    d.r_min = a.r_min;
    d.r_max = a.r_max;
  } else if (a.distribution == "list") {
    reject_unless(a, {"--r0", "--sigma", "--rmin", "--rmax", "--radius"}, a.distribution);
    if (!given(a, "--values")) throw UsageError("--distribution list needs --values r1,r2,... (m)");
    d.kind = SizeDistribution::Kind::discrete;
    d.values = parse_list(a.values, "--values");
    if (given(a, "--weights")) d.weights = parse_list(a.weights, "--weights");
  } else {
    throw UsageError("--distribution: expected lognormal, constant, uniform or list, got '" + a.distribution + "'");
  }
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return d;
}

void run_assemble(const AssembleArgs& a) {
  AssemblySpec spec;
  const ShapeArgument shape = parse_shape_argument(a.shape, 1.0);  // ratios: size 1 = fractions of r
  spec.shape_name = shape.name;
  spec.shape_ratios = shape.shape.semi_axes();
  if (a.count == 0) throw UsageError("--count: expected a positive number of particles, got 0");
  // ~300 bytes per particle in memory: 10^9 particles is already ~300 GB.
  if (a.count > 1000000000ull) throw UsageError("--count: at most 10^9 particles, got " + std::to_string(a.count));
  spec.count = a.count;
  spec.seed = a.seed;
  spec.sizes = size_distribution_from(a);
  if (!a.histogram.empty()) {
    require_extension(a.histogram, {".svg"}, "--histogram");
    require_output_directory(a.histogram, "--histogram");
    if (a.bins < 1 || a.bins > 10000) throw UsageError("--bins: expected 1..10000, got " + std::to_string(a.bins));
  }
  if (std::filesystem::exists(a.output) && !std::filesystem::is_directory(a.output))
    throw UsageError("--output: '" + a.output + "' exists and is not a directory");
  try {
    spec.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  const Packing assembly = make_assembly(spec);
  nlohmann::json meta = assembly_meta(spec, assembly);
  std::ostringstream cmdline;
  cmdline << "grainpack assemble --shape " << a.shape << " --count " << a.count << " --seed " << a.seed
          << " --distribution " << a.distribution << " --output " << a.output;
  meta["command"] = cmdline.str();
  write_packing(a.output, assembly, meta);

  const std::vector<double> r = major_semi_lengths(assembly);
  const auto& sizes = meta["sizes"];
  std::cout << "wrote " << (std::filesystem::path(a.output) / "packing.csv").string() << " and meta.json: "
            << assembly.size() << " " << spec.shape_name << " particles, r in [" << sizes["sampled_min"].get<double>()
            << ", " << sizes["sampled_max"].get<double>() << "] m, mean " << sizes["sampled_mean"].get<double>()
            << " m (analytic " << sizes["analytic_mean"].get<double>() << "), solid volume "
            << sizes["solid_volume"].get<double>() << " m^3\n";
  if (spec.sizes.kind == SizeDistribution::Kind::truncated_lognormal ||
      spec.sizes.kind == SizeDistribution::Kind::uniform) {
    const double ks = std::sqrt(static_cast<double>(r.size())) * kolmogorov_smirnov_statistic(spec.sizes, r);
    std::printf("Kolmogorov-Smirnov against %s: sqrt(N) D = %.4f (%s at alpha = 0.01, critical %.4f)\n",
                spec.sizes.describe().c_str(), ks, ks < kolmogorov_critical_value_001 ? "accepted" : "rejected",
                kolmogorov_critical_value_001);
  }
  if (!a.histogram.empty()) {
    size_histogram_plot(spec.sizes, r, a.bins, "Particle size distribution (spec Fig. 3)",
                        spec.shape_name + ", seed " + std::to_string(spec.seed))
        .write(a.histogram);
    std::cout << "wrote " << a.histogram << "\n";
  }
}

}  // namespace

void register_assemble_command(CLI::App& app) {
  auto args = std::make_shared<AssembleArgs>();
  CLI::App* cmd = app.add_subcommand(
      "assemble",
      "Draw N particles of one shape with sizes from a distribution and write them as a packing file without poses "
      "(DIR/packing.csv + DIR/meta.json), the common input of 'pack mc' and 'pack dem'");
  args->cmd = cmd;
  cmd->add_option("--shape", args->shape,
                  "preset (sphere, prolate, oblate, carrot, half-dome) or six ratios a1+,a1-,a2+,a2-,a3+,a3- "
                  "(scaled so the largest is 1; the major semi-length is the sampled r)")
      ->required();
  // The validators run on the text before conversion: without them "-3" would wrap around to
  // 2^64 - 3 in the unsigned targets.
  cmd->add_option("--count", args->count, "number of particles N")->required()->check(unsigned_integer(1));
  cmd->add_option("--seed", args->seed, "seed of the size sampler (std::mt19937_64); same seed, same particles")
      ->required()
      ->check(unsigned_integer(0));
  cmd->add_option("--distribution", args->distribution,
                  "size distribution of the major semi-length r: lognormal (Eq. 8, truncated), constant, uniform, "
                  "list")
      ->capture_default_str();
  cmd->add_option("--r0", args->r0, "lognormal: median r0 = exp(mean of ln r), m")->capture_default_str();
  cmd->add_option("--sigma", args->sigma, "lognormal: standard deviation of ln r")->capture_default_str();
  cmd->add_option("--rmin", args->r_min, "lognormal/uniform: smallest r, m")->capture_default_str();
  cmd->add_option("--rmax", args->r_max, "lognormal/uniform: largest r, m")->capture_default_str();
  cmd->add_option("--radius", args->radius, "constant: r, m");
  cmd->add_option("--values", args->values, "list: radii r1,r2,... (m)");
  cmd->add_option("--weights", args->weights, "list: relative weights w1,w2,... (default equal)");
  cmd->add_option("--output", args->output, "output directory (created if missing)")->required();
  cmd->add_option("--histogram", args->histogram, "also write the size histogram against the analytic pdf (.svg)");
  cmd->add_option("--bins", args->bins, "histogram bins")->capture_default_str();
  cmd->callback([args] { run_assemble(*args); });
}

}  // namespace grainpack::cli
