// The study report: metrics.json, summary.csv, SVG figures, PNG renders and report.html.
#include "study.hpp"

#include "grainpack/geometry/packing_io.hpp"
#include "grainpack/geometry/render.hpp"
#include "grainpack/geometry/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace grainpack::study {
namespace fs = std::filesystem;

namespace {

constexpr double pi = 3.14159265358979323846;
const char* colour_mc = "#0072B2";   // blue
const char* colour_dem = "#D55E00";  // vermilion

std::string fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

SeriesStyle style(const char* colour, bool dashed = false, double opacity = 1.0) {
  SeriesStyle st;
  st.color = colour;
  st.dashed = dashed;
  st.opacity = opacity;
  return st;
}

// Rose diagram of contact normals projected onto the vertical x-z plane: each normal n and its
// opposite -n count once in the bin of atan2(n_z, n_x). A vertical preference (gravity) shows as
// lobes at +-90 degrees; an isotropic packing gives a circle.
std::string rose_svg(const std::string& title, const std::vector<Eigen::Vector3d>& normals, const char* colour) {
  constexpr int bins = 36;
  std::vector<double> count(bins, 0.0);
  for (const auto& n : normals) {
    for (int sign : {1, -1}) {
      double psi = std::atan2(sign * n.z(), sign * n.x());
      if (psi < 0) psi += 2 * pi;
      count[std::min(bins - 1, static_cast<int>(psi / (2 * pi) * bins))] += 1.0;
    }
  }
  const double peak = std::max(1.0, *std::max_element(count.begin(), count.end()));
  const double cx = 160, cy = 170, radius = 120;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"320\" height=\"330\" viewBox=\"0 0 320 330\" "
         "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"160\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" << html_escape(title) << "</text>\n";
  for (double f : {0.25, 0.5, 0.75, 1.0})
    svg << "<circle cx=\"" << cx << "\" cy=\"" << cy << "\" r=\"" << radius * f
        << "\" fill=\"none\" stroke=\"#ccc\"/>\n";
  svg << "<line x1=\"" << cx - radius << "\" y1=\"" << cy << "\" x2=\"" << cx + radius << "\" y2=\"" << cy
      << "\" stroke=\"#ccc\"/><line x1=\"" << cx << "\" y1=\"" << cy - radius << "\" x2=\"" << cx << "\" y2=\""
      << cy + radius << "\" stroke=\"#ccc\"/>\n";
  for (int b = 0; b < bins; ++b) {
    const double r = radius * count[b] / peak;
    const double a0 = 2 * pi * b / bins, a1 = 2 * pi * (b + 1) / bins;
    // SVG y grows downwards: z up is -y.
    svg << "<path d=\"M" << cx << "," << cy << " L" << cx + r * std::cos(a0) << "," << cy - r * std::sin(a0) << " A"
        << r << "," << r << " 0 0,0 " << cx + r * std::cos(a1) << "," << cy - r * std::sin(a1)
        << " Z\" fill=\"" << colour << "\" fill-opacity=\"0.7\" stroke=\"" << colour << "\"/>\n";
  }
  svg << "<text x=\"" << cx + radius + 4 << "\" y=\"" << cy + 4 << "\">x</text><text x=\"" << cx - 4 << "\" y=\""
      << cy - radius - 6 << "\">z</text>\n";
  svg << "<text x=\"160\" y=\"318\" text-anchor=\"middle\" fill=\"#555\">" << normals.size()
      << " contact normals, x–z projection</text>\n</svg>\n";
  return svg.str();
}

std::vector<Eigen::Vector3d> contact_normals(const GeneratorRun& run, double tolerance) {
  std::vector<Eigen::Vector3d> normals;
  for (const auto& c : run.metrics.contacts.pairs)
    if (c.relative_gap <= tolerance) normals.push_back(c.normal);
  return normals;
}

std::vector<double> iota_edges(std::size_t n) {
  std::vector<double> e(n + 1);
  for (std::size_t k = 0; k <= n; ++k) e[k] = static_cast<double>(k) - 0.5;
  return e;
}

std::vector<double> coordination_fraction(const CoordinationResult& c, std::size_t n) {
  std::vector<double> f(n, 0.0);
  double total = 0.0;
  for (std::size_t k = 0; k < c.histogram.size(); ++k) total += static_cast<double>(c.histogram[k]);
  for (std::size_t k = 0; k < std::min(n, c.histogram.size()); ++k)
    f[k] = total > 0 ? static_cast<double>(c.histogram[k]) / total : 0.0;
  return f;
}

double local_phi_mean(const GeneratorRun& r) {
  return r.metrics.local_packing_fraction ? r.metrics.local_packing_fraction->mean : NAN;
}
double local_phi_std(const GeneratorRun& r) {
  return r.metrics.local_packing_fraction ? r.metrics.local_packing_fraction->std : NAN;
}
double rattler_fraction(const GeneratorRun& r) {
  const auto n = r.metrics.particles_in_region;
  return n ? static_cast<double>(r.metrics.coordination.rattlers) / static_cast<double>(n) : NAN;
}

// "1234 of 2000 (band 2 d)": how many centroids the statistics rest on, and the band used.
std::string region_cell(const PackingMetrics& m) {
  std::string cell = std::to_string(m.particles_in_region) + " of " + std::to_string(m.particles);
  if (m.wall_band > 0.0 || m.particles_in_default_region != m.particles_in_region)
    cell += " (band " + fmt(m.mean_diameter > 0.0 ? m.wall_band / m.mean_diameter : 0.0, 3) + " d" +
            (m.particles_in_default_region != m.particles_in_region
                 ? "; 2 d would keep " + std::to_string(m.particles_in_default_region)
                 : std::string()) +
            ")";
  else
    cell += " (whole box)";
  return cell;
}

void write_figures(const StudyConfig& config, const std::vector<ShapeStudy>& shapes, const fs::path& figures) {
  fs::create_directories(figures);
  // Size distribution of the (shared) assembly against Eq. 8.
  if (!shapes.empty()) {
    std::vector<double> r;
    for (const auto& s : shapes.front().assembly.shapes) r.push_back(s.max_semi_axis());
    const double lo = config.sizes.kind == SizeDistribution::Kind::truncated_lognormal ? config.sizes.r_min
                                                                                        : *std::min_element(r.begin(), r.end());
    const double hi = config.sizes.kind == SizeDistribution::Kind::truncated_lognormal ? config.sizes.r_max
                                                                                        : *std::max_element(r.begin(), r.end());
    const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(r.size()))), 8, 60);
    std::vector<double> edges(bins + 1), density(bins, 0.0);
    const double width = (hi - lo) / bins;
    for (int b = 0; b <= bins; ++b) edges[b] = lo + b * width;
    for (double x : r) density[std::clamp(static_cast<int>((x - lo) / width), 0, bins - 1)] += 1.0;
    for (double& d : density) d /= static_cast<double>(r.size()) * width;
    std::vector<double> xs, pdf;
    if (config.sizes.kind != SizeDistribution::Kind::constant && config.sizes.kind != SizeDistribution::Kind::discrete)
      for (int k = 0; k <= 400; ++k) {
        xs.push_back(lo + (hi - lo) * k / 400.0);
        pdf.push_back(config.sizes.pdf(xs.back()));
      }
    SvgPlot plot("Size distribution: assembly vs Eq. 8");
    plot.x_axis("major semi-length r (m)").y_axis("probability density (1/m)");
    plot.histogram("assembly (N = " + std::to_string(r.size()) + ")", edges, density, style("#999999", false, 0.6));
    if (!xs.empty()) plot.line("Eq. 8, " + config.sizes.describe(), xs, pdf, style("black"));
    plot.write(figures / "size_distribution.svg");
  }

  // Packing fraction and coordination number by shape, MC vs DEM.
  {
    std::vector<double> x, phi_mc, phi_dem, z_mc, z_dem;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      x.push_back(static_cast<double>(k + 1));
      phi_mc.push_back(shapes[k].mc.metrics.packing_fraction.packing_fraction);
      phi_dem.push_back(shapes[k].dem.metrics.packing_fraction.packing_fraction);
      z_mc.push_back(shapes[k].mc.metrics.coordination.mean);
      z_dem.push_back(shapes[k].dem.metrics.coordination.mean);
    }
    std::string order;
    for (std::size_t k = 0; k < shapes.size(); ++k) order += (k ? ", " : "") + std::to_string(k + 1) + " " + shapes[k].shape;
    SeriesStyle m = style(colour_mc);
    m.markers = true;
    SeriesStyle d = style(colour_dem);
    d.markers = true;
    SvgPlot phi("Packing fraction by shape (measurement region)");
    phi.subtitle(order).x_axis("shape").y_axis("packing fraction").x_range(0.5, shapes.size() + 0.5);
    phi.line("Monte Carlo", x, phi_mc, m).line("DEM deposition", x, phi_dem, d);
    phi.write(figures / "packing_fraction_by_shape.svg");
    SvgPlot z("Mean coordination number by shape (gap tolerance " + fmt(config.metrics.gap_tolerance, 2) + ")");
    z.subtitle(order).x_axis("shape").y_axis("Z").x_range(0.5, shapes.size() + 0.5);
    z.line("Monte Carlo", x, z_mc, m).line("DEM deposition", x, z_dem, d);
    z.write(figures / "coordination_by_shape.svg");
  }

  for (const auto& s : shapes) {
    const std::string& n = s.shape;
    {
      SvgPlot plot(n + ": radial distribution function");
      plot.x_axis("centre distance / (R_i + R_j)").y_axis("g");
      plot.line("Monte Carlo", s.mc.metrics.rdf_normalised.r, s.mc.metrics.rdf_normalised.g, style(colour_mc));
      plot.line("DEM deposition", s.dem.metrics.rdf_normalised.r, s.dem.metrics.rdf_normalised.g, style(colour_dem));
      plot.write(figures / (n + "_rdf.svg"));
    }
    {
      const std::size_t kmax =
          std::max<std::size_t>({s.mc.metrics.coordination.histogram.size(), s.dem.metrics.coordination.histogram.size(), 2});
      SvgPlot plot(n + ": contacts per particle (gap tolerance " + fmt(config.metrics.gap_tolerance, 2) + ")");
      plot.x_axis("contacts").y_axis("fraction of particles");
      plot.histogram("Monte Carlo", iota_edges(kmax), coordination_fraction(s.mc.metrics.coordination, kmax),
                     style(colour_mc, false, 0.45));
      plot.histogram("DEM deposition", iota_edges(kmax), coordination_fraction(s.dem.metrics.coordination, kmax),
                     style(colour_dem, false, 0.45));
      plot.write(figures / (n + "_coordination.svg"));
    }
    if (!s.mc.metrics.local_phi_histogram.empty() || !s.dem.metrics.local_phi_histogram.empty()) {
      SvgPlot plot(n + ": local packing fraction (Voronoi)");
      plot.x_axis("local packing fraction").y_axis("probability density");
      for (const GeneratorRun* r : {&s.mc, &s.dem}) {
        const auto& h = r->metrics.local_phi_histogram;
        if (h.empty()) continue;
        std::vector<double> edges(h.size() + 1);
        for (std::size_t b = 0; b <= h.size(); ++b) edges[b] = static_cast<double>(b) / h.size();
        plot.histogram(r == &s.mc ? "Monte Carlo" : "DEM deposition", edges, h,
                       style(r == &s.mc ? colour_mc : colour_dem, false, 0.45));
      }
      plot.x_range(0.2, 1.0);
      plot.write(figures / (n + "_local_phi.svg"));
    }
    {
      SvgPlot plot(n + ": packing fraction profile");
      plot.x_axis("height z (m)").y_axis("packing fraction of the slab");
      plot.line("Monte Carlo", s.mc.metrics.profile.z, s.mc.metrics.profile.phi, style(colour_mc));
      plot.line("DEM deposition", s.dem.metrics.profile.z, s.dem.metrics.profile.phi, style(colour_dem));
      plot.write(figures / (n + "_profile.svg"));
    }
    {
      SvgPlot plot(n + ": coordination number vs contact tolerance");
      plot.x_axis("relative gap tolerance ε", AxisScale::log).y_axis("Z");
      // Z (solid) and Z without rattlers (dashed, only where some particles remain).
      for (const GeneratorRun* r : {&s.mc, &s.dem}) {
        std::vector<double> tol, z, tol_nr, z_nr;
        for (const auto& p : r->metrics.coordination_sweep) {
          tol.push_back(p.tolerance);
          z.push_back(p.mean);
          if (!(p.rattlers > 0 && p.mean_without_rattlers == 0.0)) {
            tol_nr.push_back(p.tolerance);
            z_nr.push_back(p.mean_without_rattlers);
          }
        }
        const bool mc = r == &s.mc;
        SeriesStyle st = style(mc ? colour_mc : colour_dem);
        st.markers = true;
        const std::string name = mc ? "Monte Carlo" : "DEM deposition";
        if (!tol.empty()) plot.line(name, tol, z, st);
        st.dashed = true;
        if (!tol_nr.empty()) plot.line(name + ", without rattlers", tol_nr, z_nr, st);
      }
      plot.write(figures / (n + "_z_vs_tolerance.svg"));
    }
    write_file_atomically(figures / (n + "_rose_mc.svg"),
                          rose_svg(n + ": Monte Carlo", contact_normals(s.mc, config.metrics.gap_tolerance), colour_mc));
    write_file_atomically(figures / (n + "_rose_dem.svg"),
                          rose_svg(n + ": DEM", contact_normals(s.dem, config.metrics.gap_tolerance), colour_dem));
  }
}

void write_images(const StudyConfig& config, const std::vector<ShapeStudy>& shapes, const fs::path& images) {
  fs::create_directories(images);
  RenderOptions options;
  options.width = config.image_width;
  options.height = config.image_height;
  for (const auto& s : shapes) {
    write_png(images / (s.shape + "_mc.png"), render_packing(s.mc.packing, options));
    write_png(images / (s.shape + "_dem.png"), render_packing(s.dem.packing, options));
  }
}

std::string summary_csv(const std::vector<ShapeStudy>& shapes) {
  std::ostringstream out;
  out << "shape,generator,particles,particles_in_region,phi_region,phi_domain,z_mean,z_without_rattlers,"
         "rattler_fraction,contact_anisotropy,orientation_anisotropy,local_phi_mean,local_phi_std,local_phi_global,"
         "chains,fraction_in_chains,mean_chain_length,generator_seconds,metrics_seconds,wall_band_diameters,"
         "particles_in_default_region\n";
  out.precision(10);
  for (const auto& s : shapes) {
    for (const GeneratorRun* r : {&s.mc, &s.dem}) {
      const auto& m = r->metrics;
      out << s.shape << ',' << r->generator << ',' << m.particles << ',' << m.particles_in_region << ','
          << m.packing_fraction.packing_fraction << ',' << m.packing_fraction_domain.packing_fraction << ','
          << m.coordination.mean << ',' << m.coordination.mean_without_rattlers << ',' << rattler_fraction(*r) << ','
          << m.contact_fabric.anisotropy << ',' << m.orientation_fabric.anisotropy << ',';
      if (m.local_packing_fraction)
        out << m.local_packing_fraction->mean << ',' << m.local_packing_fraction->std << ','
            << m.local_packing_fraction->global_phi << ',';
      else
        out << ",,,";
      if (m.force_chains)
        out << m.force_chains->chains.size() << ',' << m.force_chains->fraction_in_chains << ','
            << m.force_chains->mean_chain_length << ',';
      else
        out << ",,,";
      out << r->seconds << ',' << r->metrics_seconds << ','
          << (m.mean_diameter > 0.0 ? m.wall_band / m.mean_diameter : 0.0) << ',' << m.particles_in_default_region
          << '\n';
    }
  }
  return out.str();
}

std::string html_report(const StudyConfig& config, const std::vector<ShapeStudy>& shapes, double total_seconds) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>grainpack study: Monte Carlo vs DEM"
       "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.4}"
       "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:4px 8px;"
       "text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}"
       "img{max-width:100%;border:1px solid #ddd}.row{display:flex;flex-wrap:wrap;gap:8px}"
       ".row img{width:48%}.rose img{width:24%}.note{color:#555;font-size:90%}</style></head><body>\n";
  h << "<h1>Monte Carlo vs DEM packings, shape by shape</h1>\n";
  h << "<p>The same assembly of " << config.count << " particles per shape (" << html_escape(config.sizes.describe())
    << ", major semi-length = r, seed " << config.seed
    << ") packed by the extended Monte Carlo model (He et al. 1999 with rotations; Φ<sub>0</sub> = " << fmt(config.mc.phi0)
    << ", tolerance " << fmt(config.mc.tolerance, 2) << " on the mean relative overlap, " << to_string(config.mc.boundary)
    << " boundary, mass split " << to_string(config.mc.mass_split) << ", rotation " << to_string(config.mc.rotation)
    << ", " << to_string(config.mc.combine) << " of pair moves) and by DEM gravitational deposition (Hertz–Mindlin with Coulomb friction, open-top container). "
       "Configuration: "
    << html_escape(config.source) << ". Total wall time " << fmt(total_seconds, 3) << " s.</p>\n";
  h << "<p class=\"note\">Statistics are taken over the particles whose centroid lies in the measurement region "
       "(the central region: a band of 2 mean diameters d next to walls and the bed top removed, narrowed in steps "
       "of d/4 when that would leave fewer than 50 particles, which then includes wall-ordered layers and biases φ "
       "low; the whole box for periodic packings). The column \"region particles\" gives the count and the band. "
       "Contacts use the true signed distance of the contact module with a relative gap tolerance of "
    << fmt(config.metrics.gap_tolerance, 2)
    << " (gap / (R<sub>i</sub>+R<sub>j</sub>), R the volume-equivalent radius); MC packings end with tiny residual "
       "overlaps, DEM packings with elastic overlaps, so Z is reported against the tolerance as well. All numbers are "
       "in <code>metrics.json</code> and <code>summary.csv</code>.</p>\n";

  h << "<h2>Summary</h2>\n<table><tr><th>shape</th><th>generator</th><th>φ (region)</th><th>φ (domain)</th>"
       "<th>region particles (wall band)</th><th>Z (ε = "
    << fmt(config.metrics.gap_tolerance, 2) << ")</th><th>Z w/o rattlers (ε = " << fmt(config.metrics.gap_tolerance, 2)
    << ")</th><th>rattlers</th><th>contact anisotropy a</th>"
       "<th>orientation anisotropy</th><th>local φ mean ± std</th><th>force chains (fraction of particles)</th>"
       "<th>generator time (s)</th><th>run</th></tr>\n";
  for (const auto& s : shapes) {
    for (const GeneratorRun* r : {&s.mc, &s.dem}) {
      const auto& m = r->metrics;
      h << "<tr><td>" << s.shape << "</td><td>" << (r == &s.mc ? "Monte Carlo" : "DEM") << "</td><td>"
        << fmt(m.packing_fraction.packing_fraction) << "</td><td>" << fmt(m.packing_fraction_domain.packing_fraction)
        << "</td><td>" << region_cell(m) << "</td><td>" << fmt(m.coordination.mean, 3) << "</td><td>" << fmt(m.coordination.mean_without_rattlers, 3)
        << "</td><td>" << fmt(100.0 * rattler_fraction(*r), 3) << " %</td><td>" << fmt(m.contact_fabric.anisotropy, 3)
        << "</td><td>" << fmt(m.orientation_fabric.anisotropy, 3) << "</td><td>" << fmt(local_phi_mean(*r), 3)
        << " ± " << fmt(local_phi_std(*r), 2) << "</td><td>";
      if (m.force_chains)
        h << m.force_chains->chains.size() << " (" << fmt(100.0 * m.force_chains->fraction_in_chains, 3) << " %)";
      else
        h << "–";
      h << "</td><td>" << fmt(r->seconds, 3) << "</td><td class=\"note\">";
      if (r == &s.mc)
        h << (r->run.value("converged", false) ? "converged" : "NOT converged") << ", " << r->run.value("sweeps", 0)
          << " sweeps";
      else
        h << (r->run.value("settled", false) ? "at rest" : "NOT at rest") << " after "
          << fmt(r->run.value("simulated_time", 0.0), 3) << " s";
      h << "</td></tr>\n";
    }
  }
  h << "</table>\n";
  // Z against the gap tolerance: geometric packings are very sensitive to it (docs/metrics.md "MC
  // packings"), so the headline epsilon is named and the whole sweep shown.
  h << "<h2>Coordination number against the gap tolerance ε</h2>\n<p class=\"note\">Z(ε): contacts per particle "
       "with gap/(R<sub>i</sub>+R<sub>j</sub>) ≤ ε (overlaps always count); Z<sub>nr</sub>: the same after removing "
       "rattlers recursively (fewer than "
    << config.metrics.min_contacts_rattler << " contacts for MC, the frictionless d + 1; fewer than "
    << std::min(config.metrics.min_contacts_rattler, 2)
    << " for the frictional DEM beds, docs/study.md); \"–\" where the removal leaves no particle. The headline Z of the "
       "summary uses ε = "
    << fmt(config.metrics.gap_tolerance, 2)
    << ". MC packings stop when the overlaps vanish, so their contact network is only resolved at the gap scale of "
       "the last growth steps (≈ 1e-3 at the default growth rate): below it Z falls towards the overlapping pairs "
       "alone.</p>\n<table><tr><th>shape</th><th>generator</th>";
  {
    const auto& sweep0 = shapes.empty() ? std::vector<CoordinationSweepPoint>{} : shapes.front().mc.metrics.coordination_sweep;
    for (const auto& p : sweep0) h << "<th>Z(" << fmt(p.tolerance, 2) << ")</th>";
    for (const auto& p : sweep0) h << "<th>Z<sub>nr</sub>(" << fmt(p.tolerance, 2) << ")</th>";
    h << "</tr>\n";
    for (const auto& s : shapes)
      for (const GeneratorRun* r : {&s.mc, &s.dem}) {
        h << "<tr><td>" << s.shape << "</td><td>" << (r == &s.mc ? "Monte Carlo" : "DEM") << "</td>";
        for (const auto& p : r->metrics.coordination_sweep) h << "<td>" << fmt(p.mean, 3) << "</td>";
        for (const auto& p : r->metrics.coordination_sweep) {
          const bool empty = p.rattlers > 0 && p.mean_without_rattlers == 0.0;  // nothing left
          h << "<td>" << (empty ? std::string("–") : fmt(p.mean_without_rattlers, 3)) << "</td>";
        }
        h << "</tr>\n";
      }
    h << "</table>\n";
  }
  h << "<p class=\"note\">Reference ranges (ALGORITHMS §6): frictionless random close packing of log-normal "
       "spheres with this width ≈ 0.655 (Desmond–Weeks), monodisperse 0.64; poured frictional spheres 0.57–0.62; "
       "spheroids with aspect ratio 1.5–2 pack denser than spheres (Donev et al. 2004; Zhou et al. 2011). Force "
       "chains follow Peters et al. (2005) and exist only for DEM packings, which carry contact forces.</p>\n";

  h << "<h2>Across shapes</h2>\n<div class=\"row\"><img src=\"figures/packing_fraction_by_shape.svg\">"
       "<img src=\"figures/coordination_by_shape.svg\"></div>\n";
  h << "<h2>Size distribution</h2>\n<p>All shapes use the same sizes (same distribution and seed).</p>\n"
       "<img src=\"figures/size_distribution.svg\" style=\"max-width:60%\">\n";

  for (const auto& s : shapes) {
    const std::string& n = s.shape;
    h << "<h2>" << n << "</h2>\n";
    if (config.render)
      h << "<div class=\"row\"><img src=\"images/" << n << "_mc.png\" alt=\"" << n << " Monte Carlo packing\"><img src=\"images/"
        << n << "_dem.png\" alt=\"" << n << " DEM packing\"></div>\n<p class=\"note\">Left: Monte Carlo; right: DEM. "
        << "Colour: particle size.</p>\n";
    h << "<div class=\"row\"><img src=\"figures/" << n << "_rdf.svg\"><img src=\"figures/" << n
      << "_coordination.svg\"><img src=\"figures/" << n << "_local_phi.svg\"><img src=\"figures/" << n
      << "_profile.svg\"><img src=\"figures/" << n << "_z_vs_tolerance.svg\"></div>\n";
    h << "<div class=\"row rose\"><img src=\"figures/" << n << "_rose_mc.svg\"><img src=\"figures/" << n
      << "_rose_dem.svg\"></div>\n";
    for (const GeneratorRun* r : {&s.mc, &s.dem})
      for (const auto& note : r->metrics.notes)
        h << "<p class=\"note\">" << (r == &s.mc ? "MC" : "DEM") << ": " << html_escape(note) << "</p>\n";
  }
  h << "<h2>Files</h2>\n<p>Per shape: <code>&lt;shape&gt;/assembly/</code>, <code>&lt;shape&gt;/mc/</code> and "
       "<code>&lt;shape&gt;/dem/</code> hold <code>packing.csv</code> + <code>meta.json</code> (and "
       "<code>metrics.json</code>; DEM also <code>contacts.csv</code>). Open a packing in ParaView with "
       "<code>grainpack export &lt;shape&gt;/mc/packing.csv --format vtp --output mc.vtp</code>.</p>\n";
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

void write_report(const StudyConfig& config, const std::vector<ShapeStudy>& shapes, const fs::path& output,
                  double total_seconds) {
  nlohmann::json all;
  all["config"] = study_config_to_json(config);
  all["total_seconds"] = total_seconds;
  for (const auto& s : shapes) {
    all["shapes"][s.shape]["mc"] = {{"run", s.mc.run}, {"metrics", s.mc.metrics_json},
                                    {"metrics_seconds", s.mc.metrics_seconds}};
    all["shapes"][s.shape]["dem"] = {{"run", s.dem.run}, {"metrics", s.dem.metrics_json},
                                     {"metrics_seconds", s.dem.metrics_seconds}};
  }
  write_file_atomically(output / "metrics.json", all.dump(1) + "\n");
  write_file_atomically(output / "summary.csv", summary_csv(shapes));
  write_figures(config, shapes, output / "figures");
  if (config.render) write_images(config, shapes, output / "images");
  write_file_atomically(output / "report.html", html_report(config, shapes, total_seconds));
}

}  // namespace grainpack::study
