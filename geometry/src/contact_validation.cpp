/// @file
/// The contact validation suite (see contact_validation.hpp and docs/contact-methods.md).

#include "grainpack/geometry/contact_validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

namespace grainpack {
namespace {

/// Uniform in [0, 1) from the top 53 bits: identical on every platform for a given seed.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  const double z = 2.0 * uniform01(rng) - 1.0;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 6.283185307179586476925286766559 * uniform01(rng);
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
  return uniform_quaternion(u1, u2, u3);
}

std::string axes_text(const PolyEllipsoid& s) {
  std::ostringstream out;
  out << std::setprecision(6);
  const SemiAxes& a = s.semi_axes();
  for (int i = 0; i < 6; ++i) out << (i ? "," : "") << a[i];
  return out.str();
}

double angle_between(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  // atan2 form: accurate for tiny angles, where acos(dot) loses half the digits.
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

bool finite_result(const ContactResult& r) {
  auto f3 = [](const Eigen::Vector3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); };
  return std::isfinite(r.penetration) && f3(r.normal) && f3(r.witness_a) && f3(r.witness_b) && f3(r.contact_point) &&
         std::isfinite(r.residual);
}

struct Accumulator {
  std::vector<double> depth, normal, witness;
  std::size_t queries = 0, failures = 0, not_converged = 0, nan_results = 0, sign_errors = 0;
  double worst = -1.0;
  std::size_t worst_case = 0;

  void add(const ContactResult& r, double p_ref, const Eigen::Vector3d& n_ref, const Eigen::Vector3d& wa_ref,
           const Eigen::Vector3d& wb_ref, double scale, double sign_resolution, std::size_t case_index) {
    ++queries;
    if (!finite_result(r)) {
      ++nan_results;
      ++failures;
      return;
    }
    if (r.status == ContactStatus::failed) ++failures;
    if (r.status == ContactStatus::not_converged) ++not_converged;
    const double e_depth = std::abs(r.penetration - p_ref) / scale;
    depth.push_back(e_depth);
    normal.push_back(angle_between(r.normal, n_ref));
    witness.push_back(std::max((r.witness_a - wa_ref).norm(), (r.witness_b - wb_ref).norm()) / scale);
    if (std::abs(p_ref) > sign_resolution * scale && r.penetration * p_ref < 0.0) ++sign_errors;
    if (e_depth > worst) {
      worst = e_depth;
      worst_case = case_index;
    }
  }
  MethodAgreement finish(ContactMethod m, const char* reference, double median_us) const {
    MethodAgreement a;
    a.method = m;
    a.reference = reference;
    a.depth = summarise_errors(depth);
    a.normal = summarise_errors(normal);
    a.witness = summarise_errors(witness);
    a.queries = queries;
    a.failures = failures;
    a.not_converged = not_converged;
    a.nan_results = nan_results;
    a.sign_errors = sign_errors;
    a.median_us = median_us;
    return a;
  }
};

}  // namespace

const char* to_string(ContactRegime r) {
  switch (r) {
    case ContactRegime::grazing_overlap: return "grazing_overlap";
    case ContactRegime::grazing_separated: return "grazing_separated";
    case ContactRegime::shallow: return "shallow";
    case ContactRegime::moderate: return "moderate";
    case ContactRegime::deep: return "deep";
    case ContactRegime::separated: return "separated";
    case ContactRegime::near_coincident: return "near_coincident";
    case ContactRegime::seam: return "seam";
    case ContactRegime::flat_on_flat: return "flat_on_flat";
  }
  return "unknown";
}

std::vector<ContactRegime> all_contact_regimes() {
  std::vector<ContactRegime> r;
  for (int k = 0; k < contact_regime_count; ++k) r.push_back(static_cast<ContactRegime>(k));
  return r;
}

bool parse_contact_regime(const std::string& name, ContactRegime& out) {
  std::string key = name;
  std::replace(key.begin(), key.end(), '-', '_');
  for (ContactRegime r : all_contact_regimes())
    if (key == to_string(r)) {
      out = r;
      return true;
    }
  return false;
}

Eigen::Vector3d flattest_direction(const PolyEllipsoid& shape) {
  Eigen::Vector3d best_dir = Eigen::Vector3d::UnitZ();
  double best = -1.0;
  for (int k = 0; k < 3; ++k)
    for (int s = 1; s >= -1; s -= 2) {
      // At the tip s a_k^s e_k the principal radii are (a_i^+-)^2 / a_k^s over the four adjacent
      // octants; the tip is as flat as its smallest one.
      const double ak = shape.semi_axis(k, s);
      double radius = std::numeric_limits<double>::infinity();
      for (int i = 0; i < 3; ++i) {
        if (i == k) continue;
        const double ai = std::min(shape.semi_axis(i, 1), shape.semi_axis(i, -1));
        radius = std::min(radius, ai * ai / ak);
      }
      if (radius > best * (1.0 + 1e-12)) {  // ties: the first in the order +x, -x, +y, ... wins
        best = radius;
        best_dir = Eigen::Vector3d::Zero();
        best_dir[k] = s;
      }
    }
  return best_dir;
}

double min_curvature_radius(const PolyEllipsoid& shape) {
  double best = std::numeric_limits<double>::infinity();
  for (int oct = 0; oct < 8; ++oct) {
    const double a1 = shape.semi_axis(0, (oct & 1) ? -1 : 1);
    const double a2 = shape.semi_axis(1, (oct & 2) ? -1 : 1);
    const double a3 = shape.semi_axis(2, (oct & 4) ? -1 : 1);
    const double amax = std::max({a1, a2, a3});
    const double amin = std::min({a1, a2, a3});
    best = std::min(best, amin * amin / amax);
  }
  return best;
}

ContactCase make_constructed_case(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                  const Eigen::Quaterniond& orientation_b, const Eigen::Vector3d& normal,
                                  double delta) {
  ContactCase c{a, pose_a, b, Pose(), ContactRegime::moderate, false, delta, normal.normalized(), {}, {}};
  const Eigen::Quaterniond qa = pose_a.orientation.normalized();
  const Eigen::Quaterniond qb = orientation_b.normalized();
  c.witness_a = pose_a.position + qa * a.support(qa.conjugate() * c.normal);
  c.witness_b = c.witness_a - delta * c.normal;
  c.pose_b = Pose(c.witness_b - qb * b.support(qb.conjugate() * (-c.normal)), qb);
  c.exact = delta <= 0.9 * (min_curvature_radius(a) + min_curvature_radius(b));
  return c;
}

std::vector<ContactCase> make_validation_cases(const PolyEllipsoid& a, const PolyEllipsoid& b, int count,
                                               std::uint64_t seed) {
  std::vector<ContactRegime> first_eight;
  for (int k = 0; k < 8; ++k) first_eight.push_back(static_cast<ContactRegime>(k));
  return make_validation_cases(a, b, count, seed, first_eight);
}

std::vector<ContactCase> make_validation_cases(const PolyEllipsoid& a, const PolyEllipsoid& b, int count,
                                               std::uint64_t seed, const std::vector<ContactRegime>& regimes) {
  if (regimes.empty()) throw std::invalid_argument("make_validation_cases: empty regime list");
  std::mt19937_64 rng(seed);
  const double l = std::min(a.min_semi_axis(), b.min_semi_axis());
  std::vector<ContactCase> cases;
  cases.reserve(static_cast<std::size_t>(std::max(count, 0)));
  for (int k = 0; k < count; ++k) {
    const ContactRegime regime = regimes[static_cast<std::size_t>(k) % regimes.size()];
    const Pose pose_a(Eigen::Vector3d(uniform(rng, -l, l), uniform(rng, -l, l), uniform(rng, -l, l)),
                      random_rotation(rng));
    Eigen::Quaterniond qb = random_rotation(rng);
    Eigen::Vector3d n = random_direction(rng);
    double delta = 0.0;
    switch (regime) {
      case ContactRegime::grazing_overlap: delta = std::pow(10.0, uniform(rng, -12, -6)) * l; break;
      case ContactRegime::grazing_separated: delta = -std::pow(10.0, uniform(rng, -12, -6)) * l; break;
      case ContactRegime::shallow: delta = std::pow(10.0, uniform(rng, -6, -2)) * l; break;
      case ContactRegime::moderate: delta = uniform(rng, 0.01, 0.2) * l; break;
      case ContactRegime::deep: delta = uniform(rng, 0.2, 0.5) * l; break;
      case ContactRegime::separated: delta = -uniform(rng, 0.001, 0.5) * l; break;
      case ContactRegime::seam: {
        // A body direction with one or two zero components: A's support point lies on one or two
        // octant planes (the support point's k-th coordinate is a_k^2 d_k / h = 0).
        Eigen::Vector3d d = random_direction(rng);
        const int zero = static_cast<int>(uniform01(rng) * 3.0) % 3;
        d[zero] = 0.0;
        if (uniform01(rng) < 0.5) d[(zero + 1) % 3] = 0.0;
        n = pose_a.orientation * d.normalized();
        delta = (uniform01(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, uniform(rng, -8, -2)) * l;
        break;
      }
      case ContactRegime::flat_on_flat: {
        // A's flattest tip faces along n; B is turned so that its flattest tip faces -n, exactly
        // or tilted by a small angle about a random axis normal to n, and spun about n.
        n = pose_a.orientation * flattest_direction(a);
        Eigen::Vector3d facing = -n;
        if (uniform01(rng) < 0.5) {
          const double tilt = std::pow(10.0, uniform(rng, -8, -2));
          Eigen::Vector3d axis = random_direction(rng);
          axis = (axis - axis.dot(n) * n).normalized();
          facing = Eigen::AngleAxisd(tilt, axis) * facing;
        }
        const double spin = 6.283185307179586476925286766559 * uniform01(rng);
        qb = Eigen::AngleAxisd(spin, facing) * Eigen::Quaterniond::FromTwoVectors(flattest_direction(b), facing);
        delta = (uniform01(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, uniform(rng, -9, -2)) * l;
        break;
      }
      case ContactRegime::near_coincident: break;
    }
    if (regime == ContactRegime::near_coincident) {
      ContactCase c{a, pose_a, b, Pose(), regime, false, 0.0, Eigen::Vector3d::UnitZ(), {}, {}};
      const double r = 1e-3 * l * std::cbrt(uniform01(rng));
      c.pose_b = Pose(pose_a.position + r * random_direction(rng), qb);
      cases.push_back(c);
      continue;
    }
    ContactCase c = make_constructed_case(a, pose_a, b, qb, n, delta);
    c.regime = regime;
    cases.push_back(c);
  }
  return cases;
}

ErrorSummary summarise_errors(std::vector<double> e) {
  ErrorSummary s;
  s.samples = e.size();
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  const std::size_t n = e.size();
  s.median = n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));
  s.p99 = e[std::min(n - 1, rank == 0 ? 0 : rank - 1)];
  s.max = e.back();
  return s;
}

std::vector<ContactMethod> applicable_methods(const PolyEllipsoid& a, const PolyEllipsoid& b) {
  std::vector<ContactMethod> m = {ContactMethod::analytic, ContactMethod::libccd_gjk_epa, ContactMethod::libccd_mpr,
                                  ContactMethod::fcl_mesh};
  if (a.kind() != ShapeKind::poly_ellipsoid && b.kind() != ShapeKind::poly_ellipsoid)
    m.push_back(ContactMethod::fcl_ellipsoid);
  return m;
}

ValidationReport validate_contacts(const std::vector<ContactCase>& cases, const ValidationOptions& options) {
  ValidationReport report;
  report.pairs = static_cast<int>(cases.size());
  report.regime_cases.assign(contact_regime_count, 0);
  report.regime_exact_cases.assign(contact_regime_count, 0);
  if (cases.empty()) return report;
  report.shape_a = axes_text(cases.front().a);
  report.shape_b = axes_text(cases.front().b);
  for (const auto& c : cases) {
    ++report.regime_cases[static_cast<int>(c.regime)];
    report.regime_exact_cases[static_cast<int>(c.regime)] += c.exact ? 1 : 0;
    report.exact_cases += c.exact ? 1 : 0;
  }
  std::vector<ContactMethod> methods = options.methods;
  if (methods.empty()) methods = applicable_methods(cases.front().a, cases.front().b);

  ContactEngine engine;
  ContactOptions opt = options.contact;
  opt.compute_curvatures = false;
  opt.initial_normal = nullptr;
  // The analytic answers first: they are the reference of every other method.
  std::vector<ContactResult> reference(cases.size());
  std::vector<double> analytic_us(cases.size());
  opt.method = ContactMethod::analytic;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    const auto t0 = std::chrono::steady_clock::now();
    reference[i] = engine.query(c.a, c.pose_a, c.b, c.pose_b, opt);
    analytic_us[i] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }
  std::vector<std::vector<RegimeAgreement>> per_regime(contact_regime_count);
  for (ContactMethod m : methods) {
    opt.method = m;
    Accumulator vs_analytic, vs_exact;
    std::vector<Accumulator> regime_analytic(contact_regime_count), regime_exact(contact_regime_count);
    std::vector<std::vector<double>> regime_us(contact_regime_count);
    std::vector<double> us(cases.size());
    if (m != ContactMethod::analytic) {
      // Warm the FCL geometry cache so that mesh construction is not timed as a query.
      engine.query(cases.front().a, cases.front().pose_a, cases.front().b, cases.front().pose_b, opt);
    }
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto& c = cases[i];
      const double l = std::min(c.a.min_semi_axis(), c.b.min_semi_axis());
      ContactResult r;
      if (m == ContactMethod::analytic) {
        r = reference[i];
        us[i] = analytic_us[i];
      } else {
        const auto t0 = std::chrono::steady_clock::now();
        r = engine.query(c.a, c.pose_a, c.b, c.pose_b, opt);
        us[i] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      }
      const ContactResult& ref = reference[i];
      const auto g = static_cast<std::size_t>(c.regime);
      regime_us[g].push_back(us[i]);
      if (m != ContactMethod::analytic) {
        vs_analytic.add(r, ref.penetration, ref.normal, ref.witness_a, ref.witness_b, l, options.sign_resolution, i);
        regime_analytic[g].add(r, ref.penetration, ref.normal, ref.witness_a, ref.witness_b, l,
                               options.sign_resolution, i);
      }
      if (c.exact) {
        vs_exact.add(r, c.penetration, c.normal, c.witness_a, c.witness_b, l, options.sign_resolution, i);
        regime_exact[g].add(r, c.penetration, c.normal, c.witness_a, c.witness_b, l, options.sign_resolution, i);
      }
    }
    for (std::size_t g = 0; g < static_cast<std::size_t>(contact_regime_count); ++g) {
      const double med_g = summarise_errors(regime_us[g]).median;
      const auto regime = static_cast<ContactRegime>(g);
      if (regime_analytic[g].queries > 0)
        per_regime[g].push_back({regime, regime_analytic[g].finish(m, "analytic", med_g)});
      if (regime_exact[g].queries > 0) per_regime[g].push_back({regime, regime_exact[g].finish(m, "exact", med_g)});
    }
    const double med = summarise_errors(us).median;
    if (m != ContactMethod::analytic) {
      report.rows.push_back(vs_analytic.finish(m, "analytic", med));
      const auto& w = cases[vs_analytic.worst_case];
      report.worst_configurations.push_back(std::string("// worst ") + to_string(m) + " vs analytic, regime " +
                                            to_string(w.regime) + "\n" +
                                            format_contact_configuration(w.a, w.pose_a, w.b, w.pose_b));
    }
    report.rows.push_back(vs_exact.finish(m, "exact", med));
  }
  for (auto& v : per_regime)
    for (auto& row : v) report.regime_rows.push_back(std::move(row));
  return report;
}

const MethodAgreement* find_regime_row(const ValidationReport& report, ContactRegime regime, ContactMethod method,
                                       const std::string& reference) {
  for (const auto& r : report.regime_rows)
    if (r.regime == regime && r.agreement.method == method && r.agreement.reference == reference) return &r.agreement;
  return nullptr;
}

nlohmann::json to_json(const ValidationReport& report) {
  nlohmann::json j;
  j["shape_a"] = report.shape_a;
  j["shape_b"] = report.shape_b;
  j["pairs"] = report.pairs;
  j["seed"] = report.seed;
  j["exact_cases"] = report.exact_cases;
  nlohmann::json regimes = nlohmann::json::object();
  for (int k = 0; k < static_cast<int>(report.regime_cases.size()); ++k)
    regimes[to_string(static_cast<ContactRegime>(k))] = report.regime_cases[k];
  j["regime_cases"] = regimes;
  auto summary = [](const ErrorSummary& s) {
    return nlohmann::json{{"median", s.median}, {"p99", s.p99}, {"max", s.max}, {"samples", s.samples}};
  };
  auto row_json = [&summary](const MethodAgreement& r) {
    return nlohmann::json{{"method", to_string(r.method)},
                          {"reference", r.reference},
                          {"depth_rel", summary(r.depth)},
                          {"normal_rad", summary(r.normal)},
                          {"witness_rel", summary(r.witness)},
                          {"queries", r.queries},
                          {"failures", r.failures},
                          {"not_converged", r.not_converged},
                          {"nan_results", r.nan_results},
                          {"sign_errors", r.sign_errors},
                          {"median_us", r.median_us}};
  };
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : report.rows) rows.push_back(row_json(r));
  j["methods"] = rows;
  j["worst_configurations"] = report.worst_configurations;
  // Per regime with cases: {"regime", "cases", "exact_cases", "methods": [rows as in "methods"]}.
  nlohmann::json by_regime = nlohmann::json::array();
  for (std::size_t k = 0; k < report.regime_cases.size(); ++k) {
    if (report.regime_cases[k] == 0) continue;
    const auto regime = static_cast<ContactRegime>(k);
    nlohmann::json methods = nlohmann::json::array();
    for (const auto& r : report.regime_rows)
      if (r.regime == regime) methods.push_back(row_json(r.agreement));
    by_regime.push_back({{"regime", to_string(regime)},
                         {"cases", report.regime_cases[k]},
                         {"exact_cases", k < report.regime_exact_cases.size() ? report.regime_exact_cases[k] : 0},
                         {"methods", methods}});
  }
  j["by_regime"] = by_regime;
  return j;
}

namespace {

void table_header(std::ostringstream& out, bool with_regime) {
  if (with_regime) out << std::left << std::setw(19) << "regime";
  out << std::left << std::setw(15) << "method" << std::setw(9) << "vs" << std::right << std::setw(6) << "n"
      << std::setw(10) << "depth med" << std::setw(10) << "p99" << std::setw(10) << "max" << std::setw(10)
      << "angle med" << std::setw(10) << "p99" << std::setw(10) << "max" << std::setw(10) << "wit. med"
      << std::setw(10) << "max" << std::setw(6) << "fail" << std::setw(6) << "sign" << std::setw(6) << "nc"
      << std::setw(9) << "us/query" << "\n";
}

void table_row(std::ostringstream& out, const MethodAgreement& r, const char* regime) {
  if (regime != nullptr) out << std::left << std::setw(19) << regime;
  out << std::setprecision(2) << std::scientific;
  out << std::left << std::setw(15) << to_string(r.method) << std::setw(9) << r.reference << std::right << std::setw(6)
      << r.depth.samples << std::setw(10) << r.depth.median << std::setw(10) << r.depth.p99 << std::setw(10)
      << r.depth.max << std::setw(10) << r.normal.median << std::setw(10) << r.normal.p99 << std::setw(10)
      << r.normal.max << std::setw(10) << r.witness.median << std::setw(10) << r.witness.max << std::setw(6)
      << r.failures << std::setw(6) << r.sign_errors << std::setw(6) << r.not_converged << std::fixed
      << std::setprecision(2) << std::setw(9) << r.median_us << std::scientific << "\n";
}

}  // namespace

std::string format_table(const ValidationReport& report) {
  std::ostringstream out;
  out << "shapes A = (" << report.shape_a << "), B = (" << report.shape_b << "); " << report.pairs
      << " pairs, seed " << report.seed << ", " << report.exact_cases << " with an exact answer\n";
  out << "errors: depth and witness relative to L = smaller min semi-axis; normal angle in rad\n\n";
  table_header(out, false);
  for (const auto& r : report.rows) table_row(out, r, nullptr);
  if (!report.regime_rows.empty()) {
    out << "\nper regime (cases/exact):";
    for (std::size_t k = 0; k < report.regime_cases.size(); ++k)
      if (report.regime_cases[k] > 0)
        out << " " << to_string(static_cast<ContactRegime>(k)) << " " << report.regime_cases[k] << "/"
            << (k < report.regime_exact_cases.size() ? report.regime_exact_cases[k] : 0);
    out << "\n";
    table_header(out, true);
    for (const auto& r : report.regime_rows) table_row(out, r.agreement, to_string(r.regime));
  }
  return out.str();
}

}  // namespace grainpack
