// Particle assemblies (spec §2.3): N particles of one shape, major semi-length r drawn from a size
// distribution with a fixed seed. The same assembly file feeds the Monte Carlo packer and the DEM
// deposition, which is what makes the spec's comparison "same particles, two generators" hold.
#include "grainpack/geometry/assembly.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace grainpack {
namespace {

using Kind = SizeDistribution::Kind;

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

std::string full(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

void check_keys(const nlohmann::json& j, const std::string& where, std::initializer_list<const char*> allowed) {
  for (const auto& item : j.items())
    if (std::find_if(allowed.begin(), allowed.end(), [&](const char* k) { return item.key() == k; }) == allowed.end()) {
      std::string list;
      for (const char* k : allowed) list += (list.empty() ? "" : ", ") + std::string(k);
      bad(where + "." + item.key(), "unknown key (expected one of " + list + ")");
    }
}

double number_at(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto& v = j.at(key);
  if (!v.is_number()) bad(where + "." + key, "expected a number, got " + v.dump());
  return v.get<double>();
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::truncated_lognormal: return "truncated_lognormal";
    case Kind::constant: return "constant";
    case Kind::uniform: return "uniform";
    case Kind::discrete: return "discrete";
  }
  return "truncated_lognormal";
}

// Token rules of the packing file (packing_io.cpp): the name is written unquoted into packing.csv.
bool valid_token(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return c != ',' && c != '"' && c != '#' && c != ' ' && c != '\t' && static_cast<unsigned char>(c) > 0x20;
  });
}

}  // namespace

void AssemblySpec::validate() const {
  if (!valid_token(shape_name))
    bad("assembly", "shape_name '" + shape_name + "' must be a non-empty token without blanks, commas, quotes or '#'");
  static constexpr const char* axis_names[6] = {"a1+", "a1-", "a2+", "a2-", "a3+", "a3-"};
  double largest = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double a = shape_ratios[k];
    if (!std::isfinite(a) || !(a > 0.0))
      bad("assembly", std::string("shape_ratios ") + axis_names[k] + " must be a finite positive fraction, got " + full(a));
    largest = std::max(largest, a);
  }
  // Ratios are fractions of the major semi-length r, so the largest is 1 (spec §2.3: "major
  // semi-lengths equal to r"); anything else would silently rescale the size distribution.
  if (std::abs(largest - 1.0) > 1e-12)
    bad("assembly", "shape_ratios: the largest semi-axis ratio must be 1 (ratios are fractions of the major "
                    "semi-length r), got " + full(largest));
  if (count == 0) bad("assembly", "count must be at least 1");
  try {
    sizes.validate();
  } catch (const std::invalid_argument& e) {
    bad("assembly", e.what());
  }
}

Packing make_assembly(const AssemblySpec& spec) {
  spec.validate();
  Packing packing;
  packing.reserve(spec.count);
  std::mt19937_64 rng(spec.seed);
  for (std::size_t i = 0; i < spec.count; ++i) {
    const double r = spec.sizes.sample(rng);
    packing.add(static_cast<std::int64_t>(i), spec.shape_name, scaled_shape(spec.shape_ratios, r), Pose());
  }
  packing.domain = Domain{};  // unbounded: a generator places the particles
  return packing;
}

nlohmann::json size_distribution_to_json(const SizeDistribution& d) {
  nlohmann::json j;
  j["kind"] = kind_name(d.kind);
  switch (d.kind) {
    case Kind::truncated_lognormal:
      j["r0"] = d.r0;
      j["sigma"] = d.sigma;
      j["r_min"] = d.r_min;
      j["r_max"] = d.r_max;
      break;
    case Kind::uniform:
      j["r_min"] = d.r_min;
      j["r_max"] = d.r_max;
      break;
    case Kind::constant:
      j["radius"] = d.constant;
      break;
    case Kind::discrete:
      j["values"] = d.values;
      if (!d.weights.empty()) j["weights"] = d.weights;
      break;
  }
  return j;
}

SizeDistribution size_distribution_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) bad(where, "expected an object {\"kind\": ...}, got " + j.dump());
  SizeDistribution d;
  if (j.contains("kind")) {
    if (!j["kind"].is_string()) bad(where + ".kind", "expected a string, got " + j["kind"].dump());
    const std::string k = j["kind"].get<std::string>();
    if (k == "truncated_lognormal" || k == "lognormal")
      d.kind = Kind::truncated_lognormal;
    else if (k == "constant")
      d.kind = Kind::constant;
    else if (k == "uniform")
      d.kind = Kind::uniform;
    else if (k == "discrete" || k == "list")
      d.kind = Kind::discrete;
    else
      bad(where + ".kind", "expected one of truncated_lognormal, constant, uniform, discrete, got '" + k + "'");
  }
  switch (d.kind) {
    case Kind::truncated_lognormal:
      check_keys(j, where, {"kind", "r0", "sigma", "r_min", "r_max"});
      if (j.contains("r0")) d.r0 = number_at(j, "r0", where);
      if (j.contains("sigma")) d.sigma = number_at(j, "sigma", where);
      if (j.contains("r_min")) d.r_min = number_at(j, "r_min", where);
      if (j.contains("r_max")) d.r_max = number_at(j, "r_max", where);
      break;
    case Kind::uniform:
      check_keys(j, where, {"kind", "r_min", "r_max"});
      if (j.contains("r_min")) d.r_min = number_at(j, "r_min", where);
      if (j.contains("r_max")) d.r_max = number_at(j, "r_max", where);
      break;
    case Kind::constant:
      check_keys(j, where, {"kind", "radius"});
      if (j.contains("radius")) d.constant = number_at(j, "radius", where);
      break;
    case Kind::discrete: {
      check_keys(j, where, {"kind", "values", "weights"});
      auto list = [&](const char* key, std::vector<double>& out) {
        const auto& v = j.at(key);
        if (!v.is_array()) bad(where + "." + key, "expected an array of numbers, got " + v.dump());
        for (std::size_t i = 0; i < v.size(); ++i) {
          if (!v[i].is_number())
            bad(where + "." + key + "[" + std::to_string(i) + "]", "expected a number, got " + v[i].dump());
          out.push_back(v[i].get<double>());
        }
      };
      if (!j.contains("values")) bad(where, "expected key \"values\" for a discrete distribution");
      list("values", d.values);
      if (j.contains("weights")) list("weights", d.weights);
      break;
    }
  }
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    bad(where, e.what());
  }
  return d;
}

nlohmann::json assembly_spec_to_json(const AssemblySpec& spec) {
  nlohmann::json j;
  j["shape"] = spec.shape_name;
  j["shape_ratios"] = spec.shape_ratios;
  j["count"] = spec.count;
  j["seed"] = spec.seed;
  j["sizes"] = size_distribution_to_json(spec.sizes);
  return j;
}

AssemblySpec assembly_spec_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) bad(where, "expected an object, got " + j.dump());
  check_keys(j, where, {"shape", "shape_ratios", "count", "seed", "sizes"});
  AssemblySpec spec;
  if (j.contains("shape")) {
    if (!j["shape"].is_string()) bad(where + ".shape", "expected a string, got " + j["shape"].dump());
    spec.shape_name = j["shape"].get<std::string>();
    if (!j.contains("shape_ratios")) {
      try {
        spec.shape_ratios = shape_preset(spec.shape_name).ratios;
      } catch (const std::invalid_argument& e) {
        bad(where + ".shape", std::string(e.what()) + " (or give shape_ratios)");
      }
    }
  }
  if (j.contains("shape_ratios")) {
    const auto& r = j["shape_ratios"];
    if (!r.is_array() || r.size() != 6)
      bad(where + ".shape_ratios", "expected six numbers a1+,a1-,a2+,a2-,a3+,a3-, got " + r.dump());
    for (int k = 0; k < 6; ++k) {
      if (!r[k].is_number()) bad(where + ".shape_ratios", "expected six numbers, got " + r.dump());
      spec.shape_ratios[k] = r[k].get<double>();
    }
  }
  if (j.contains("count")) {
    const auto& c = j["count"];
    if (!c.is_number_integer() || c.get<std::int64_t>() < 1)
      bad(where + ".count", "expected a positive integer, got " + c.dump());
    spec.count = c.get<std::size_t>();
  }
  if (j.contains("seed")) {
    const auto& s = j["seed"];
    // JSON integers written by hand parse as signed; values above 2^63 parse as unsigned.
    if (!s.is_number_integer() || (!s.is_number_unsigned() && s.get<std::int64_t>() < 0))
      bad(where + ".seed", "expected a non-negative integer, got " + s.dump());
    spec.seed = s.get<std::uint64_t>();
  }
  if (j.contains("sizes")) spec.sizes = size_distribution_from_json(j["sizes"], where + ".sizes");
  spec.validate();
  return spec;
}

nlohmann::json assembly_meta(const AssemblySpec& spec, const Packing& assembly) {
  nlohmann::json meta;
  meta["method"] = "assembly";
  meta["seed"] = spec.seed;
  meta["parameters"] = assembly_spec_to_json(spec);
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0, sum = 0.0;
  for (const auto& s : assembly.shapes) {
    const double r = s.max_semi_axis();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    sum += r;
  }
  nlohmann::json sizes;
  sizes["description"] = spec.sizes.describe();
  sizes["sampled_min"] = assembly.size() ? lo : 0.0;
  sizes["sampled_max"] = hi;
  sizes["sampled_mean"] = assembly.size() ? sum / static_cast<double>(assembly.size()) : 0.0;
  sizes["analytic_mean"] = spec.sizes.mean();
  sizes["solid_volume"] = assembly.solid_volume();
  meta["sizes"] = sizes;
  return meta;
}

std::vector<double> major_semi_lengths(const Packing& packing) {
  std::vector<double> r;
  r.reserve(packing.size());
  for (const auto& s : packing.shapes) r.push_back(s.max_semi_axis());
  return r;
}

SvgPlot size_histogram_plot(const SizeDistribution& sizes, const std::vector<double>& radii, int bins,
                            const std::string& title, const std::string& subtitle) {
  if (bins < 1) throw std::invalid_argument("size_histogram_plot: bins must be >= 1, got " + std::to_string(bins));
  if (radii.empty()) throw std::invalid_argument("size_histogram_plot: no radii");
  const bool continuous = sizes.kind == Kind::truncated_lognormal || sizes.kind == Kind::uniform;
  double lo = sizes.support_min(), hi = sizes.support_max();
  for (double r : radii) {
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  if (!(hi > lo)) {  // a constant size: one bar of width 10 % around it
    lo *= 0.95;
    hi = lo / 0.95 * 1.05;
  }
  const double width = (hi - lo) / bins;
  std::vector<double> edges(static_cast<std::size_t>(bins) + 1), density(static_cast<std::size_t>(bins), 0.0);
  for (int b = 0; b <= bins; ++b) edges[static_cast<std::size_t>(b)] = lo + width * b;
  edges.back() = hi;
  for (double r : radii) {
    const auto b = std::min<std::size_t>(static_cast<std::size_t>((r - lo) / width), static_cast<std::size_t>(bins - 1));
    density[b] += 1.0;
  }
  const double n = static_cast<double>(radii.size());
  for (double& d : density) d /= n * width;

  SvgPlot plot(title);
  plot.x_axis("major semi-length r (m)").y_axis("probability density (1/m)");
  char buf[160];
  std::string sub = subtitle;
  if (continuous) {
    const double ks = std::sqrt(n) * kolmogorov_smirnov_statistic(sizes, radii);
    std::snprintf(buf, sizeof buf, "N = %zu; Kolmogorov-Smirnov sqrt(N) D = %.3f (alpha = 0.01 critical value %.4f)",
                  radii.size(), ks, kolmogorov_critical_value_001);
    sub += (sub.empty() ? "" : "; ") + std::string(buf);
  } else {
    std::snprintf(buf, sizeof buf, "N = %zu", radii.size());
    sub += (sub.empty() ? "" : "; ") + std::string(buf);
  }
  plot.subtitle(sub);
  plot.histogram("sample (" + std::to_string(bins) + " bins)", edges, density);
  if (continuous) {
    const int points = 400;
    std::vector<double> x(points + 1), y(points + 1);
    for (int i = 0; i <= points; ++i) {
      x[static_cast<std::size_t>(i)] = sizes.support_min() + (sizes.support_max() - sizes.support_min()) * i / points;
      y[static_cast<std::size_t>(i)] = sizes.pdf(x[static_cast<std::size_t>(i)]);
    }
    SeriesStyle st;
    st.color = "#000000";
    st.line_width = 2.0;
    plot.line("analytic pdf: " + sizes.describe(), x, y, st);
  }
  return plot;
}

}  // namespace grainpack
