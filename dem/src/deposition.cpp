// The deposition protocol of spec §2.2: particles placed without overlaps in a column above the
// floor of an open-top container, at rest, dropped under gravity until at rest.

#include "grainpack/dem/simulation.hpp"
#include "grainpack/dem/rest.hpp"

#include "grainpack/geometry/assembly.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <unordered_map>

namespace grainpack {

using Vec3 = Eigen::Vector3d;

namespace {

double bounding_radius(const PolyEllipsoid& s) {
  return s.kind() == ShapeKind::sphere ? s.max_semi_axis() : s.bounding_radius_about_centroid();
}

/// Uniform double in [0, 1) from the top 53 bits (std:: distributions are implementation-defined).
double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

struct AssemblyStats {
  double solid_volume = 0.0;
  double mean_major_diameter = 0.0;
  double max_bounding = 0.0;
  double mean_bounding = 0.0;
};

AssemblyStats stats(const Packing& p) {
  AssemblyStats s;
  for (const auto& sh : p.shapes) {
    s.solid_volume += sh.volume();
    s.mean_major_diameter += 2.0 * sh.max_semi_axis();
    s.max_bounding = std::max(s.max_bounding, bounding_radius(sh));
    s.mean_bounding += bounding_radius(sh);
  }
  s.mean_major_diameter /= double(p.size());
  s.mean_bounding /= double(p.size());
  return s;
}

}  // namespace

DemBoundary make_dem_boundary(const DemScene& scene, const Packing& assembly) {
  if (assembly.size() == 0) throw std::invalid_argument("dem: empty assembly");
  const AssemblyStats st = stats(assembly);
  const double bed = scene.container.bed_height_diameters * st.mean_major_diameter;
  DemBoundary b;
  Plane floor;
  floor.normal = Vec3::UnitZ();
  floor.offset = 0.0;
  b.planes.push_back(floor);
  if (scene.container.kind == DemContainer::Kind::box) {
    double w = scene.container.width;
    if (w == 0.0) w = std::sqrt(st.solid_volume / (0.6 * bed));
    w = std::max(w, 4.0 * st.max_bounding + 1e-9);
    if (scene.container.width > 0.0 && scene.container.width < 2.0 * st.max_bounding)
      throw std::invalid_argument("container.width = " + std::to_string(scene.container.width) +
                                  " m is narrower than the largest particle (" +
                                  std::to_string(2.0 * st.max_bounding) + " m)");
    if (!scene.container.periodic_sides) {
      for (int k = 0; k < 2; ++k) {
        Plane lo, hi;
        lo.normal = Vec3::Unit(k);
        lo.offset = 0.0;
        hi.normal = -Vec3::Unit(k);
        hi.offset = -w;
        b.planes.push_back(lo);
        b.planes.push_back(hi);
      }
    }
    b.domain.kind = Domain::Kind::box_container;
    b.domain.lower = Vec3::Zero();
    b.domain.upper = Vec3(w, w, bed);
    b.domain.periodic_sides = scene.container.periodic_sides;
  } else {
    double r = scene.container.radius;
    if (r == 0.0) r = std::sqrt(st.solid_volume / (0.6 * bed * std::numbers::pi));
    r = std::max(r, 2.0 * st.max_bounding + 1e-9);
    b.cylinder = CylinderWall{r, r, r};
    b.domain.kind = Domain::Kind::cylinder_container;
    b.domain.lower = Vec3::Zero();
    b.domain.upper = Vec3(2 * r, 2 * r, bed);
    b.domain.cylinder_radius = r;
  }
  return b;
}

Packing place_in_column(const Packing& assembly, const DemScene& scene, const DemBoundary& boundary,
                        std::uint64_t seed) {
  const std::size_t n = assembly.size();
  const AssemblyStats st = stats(assembly);
  const bool cylinder = boundary.cylinder.has_value();
  const bool periodic = boundary.domain.is_periodic(0);
  const double gap = scene.placement.gap * st.mean_bounding;
  const double z0 = scene.placement.floor_gap * st.mean_bounding;
  const double wx = boundary.domain.upper.x() - boundary.domain.lower.x();
  const double wy = boundary.domain.upper.y() - boundary.domain.lower.y();
  const double area = cylinder ? std::numbers::pi * boundary.cylinder->radius * boundary.cylinder->radius : wx * wy;
  double bound_volume = 0.0;
  for (const auto& s : assembly.shapes) bound_volume += 4.0 / 3.0 * std::numbers::pi * std::pow(bounding_radius(s), 3);
  double height = bound_volume / (scene.placement.column_fraction * area);

  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return bounding_radius(assembly.shapes[a]) > bounding_radius(assembly.shapes[b]);
  });

  const double cell = 2.0 * st.max_bounding + gap;
  const int ncx = std::max(1, int(wx / cell)), ncy = std::max(1, int(wy / cell));
  const double cx = wx / ncx, cy = wy / ncy;
  auto key = [](std::int64_t ix, std::int64_t iy, std::int64_t iz) {
    return (ix & 0x1FFFFF) | ((iy & 0x1FFFFF) << 21) | ((iz & 0x1FFFFF) << 42);
  };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  std::vector<Vec3> centre(n);
  std::vector<Pose> poses(n);
  std::vector<char> placed(n, 0);
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 0xD1B54A32D192ED03ULL);
  const Vec3 lo = boundary.domain.lower;
  ContactOptions narrow;
  narrow.relative_tolerance = 1e-9;

  for (std::size_t idx : order) {
    const PolyEllipsoid& sh = assembly.shapes[idx];
    const double r = bounding_radius(sh);
    const bool sphere = sh.kind() == ShapeKind::sphere;
    int tries = 0;
    std::uint64_t total_tries = 0;
    for (;;) {
      if (++tries > scene.placement.max_tries) {
        height *= 1.02;
        tries = 0;
      }
      if (++total_tries > 1000ull * std::uint64_t(scene.placement.max_tries))
        throw std::runtime_error("dem placement: cannot place particle id " + std::to_string(assembly.ids[idx]) +
                                 " (bounding radius " + std::to_string(r) + " m) in the container");
      Vec3 c;
      if (cylinder) {
        const double rc = boundary.cylinder->radius - r - gap;
        if (rc <= 0.0) throw std::invalid_argument("dem placement: particle wider than the cylinder");
        double px, py;
        do {
          px = (2.0 * uniform01(rng) - 1.0) * rc;
          py = (2.0 * uniform01(rng) - 1.0) * rc;
        } while (px * px + py * py > rc * rc);
        c.x() = boundary.cylinder->centre_x + px;
        c.y() = boundary.cylinder->centre_y + py;
      } else if (periodic) {
        c.x() = lo.x() + uniform01(rng) * wx;
        c.y() = lo.y() + uniform01(rng) * wy;
      } else {
        const double span_x = wx - 2.0 * (r + gap), span_y = wy - 2.0 * (r + gap);
        if (span_x <= 0.0 || span_y <= 0.0) throw std::invalid_argument("dem placement: particle wider than the box");
        c.x() = lo.x() + r + gap + uniform01(rng) * span_x;
        c.y() = lo.y() + r + gap + uniform01(rng) * span_y;
      }
      const double zspan = std::max(height, 2.0 * r) - 2.0 * r;
      c.z() = lo.z() + z0 + r + uniform01(rng) * zspan;
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      if (!sphere) q = uniform_quaternion(uniform01(rng), uniform01(rng), uniform01(rng));
      const Pose pose(c - q * sh.centroid(), q);

      const std::int64_t ix = std::int64_t(std::floor((c.x() - lo.x()) / cx));
      const std::int64_t iy = std::int64_t(std::floor((c.y() - lo.y()) / cy));
      const std::int64_t iz = std::int64_t(std::floor((c.z() - lo.z()) / cell));
      bool ok = true;
      for (std::int64_t dx = -1; dx <= 1 && ok; ++dx)
        for (std::int64_t dy = -1; dy <= 1 && ok; ++dy)
          for (std::int64_t dz = -1; dz <= 1 && ok; ++dz) {
            std::int64_t jx = ix + dx, jy = iy + dy;
            if (periodic) {
              jx = ((jx % ncx) + ncx) % ncx;
              jy = ((jy % ncy) + ncy) % ncy;
            }
            const auto it = grid.find(key(jx, jy, iz + dz));
            if (it == grid.end()) continue;
            for (std::uint32_t j : it->second) {
              Vec3 d = c - centre[j];
              if (periodic) {
                d.x() -= wx * std::round(d.x() / wx);
                d.y() -= wy * std::round(d.y() / wy);
              }
              const double rj = bounding_radius(assembly.shapes[j]);
              const double dmin = r + rj + gap;
              if (d.squaredNorm() >= dmin * dmin) continue;
              if (sphere && assembly.shapes[j].kind() == ShapeKind::sphere) {
                ok = false;
                break;
              }
              // Bounding spheres overlap: ask the narrow phase whether the bodies keep the gap.
              Pose pj = poses[j];
              pj.position += (c - centre[j]) - d;  // periodic image of j next to the candidate
              const ContactResult res = contact_analytic(sh, pose, assembly.shapes[j], pj, narrow);
              if (res.overlap || res.penetration > -gap || res.status == ContactStatus::failed) {
                ok = false;
                break;
              }
            }
          }
      if (!ok) continue;
      centre[idx] = c;
      poses[idx] = pose;
      placed[idx] = 1;
      grid[key(periodic ? ((ix % ncx) + ncx) % ncx : ix, periodic ? ((iy % ncy) + ncy) % ncy : iy, iz)].push_back(
          std::uint32_t(idx));
      break;
    }
  }
  Packing out = assembly;
  out.poses = poses;
  out.domain = boundary.domain;
  return out;
}

DepositionResult run_deposition(const DemScene& scene, const std::function<void(const DemProgress&)>& progress,
                                const std::function<void(const DemSystem&, int)>& frame) {
  scene.validate();
  Packing assembly;
  if (scene.assembly_file) {
    assembly = read_packing(*scene.assembly_file);
  } else {
    assembly = make_assembly(scene.assembly);
  }
  const DemBoundary boundary = make_dem_boundary(scene, assembly);
  const Packing initial = place_in_column(assembly, scene, boundary, scene.assembly.seed);
  return run_deposition(scene, initial, boundary, progress, frame);
}

DepositionResult run_deposition(const DemScene& scene, const DepositionObserver& observer, RestOutcome& outcome) {
  scene.validate();
  const Packing assembly = scene.assembly_file ? read_packing(*scene.assembly_file) : make_assembly(scene.assembly);
  const DemBoundary boundary = make_dem_boundary(scene, assembly);
  const Packing initial = place_in_column(assembly, scene, boundary, scene.assembly.seed);
  return run_deposition(scene, initial, boundary, observer, outcome);
}

DepositionResult run_deposition(const DemScene& scene, const Packing& initial, const DemBoundary& boundary,
                                const std::function<void(const DemProgress&)>& progress,
                                const std::function<void(const DemSystem&, int)>& frame) {
  DepositionObserver obs;
  obs.progress = progress;
  obs.frame = frame;
  RestOutcome outcome;
  return run_deposition(scene, initial, boundary, obs, outcome);
}

namespace {

/// Per-grain kinetic state of one check.
struct Kinetics {
  std::vector<double> ratio;  ///< KE_i / (m_i g r_i)
  std::vector<double> speed;  ///< sqrt(2 KE_i / m_i), m/s
};

void measure(const DemSystem& sys, const std::vector<double>& radius, double g, Kinetics& k) {
  const std::size_t n = sys.size();
  k.ratio.resize(n);
  k.speed.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double m = sys.mass(i);
    const double ke = 0.5 * m * sys.velocity(i).squaredNorm() +
                      0.5 * sys.angular_velocity(i).dot(sys.angular_momentum(i));
    k.ratio[i] = g > 0.0 ? ke / (m * g * radius[i]) : 0.0;
    k.speed[i] = std::sqrt(std::max(0.0, 2.0 * ke / m));
  }
}

/// Contacts per particle (particles, walls) and whether one of the walls is the floor (wall 0).
struct ContactCounts {
  std::vector<int> particles, walls;
  std::vector<char> floor;
};

ContactCounts count_contacts(const DemSystem& sys, const Packing& initial) {
  const std::size_t n = initial.size();
  std::unordered_map<std::int64_t, std::uint32_t> index;
  index.reserve(n);
  for (std::size_t i = 0; i < n; ++i) index.emplace(initial.ids[i], std::uint32_t(i));
  ContactCounts c;
  c.particles.assign(n, 0);
  c.walls.assign(n, 0);
  c.floor.assign(n, 0);
  for (const ContactRecord& r : sys.contacts()) {
    const auto a = index.find(r.id_a);
    if (a == index.end()) continue;
    if (r.wall >= 0) {
      ++c.walls[a->second];
      if (r.wall == 0) c.floor[a->second] = 1;
    } else {
      ++c.particles[a->second];
      const auto b = index.find(r.id_b);
      if (b != index.end()) ++c.particles[b->second];
    }
  }
  return c;
}

}  // namespace

std::vector<MovingGrain> moving_grains(const DemSystem& sys, const Packing& initial, double speed, double gravity,
                                       std::size_t limit) {
  const std::size_t n = sys.size();
  std::vector<double> radius(n);
  double top = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    radius[i] = bounding_radius(initial.shapes[i]);
    top = std::max(top, sys.centroid(i).z());
  }
  Kinetics k;
  measure(sys, radius, gravity, k);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < n; ++i)
    if (k.speed[i] >= speed) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return k.speed[a] > k.speed[b]; });
  if (order.size() > limit) order.resize(limit);
  std::vector<MovingGrain> out;
  if (order.empty()) return out;
  const ContactCounts c = count_contacts(sys, initial);
  for (std::size_t i : order) {
    MovingGrain m;
    m.id = initial.ids[i];
    m.height = top > 0.0 ? sys.centroid(i).z() / top : 0.0;
    m.speed = sys.velocity(i).norm();
    m.spin = sys.angular_velocity(i).norm();
    m.kinetic_ratio = k.ratio[i];  // KE / (m r): divided by g below
    m.particle_contacts = c.particles[i];
    m.wall_contacts = c.walls[i];
    m.on_floor = c.floor[i] != 0;
    out.push_back(m);
  }
  return out;
}

nlohmann::json rest_outcome_to_json(const RestOutcome& o) {
  nlohmann::json grains = nlohmann::json::array();
  for (const MovingGrain& m : o.moving_grains)
    grains.push_back({{"id", m.id},
                      {"height_over_bed_top", m.height},
                      {"speed", m.speed},
                      {"spin", m.spin},
                      {"kinetic_ratio", m.kinetic_ratio},
                      {"particle_contacts", m.particle_contacts},
                      {"wall_contacts", m.wall_contacts},
                      {"on_floor", m.on_floor}});
  return {{"reason", o.reason},
          {"mode", o.mode},
          {"rest_time", o.reason == "max_time" ? nlohmann::json(nullptr) : nlohmann::json(o.rest_time)},
          {"end_time", o.end_time},
          {"window_s", o.window},
          {"speed_threshold", o.speed_threshold},
          {"rattlers_allowed", o.rattlers_allowed},
          {"rattlers", o.rattlers},
          {"floor_rattlers", o.floor_rattlers},
          {"floor_rattlers_allowed", o.floor_rattlers_allowed},
          {"moving_at_end", o.moving},
          {"bed_kinetic_ratio", o.bed_kinetic_ratio},
          {"drift_over_r", o.drift_ratio},
          {"checks", o.checks},
          {"moving_grains", grains}};
}

DepositionResult run_deposition(const DemScene& scene, const Packing& initial, const DemBoundary& boundary,
                                const DepositionObserver& observer, RestOutcome& outcome) {
  DemSystem sys(initial, scene, boundary);
  if (observer.prepare) observer.prepare(sys);
  DepositionResult res;
  res.boundary = boundary;
  const std::size_t n = initial.size();
  std::vector<double> radius(n);
  double z_top = 0.0, r_mean = 0.0, d_mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    radius[i] = bounding_radius(initial.shapes[i]);
    z_top = std::max(z_top, sys.centroid(i).z() + radius[i]);
    r_mean += radius[i];
    d_mean += 2.0 * initial.shapes[i].max_semi_axis();
  }
  r_mean /= double(n);
  d_mean /= double(n);
  res.placement_height = z_top;
  const DemRestCriterion& rc = scene.rest;
  const bool robust = rc.mode == DemRestCriterion::Mode::rattlers;
  const double g = scene.effects.gravity ? scene.gravity : 0.0;
  // No rest check before the top of the column could have reached the floor.
  const double t_fall = g > 0.0 ? std::sqrt(2.0 * std::max(z_top, 0.0) / g) : 0.0;
  const double v_rest = rc.speed_ratio * std::sqrt(g * r_mean);
  const std::uint64_t check_steps =
      std::max<std::uint64_t>(1, std::uint64_t(std::llround(rc.check_interval / sys.time_step())));
  const double check_dt = double(check_steps) * sys.time_step();
  // The quiet window: the natural time of a grain, sqrt(r/g), times `window`; at least one check
  // interval (two checks, as the `all` mode).
  const double window = g > 0.0 ? std::max(rc.window * std::sqrt(r_mean / g), check_dt) : check_dt;
  // A bed of a few grains has no "rattler" to leave out: at least one only from 20 grains on.
  std::size_t allowed = 0;
  if (rc.rattler_fraction > 0.0)
    allowed = std::max<std::size_t>(std::size_t(std::floor(rc.rattler_fraction * double(n))), n >= 20 ? 1 : 0);
  outcome = RestOutcome{};
  outcome.mode = robust ? "rattlers" : "all";
  outcome.window = robust ? window : check_dt;
  outcome.speed_threshold = v_rest;
  outcome.rattlers_allowed = robust ? allowed : 0;

  const std::uint64_t frame_steps =
      scene.output.frame_interval > 0.0
          ? std::max<std::uint64_t>(1, std::uint64_t(std::llround(scene.output.frame_interval / sys.time_step())))
          : 0;
  int frame_no = 0;
  const auto& frame = observer.frame;
  const auto& progress = observer.progress;
  if (frame && frame_steps) frame(sys, frame_no++);
  auto wall0 = std::chrono::steady_clock::now();
  auto last_report = wall0;
  std::uint64_t last_steps = 0;
  // Mode all: two consecutive quiet checks.
  bool quiet_before = false;
  double quiet_since = 0.0;
  // Mode rattlers: the open window (start, positions at its start, grains left out).
  bool window_open = false;
  double window_start = 0.0;
  std::vector<Eigen::Vector3d> x0(n);
  std::vector<char> left_out(n, 0), candidate(n, 0);
  std::size_t left_count = 0;
  std::size_t left_floor = 0;  // of those, floor rattlers (classified when first left out)
  Kinetics kin;
  bool at_rest = false;
  double rest_at = 0.0;  // simulated time of the check at which the criterion held
  RestCheck last_check;
  while (sys.time() < rc.max_time) {
    std::uint64_t chunk = check_steps;
    if (frame_steps) chunk = std::min(chunk, frame_steps - sys.steps() % frame_steps);
    sys.step(chunk);
    if (frame_steps && frame && sys.steps() % frame_steps == 0) frame(sys, frame_no++);
    const auto now = std::chrono::steady_clock::now();
    if (progress && scene.output.progress_interval > 0.0 &&
        std::chrono::duration<double>(now - last_report).count() >= scene.output.progress_interval) {
      DemProgress p;
      p.time = sys.time();
      p.steps = sys.steps();
      p.steps_per_second = double(sys.steps() - last_steps) / std::chrono::duration<double>(now - last_report).count();
      double ke = 0.0;
      for (std::size_t i = 0; i < sys.size(); ++i) ke += 0.5 * sys.mass(i) * sys.velocity(i).squaredNorm();
      p.kinetic_energy = ke;
      p.moving = sys.moving_count(v_rest);
      p.particles = sys.size();
      progress(p);
      last_report = now;
      last_steps = sys.steps();
    }
    if (!(g > 0.0 && sys.time() > t_fall)) continue;

    RestCheck ck;
    ck.time = sys.time();
    ck.kinetic_ratio = sys.mean_kinetic_ratio();
    ck.max_speed = sys.max_speed();
    ck.all_quiet = ck.kinetic_ratio < rc.kinetic_ratio && ck.max_speed < v_rest;
    ++outcome.checks;

    // --- mode rattlers: the bed without its free rattlers, over a window -------------------------
    // A grain is left out of the bed at this check when it moves (s_i >= v_rest) while touching
    // at most rattler_contacts bodies, or, in an open window, when it drifted more than
    // displacement_ratio r_i from the window's start (slow rolling and spinning grains in the
    // floor layer; a drift alone is no motion of the bed unless many grains drift, which the
    // bound on the count catches). A moving grain with more contacts is the bed moving.
    measure(sys, radius, g, kin);
    std::size_t moving = 0, candidates = 0;
    double drift = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool mv = kin.speed[i] >= v_rest;
      moving += mv ? 1 : 0;
      bool cand = mv;
      if (window_open && !left_out[i]) {
        const double di = (sys.centroid(i) - x0[i]).norm() / radius[i];
        if (di > rc.displacement_ratio) cand = true;
        else drift = std::max(drift, di);
      }
      cand = cand && !(window_open && left_out[i]);
      candidate[i] = char(cand);
      candidates += cand ? 1 : 0;
    }
    ck.moving = moving;
    // Contacts of the candidates (one inspection pass, only when some grain moves or drifted).
    ContactCounts cc;
    const bool counted = moving > 0 || candidates > 0;
    if (counted) cc = count_contacts(sys, initial);
    // A floor rattler: touches the floor and at most rattler_contacts bodies in all (a grain lying
    // on the floor that rocks, rolls or spins there, free of the bed but for one touch). Rocking on
    // a curved face rolls without slip, which the Hertz-Mindlin + Coulomb law does not dissipate
    // (tests/dem/test_rest_rocking.cpp: a rocking half-dome keeps 99.5 % of its energy over
    // 10 s), so flat grains leave more of them than the 2 % bound: they have their own bound,
    // floor_rattler_fraction of the grains touching the floor.
    auto floor_free = [&](std::size_t i) {
      return counted && cc.floor[i] && cc.particles[i] + cc.walls[i] <= rc.rattler_contacts;
    };
    std::size_t floor_allowed = 0;
    if (counted && n >= 20) {
      std::size_t on_floor = 0;
      for (std::size_t i = 0; i < n; ++i) on_floor += cc.floor[i] ? 1 : 0;
      floor_allowed = std::size_t(std::floor(rc.floor_rattler_fraction * double(on_floor)));
    }
    std::size_t cand_floor = 0;
    for (std::size_t i = 0; i < n; ++i) cand_floor += candidate[i] && floor_free(i) ? 1 : 0;
    const std::size_t union_count = (window_open ? left_count : 0) + candidates;
    const std::size_t union_floor = (window_open ? left_floor : 0) + cand_floor;
    ck.left_out_union = union_count;
    ck.floor_rattlers = union_floor;
    ck.floor_rattlers_allowed = floor_allowed;
    // Quiet at this check, rattlers aside: all of them within the 2 % bound, or the floor rattlers
    // within theirs and the others within the 2 % bound (never stricter than the first alone).
    auto within = [&](std::size_t all, std::size_t on_floor_free) {
      return all <= allowed || (on_floor_free <= floor_allowed && all - on_floor_free <= allowed);
    };
    bool instant = within(union_count, union_floor);
    bool restart = false;  // quiet now, but too many grains drifted: restart
    if (!instant && window_open) {
      // Too many left out over the window: is it quiet if the window restarts here?
      std::size_t now_moving = 0, now_floor = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (kin.speed[i] >= v_rest) {
          ++now_moving;
          now_floor += floor_free(i) ? 1 : 0;
        }
      if (within(now_moving, now_floor)) {
        instant = true;
        restart = true;
        for (std::size_t i = 0; i < n; ++i) candidate[i] = char(kin.speed[i] >= v_rest);
      }
    }
    if (!instant) ck.why = "too_many";
    if (instant && moving > 0) {
      for (std::size_t i = 0; i < n; ++i)
        if (kin.speed[i] >= v_rest && cc.particles[i] + cc.walls[i] > rc.rattler_contacts) ++ck.moving_caged;
      instant = ck.moving_caged == 0;
      if (!instant) ck.why = "caged";
    }
    ck.drift_ratio = drift;
    double bed_ratio = 0.0, bed_speed = 0.0;
    std::size_t bed_n = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (candidate[i] || (window_open && !restart && left_out[i])) continue;
      bed_ratio += kin.ratio[i];
      bed_speed = std::max(bed_speed, kin.speed[i]);
      ++bed_n;
    }
    bed_ratio = bed_n ? bed_ratio / double(bed_n) : 0.0;
    ck.bed_kinetic_ratio = bed_ratio;
    ck.bed_max_speed = bed_speed;
    if (instant && bed_n == 0) ck.why = "empty";
    else if (instant && !(bed_ratio < rc.kinetic_ratio)) ck.why = "bed_kinetic";
    else if (instant && !(bed_speed < v_rest)) ck.why = "bed_speed";
    instant = instant && bed_n > 0 && bed_ratio < rc.kinetic_ratio && bed_speed < v_rest;
    if (instant && window_open && !restart) {
      for (std::size_t i = 0; i < n; ++i) left_out[i] = char(left_out[i] || candidate[i]);
      left_count = union_count;
      left_floor = union_floor;
    } else if (instant) {
      // Open (or restart, after too many grains drifted) the window at this check.
      window_open = true;
      window_start = sys.time();
      left_count = 0;
      left_floor = 0;
      for (std::size_t i = 0; i < n; ++i) {
        x0[i] = sys.centroid(i);
        left_out[i] = char(kin.speed[i] >= v_rest);
        left_count += std::size_t(left_out[i]);
        left_floor += left_out[i] && floor_free(i) ? 1 : 0;
      }
    } else {
      window_open = false;
      left_count = 0;
      left_floor = 0;
    }
    ck.bed_quiet = instant && window_open;
    ck.rattlers = window_open ? left_count : 0;
    ck.window_start = window_open ? window_start : -1.0;
    if (!at_rest) {
      if (!robust && ck.all_quiet && quiet_before) {
        at_rest = true;
        outcome.reason = "rest";
        outcome.rest_time = quiet_since;
      } else if (robust && window_open && sys.time() - window_start >= window * (1.0 - 1e-9)) {
        at_rest = true;
        outcome.reason = "rest_with_rattlers";
        outcome.rest_time = window_start;
      }
      if (ck.all_quiet && !quiet_before) quiet_since = sys.time();
      quiet_before = ck.all_quiet;
      if (at_rest) {
        ck.rest_reached = true;
        rest_at = sys.time();
        outcome.rattlers = robust ? left_count : 0;
        outcome.floor_rattlers = robust ? left_floor : 0;
        outcome.floor_rattlers_allowed = robust ? ck.floor_rattlers_allowed : 0;
        outcome.bed_kinetic_ratio = robust ? ck.bed_kinetic_ratio : ck.kinetic_ratio;
        outcome.drift_ratio = ck.drift_ratio;
      }
    }
    if (observer.check) observer.check(ck, sys);
    last_check = ck;
    if (at_rest && sys.time() >= rest_at + observer.run_on) break;
  }
  if (frame && frame_steps && sys.steps() % frame_steps != 0) frame(sys, frame_no++);
  outcome.end_time = sys.time();
  {
    std::vector<MovingGrain> mg = moving_grains(sys, initial, v_rest, g, n);
    outcome.moving = mg.size();
    if (mg.size() > 20) mg.resize(20);
    outcome.moving_grains = std::move(mg);
  }
  if (!at_rest) {
    outcome.rattlers = last_check.rattlers;
    outcome.floor_rattlers = last_check.floor_rattlers;
    outcome.floor_rattlers_allowed = last_check.floor_rattlers_allowed;
    outcome.bed_kinetic_ratio = last_check.bed_kinetic_ratio;
    outcome.drift_ratio = last_check.drift_ratio;
  }
  res.packing = sys.packing();
  res.contacts = sys.contacts();
  res.energy = sys.energy();
  res.timings = sys.timings();
  res.contact_counters = sys.contact_counters();
  res.composition = sys.composition();
  res.time_step = sys.time_step();
  res.rayleigh_time = sys.rayleigh_time();
  res.steps = sys.steps();
  res.simulated_time = sys.time();
  res.settled = at_rest;
  res.rest_time = at_rest ? outcome.rest_time : 0.0;
  res.mean_kinetic_ratio = sys.mean_kinetic_ratio();
  res.max_speed = sys.max_speed();
  double sum = 0.0, mx = 0.0;
  std::size_t cnt = 0;
  for (const auto& c : res.contacts)
    if (c.wall < 0) {
      sum += c.overlap / d_mean;
      mx = std::max(mx, c.overlap / d_mean);
      ++cnt;
    }
  res.mean_overlap_ratio = cnt ? sum / double(cnt) : 0.0;
  res.max_overlap_ratio = mx;
  return res;
}

}  // namespace grainpack
