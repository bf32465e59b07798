// The time loop, compiled once per composition of the contact law (contact_law.hpp) and per
// geometry (all spheres / general shapes). make_dem_stepper is the one dispatch: nothing inside
// the loops asks which physics is on.

#include "dem_state.hpp"
#include "reorder.hpp"

#include "grainpack/geometry/contact.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace grainpack::detail {
namespace {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// sin and cos of x. A time step turns a particle by far less than 0.05 rad, where the Taylor
/// series to x^7 / x^8 are exact to round-off (next terms < 0.05^9/9! = 5e-18 relative); libm's
/// sincos costs several times more and was ~4 % of a sphere deposition.
inline void sin_cos(double x, double& s, double& c) {
  if (std::abs(x) < 0.05) {
    // Horner form with the reciprocal factorial ratios as constants (no divisions).
    constexpr double s3 = 1.0 / 6.0, s5 = 1.0 / 20.0, s7 = 1.0 / 42.0;
    constexpr double c2 = 0.5, c4 = 1.0 / 12.0, c6 = 1.0 / 30.0, c8 = 1.0 / 56.0;
    const double x2 = x * x;
    s = x * (1.0 - x2 * s3 * (1.0 - x2 * s5 * (1.0 - x2 * s7)));
    c = 1.0 - x2 * c2 * (1.0 - x2 * c4 * (1.0 - x2 * c6 * (1.0 - x2 * c8)));
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

/// Restores |q| = 1. A step changes |q|^2 by round-off only (products of unit quaternions), where
/// one Newton step for 1/sqrt(n2) (1.5 - 0.5 n2) is exact to O((n2 - 1)^2): no sqrt, no division.
inline void renormalize(Quat& q) {
  const double n2 = q.squaredNorm();
  q.coeffs() *= std::abs(n2 - 1.0) < 1e-6 ? 1.5 - 0.5 * n2 : 1.0 / std::sqrt(n2);
}

/// q <- (rotation by the angle |w| dt about w) q, for the spheres' isotropic rotation. With
/// h = |w| dt / 2 the rotation quaternion is (cos h, (dt/2) sinc(h) w): for h < 0.05 both from
/// their series in h^2 (exact to round-off, as in sin_cos), so no square root or division.
inline void rotate_by(Quat& q, const Vec3& w, double dt) {
  const double h2 = 0.25 * dt * dt * w.squaredNorm();
  if (h2 == 0.0) return;
  double c, sinc;
  if (h2 < 0.0025) {
    constexpr double s3 = 1.0 / 6.0, s5 = 1.0 / 20.0, s7 = 1.0 / 42.0;
    constexpr double c2 = 0.5, c4 = 1.0 / 12.0, c6 = 1.0 / 30.0, c8 = 1.0 / 56.0;
    sinc = 1.0 - h2 * s3 * (1.0 - h2 * s5 * (1.0 - h2 * s7));
    c = 1.0 - h2 * c2 * (1.0 - h2 * c4 * (1.0 - h2 * c6 * (1.0 - h2 * c8)));
  } else {
    const double h = std::sqrt(h2);
    sinc = std::sin(h) / h;
    c = std::cos(h);
  }
  const Vec3 u = (0.5 * dt * sinc) * w;
  q = Quat(c, u.x(), u.y(), u.z()) * q;
  renormalize(q);
}

/// Rotation about body axis k by angle phi, as a quaternion.
inline Quat axis_rotation(int k, double phi) {
  double s, c;
  sin_cos(0.5 * phi, s, c);
  Quat r(c, 0.0, 0.0, 0.0);
  r.coeffs()[k] = s;  // coeffs() = (x, y, z, w)
  return r;
}

/// NO_SQUISH free rotation (Miller et al. 2002) over dt: body-axis sub-rotations 3,2,1,2,3.
/// Each sub-step rotates the frame by phi = h Lb_k / I_k about body axis k and the body-frame
/// angular momentum by -phi, which leaves the world angular momentum unchanged exactly.
inline void free_rotation(Quat& q, const Vec3& L_world, const Vec3& inertia, double dt, Vec3& w_world) {
  Vec3 lb = q.conjugate() * L_world;
  constexpr int axes[5] = {2, 1, 0, 1, 2};
  constexpr double frac[5] = {0.5, 0.5, 1.0, 0.5, 0.5};
  for (int s = 0; s < 5; ++s) {
    const int k = axes[s];
    const double phi = frac[s] * dt * lb[k] / inertia[k];
    double sn, c;
    sin_cos(phi, sn, c);
    // body vector rotated by -phi about axis k
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    const double la = lb[a], lbb = lb[b];
    lb[a] = c * la + sn * lbb;
    lb[b] = -sn * la + c * lbb;
    q = q * axis_rotation(k, phi);
  }
  renormalize(q);
  w_world = q * lb.cwiseQuotient(inertia);
}

/// Round-robin chunk sizes of the OpenMP loops whose work varies along the spatially sorted
/// arrays (pairs: contacts vs mere candidates; particles: the wall layers sit at the ends).
constexpr std::size_t kPairChunk = 2048;
constexpr std::size_t kParticleChunk = 512;

template <class S, bool kSpheres>
class Stepper final : public DemStepper, public PermutationListener {
  static constexpr bool kRotation = S::needs_rotation || !kSpheres;

 public:
  void particles_permuted() override {
    walls_stale_ = true;
    inv_inertia_.clear();
  }

  std::string name() const override {
    std::string n = kSpheres ? "spheres" : "general";
    n += "/hertz";
    if (S::damping) n += "+damping";
    if (S::friction) n += "+mindlin";
    if (S::rolling) n += "+rolling";
    if (!kRotation) n += "/no-rotation";
    return n;
  }

  void advance(DemState& s, bool measure) override {
    const auto t0 = Clock::now();
    kick_drift(s);
    const auto t1 = Clock::now();
    s.timings.integrate += std::chrono::duration<double>(t1 - t0).count();
    if (s.contacts_enabled) {
      maybe_rebuild(s);
      const auto t2 = Clock::now();
      s.timings.neighbour += std::chrono::duration<double>(t2 - t1).count();
      // The closing half kick is done in the per-particle pass of forces(), on the final force
      // of each particle: one pass over the arrays fewer per step (timed as forces).
      if (measure)
        forces<true, false, true>(s, s.dt, nullptr);
      else
        forces<false, false, true>(s, s.dt, nullptr);
      s.timings.forces += seconds_since(t2);
      if (!kick_finite_) report_non_finite(s);
    } else {
      body_forces_only(s);
      const auto t3 = Clock::now();
      kick(s);
      s.timings.integrate += seconds_since(t3);
    }
    s.time += s.dt;
    ++s.steps;
  }

  void prime(DemState& s) override {
    if (!s.contacts_enabled) {
      body_forces_only(s);
      return;
    }
    maybe_rebuild(s);
    forces<false, false>(s, 0.0, nullptr);
    for (auto& t : s.tally) t.damping = t.friction = t.rolling = 0.0;
  }

  void inspect(DemState& s, DissipationTally& tally, std::vector<ContactRecord>* records) override {
    if (!s.contacts_enabled) return;
    maybe_rebuild(s);
    // Save what a dry pass overwrites.
    const std::vector<Vec3> f = s.f, tq = s.tq;
    const std::vector<DissipationTally> saved = s.tally;
    forces<true, true>(s, 0.0, records);
    for (const auto& t : s.tally) tally.add(t);
    s.tally = saved;
    s.f = f;
    s.tq = tq;
  }

 private:
  // --- integration ------------------------------------------------------------------------------
  // The arrays are read through raw pointers: with the vectors' own operator[] GCC reloads each
  // data pointer from DemState after every store (it cannot rule out aliasing).
  void kick_drift(DemState& s) {
    const double dt = s.dt, h = 0.5 * dt;
    const std::size_t n = s.n;
    double max_disp2 = 0.0;
    Vec3* __restrict x = s.x.data();
    Vec3* __restrict v = s.v.data();
    Vec3* __restrict w = s.w.data();
    Vec3* __restrict L = s.L.data();
    Quat* __restrict q = s.q.data();
    Pose* __restrict pose = s.shape_pose.data();
    const Vec3* __restrict f = s.f.data();
    const Vec3* __restrict tq = s.tq.data();
    const double* __restrict inv_mass = s.inv_mass.data();
    const Vec3* __restrict inertia = s.inertia.data();
    const Vec3* __restrict x0 = s.x_at_build.data();
    const double* __restrict inv_inertia = sphere_inverse_inertia(s);
    const Vec3* __restrict c_body = s.c_body.data();
    const Quat* __restrict q_pb = s.q_pb.data();
#pragma omp parallel for num_threads(s.threads) schedule(static) reduction(max : max_disp2)
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += (h * inv_mass[i]) * f[i];
      x[i] += dt * v[i];
      if constexpr (kRotation) {
        if constexpr (kSpheres) {
          w[i] += (h * inv_inertia[i]) * tq[i];
          rotate_by(q[i], w[i], dt);
        } else {
          L[i] += h * tq[i];
          free_rotation(q[i], L[i], inertia[i], dt, w[i]);
          const Quat qs = q[i] * q_pb[i].conjugate();
          pose[i] = Pose(x[i] - qs * c_body[i], qs);
        }
      }
      const double d2 = (x[i] - x0[i]).squaredNorm();
      if (d2 > max_disp2) max_disp2 = d2;
    }
    if (max_disp2 > s.margin * s.margin) s.need_build = true;
  }

  void kick(DemState& s) {
    const double h = 0.5 * s.dt;
    const std::size_t n = s.n;
    bool finite = true;
    const Vec3* __restrict x = s.x.data();
    Vec3* __restrict v = s.v.data();
    Vec3* __restrict w = s.w.data();
    Vec3* __restrict L = s.L.data();
    const Quat* __restrict q = s.q.data();
    const Vec3* __restrict f = s.f.data();
    const Vec3* __restrict tq = s.tq.data();
    const double* __restrict inv_mass = s.inv_mass.data();
    const Vec3* __restrict inertia = s.inertia.data();
    const double* __restrict inv_inertia = sphere_inverse_inertia(s);
#pragma omp parallel for num_threads(s.threads) schedule(static) reduction(&& : finite)
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += (h * inv_mass[i]) * f[i];
      if constexpr (kRotation) {
        if constexpr (kSpheres) {
          w[i] += (h * inv_inertia[i]) * tq[i];
        } else {
          L[i] += h * tq[i];
          w[i] = q[i] * (q[i].conjugate() * L[i]).cwiseQuotient(inertia[i]);
        }
      }
      // Summed rather than branched on: NaN or infinity anywhere makes the sum non-finite.
      const double probe = x[i].sum() + v[i].sum();
      finite = finite && std::isfinite(probe);
    }
    if (!finite) report_non_finite(s);
  }

  /// Throws naming the first particle whose position or velocity is not finite (if any).
  static void report_non_finite(const DemState& s) {
    for (std::size_t i = 0; i < s.n; ++i)
      if (!s.x[i].allFinite() || !s.v[i].allFinite())
        throw std::runtime_error("dem: particle id " + std::to_string(s.ids[i]) +
                                 " has a non-finite position or velocity at t = " + std::to_string(s.time) +
                                 " s (step " + std::to_string(s.steps) + "); reduce the time step");
  }

  // --- broad phase --------------------------------------------------------------------------------
  void maybe_rebuild(DemState& s) {
    if (!s.need_build) return;
    s.need_build = false;
    ++s.timings.neighbour_builds;
    const Domain& dom = s.boundary.domain;
    if (s.periodic) {
      for (std::size_t i = 0; i < s.n; ++i)
        for (int k = 0; k < 3; ++k)
          if (dom.is_periodic(k)) {
            const double len = dom.upper[k] - dom.lower[k];
            const double shifted = s.x[i][k] - dom.lower[k];
            const double wrap = std::floor(shifted / len) * len;
            if (wrap != 0.0) {
              s.x[i][k] -= wrap;
              if constexpr (!kSpheres) s.shape_pose[i].position[k] -= wrap;
            }
          }
    }
    s.x_at_build = s.x;
    // The broad phase parallelises with the default team size; hold it to the scene's thread
    // count (an oversubscribed OpenMP team spin-waits: 20x slower builds on a loaded machine).
    const int team = omp_get_max_threads();
    omp_set_num_threads(s.threads);
    s.search->build(s.x, s.radius, dom, s.margin);
    s.search->candidate_pairs(s.candidates);
    omp_set_num_threads(team);
    auto& c = s.candidates;
    auto key = [](const CandidatePair& p) { return (std::uint64_t(p.i) << 32) | p.j; };
    if (!std::is_sorted(c.begin(), c.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); }))
      std::sort(c.begin(), c.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
    // Carry the history of pairs that stay candidates (both lists sorted by (i, j)).
    const std::size_t m = c.size();
    std::vector<std::uint32_t> ni(m), nj(m);
    std::vector<Vec3> nshift(s.periodic ? m : 0);
    std::vector<Vec3> nshear(S::friction ? m : 0, Vec3::Zero());
    std::vector<Vec3> nnormal(kSpheres ? 0 : m, Vec3::Zero());
    std::size_t o = 0;
    const std::size_t old = s.pi.size();
    for (std::size_t p = 0; p < m; ++p) {
      ni[p] = c[p].i;
      nj[p] = c[p].j;
      if (s.periodic) nshift[p] = c[p].shift;
      const std::uint64_t k = key(c[p]);
      while (o < old && ((std::uint64_t(s.pi[o]) << 32) | s.pj[o]) < k) ++o;
      if (o < old && ((std::uint64_t(s.pi[o]) << 32) | s.pj[o]) == k) {
        if constexpr (S::friction) nshear[p] = s.shear[o];
        if constexpr (!kSpheres) nnormal[p] = s.prev_normal[o];
      }
    }
    s.pi.swap(ni);
    s.pj.swap(nj);
    s.pshift.swap(nshift);
    s.shear.swap(nshear);
    s.prev_normal.swap(nnormal);
    walls_stale_ = true;
  }

  // --- walls near each particle -----------------------------------------------------------------
  // Between two builds no particle moves more than the margin (kick_drift's criterion), so a
  // (particle, wall) with gap >= r + 2 margin at the build cannot touch before the next one: the
  // wall loop visits only the rest (in a deposition, the few particles along the walls and the
  // floor instead of n x walls gap tests, loads and history stores per step). Computed from
  // x_at_build, hence valid until the next build whatever happens in between (a permutation only
  // renumbers: recomputed then). The history of a far pair is zeroed here, as the per-step pass
  // would have done on its first step.
  void refresh_walls(DemState& s) {
    walls_stale_ = false;
    const std::size_t n = s.n;
    const std::size_t nplanes = s.boundary.planes.size();
    const std::size_t nw = std::size_t(s.walls);
    wall_begin_.assign(n + 1, 0);
    wall_list_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      wall_begin_[i] = std::uint32_t(wall_list_.size());
      const Vec3& xi = s.x_at_build[i];
      const double reach = s.radius[i] + 2.0 * s.margin;
      for (std::size_t w = 0; w < nw; ++w) {
        double gap;
        if (w < nplanes) {
          const Plane& pl = s.boundary.planes[w];
          gap = pl.normal.dot(xi) - pl.offset;
        } else {
          const CylinderWall& cw = *s.boundary.cylinder;
          gap = cw.radius - std::hypot(xi.x() - cw.centre_x, xi.y() - cw.centre_y);
        }
        if (gap < reach) {
          wall_list_.push_back(std::uint32_t(w));
        } else if constexpr (S::friction) {
          Vec3& hist = s.wall_shear[i * nw + w];
          if (hist.x() != 0.0 || hist.y() != 0.0 || hist.z() != 0.0) hist.setZero();
        }
      }
    }
    wall_begin_[n] = std::uint32_t(wall_list_.size());
  }

  // --- forces ---------------------------------------------------------------------------------------
  void body_forces_only(DemState& s) {
    for (std::size_t i = 0; i < s.n; ++i) {
      s.f[i] = s.mass[i] * s.g;
      s.tq[i].setZero();
    }
  }

  /// Pair contact p, accumulating into f/tq (this thread's buffers).
  template <bool kMeasure, bool kDry>
  static inline void pair_contact(DemState& s, std::size_t p, double dt, Vec3* f, Vec3* tq, DissipationTally& tally,
                                  ContactCounters& counters, std::vector<ContactRecord>* records) {
    const std::uint32_t i = s.pi[p], j = s.pj[p];
    Vec3 xj = s.x[j];
    if (s.periodic) xj += s.pshift[p];
    const Vec3 d = xj - s.x[i];
    const double rs = s.radius[i] + s.radius[j];
    const double d2 = d.squaredNorm();
    if (d2 >= rs * rs) {
      // Most candidates are apart and their spring already zero: test before storing, so that
      // their cache lines stay clean.
      if constexpr (S::friction && !kDry)
        if (s.shear[p].x() != 0.0 || s.shear[p].y() != 0.0 || s.shear[p].z() != 0.0) s.shear[p].setZero();
      return;
    }
    ContactKinematics k;
    Vec3 arm_i, arm_j;
    Vec3 point;
    if constexpr (kSpheres) {
      const double dist = std::sqrt(d2);
      k.normal = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
      k.overlap = rs - dist;
      k.effective_radius = s.radius[i] * s.radius[j] / rs;
      arm_i = (s.radius[i] - 0.5 * k.overlap) * k.normal;
      arm_j = -(s.radius[j] - 0.5 * k.overlap) * k.normal;
      if constexpr (kDry) point = s.x[i] + arm_i;
    } else {
      ContactOptions opt;
      opt.relative_tolerance = s.scene.accuracy.contact_tolerance;
      opt.compute_curvatures = true;
      Vec3 warm = s.prev_normal[p];
      if (warm.squaredNorm() > 0.5) opt.initial_normal = &warm;
      Pose pj_pose = s.shape_pose[j];
      if (s.periodic) pj_pose.position += s.pshift[p];
      const ContactResult r = contact_analytic(s.shapes[i], s.shape_pose[i], s.shapes[j], pj_pose, opt, &counters);
      if constexpr (!kDry) s.prev_normal[p] = r.normal;
      if (!r.overlap || !(r.penetration > 0.0)) {
        if constexpr (S::friction && !kDry) s.shear[p].setZero();
        return;
      }
      k.normal = r.normal;
      k.overlap = r.penetration;
      // Mean-curvature radius 1/H at each witness point (ALGORITHMS §4.3), clamped for flat regions.
      const double ra = std::min(1.0 / std::max(r.curvature_a.mean(), 1e-300), s.radius_limit[i]);
      const double rb = std::min(1.0 / std::max(r.curvature_b.mean(), 1e-300), s.radius_limit[j]);
      k.effective_radius = ra * rb / (ra + rb);
      point = r.contact_point;
      arm_i = point - s.x[i];
      arm_j = point - xj;
    }
    k.effective_mass = s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]);
    k.v_rel = s.v[j] - s.v[i];
    if constexpr (kRotation) k.v_rel += s.w[j].cross(arm_j) - s.w[i].cross(arm_i);
    if constexpr (S::rolling) k.w_rel = s.w[j] - s.w[i];
    Vec3 sh = Vec3::Zero();
    if constexpr (S::friction) sh = s.shear[p];
    const ContactLawForce cf = evaluate_contact<S, kMeasure>(k, s.pp, sh, dt, tally);
    if constexpr (S::friction && !kDry) s.shear[p] = sh;
    if constexpr (kDry) {
      if (records) {
        records->push_back(ContactRecord{s.ids[i], s.ids[j], -1, point, k.normal, k.overlap, cf.normal_force,
                                         cf.tangential_force});
      }
      return;
    }
    f[i] -= cf.force;
    f[j] += cf.force;
    if constexpr (kRotation) {
      tq[i] -= arm_i.cross(cf.force);
      tq[j] += arm_j.cross(cf.force);
      if constexpr (S::rolling) {
        tq[j] += cf.rolling_torque;
        tq[i] -= cf.rolling_torque;
      }
    }
  }

  /// Wall contact of particle i with wall w (plane index, or planes.size() for the cylinder).
  template <bool kMeasure, bool kDry>
  static inline void wall_contact(DemState& s, std::size_t i, int w, const Plane& plane, double dt, Vec3& fi,
                                  Vec3& ti, DissipationTally& tally, std::vector<ContactRecord>* records) {
    const double gap = plane.normal.dot(s.x[i]) - plane.offset;  // centroid height above the wall
    Vec3& hist = s.wall_shear[i * s.walls + w];
    if (gap >= s.radius[i]) {
      if constexpr (S::friction && !kDry) hist.setZero();
      return;
    }
    ContactKinematics k;
    Vec3 arm;
    k.normal = -plane.normal;  // from the particle (A) into the wall (B)
    if constexpr (kSpheres) {
      k.overlap = s.radius[i] - gap;
      k.effective_radius = s.radius[i];  // flat wall: R* = r
      arm = (s.radius[i] - 0.5 * k.overlap) * k.normal;
    } else {
      ContactOptions opt;
      opt.compute_curvatures = true;
      const ContactResult r = contact_plane(s.shapes[i], s.shape_pose[i], plane, opt);
      if (!r.overlap || !(r.penetration > 0.0)) {
        if constexpr (S::friction && !kDry) hist.setZero();
        return;
      }
      k.overlap = r.penetration;
      k.effective_radius = std::min(1.0 / std::max(r.curvature_a.mean(), 1e-300), s.radius_limit[i]);
      arm = r.contact_point - s.x[i];
    }
    k.effective_mass = s.mass[i];
    k.v_rel = -s.v[i];
    if constexpr (kRotation) k.v_rel -= s.w[i].cross(arm);
    if constexpr (S::rolling) k.w_rel = -s.w[i];
    Vec3 sh = Vec3::Zero();
    if constexpr (S::friction) sh = hist;
    const ContactLawForce cf = evaluate_contact<S, kMeasure>(k, s.pw, sh, dt, tally);
    if constexpr (S::friction && !kDry) hist = sh;
    if constexpr (kDry) {
      if (records)
        records->push_back(ContactRecord{s.ids[i], -1 - w, w, s.x[i] + arm, k.normal, k.overlap, cf.normal_force,
                                         cf.tangential_force});
      return;
    }
    fi -= cf.force;
    if constexpr (kRotation) {
      ti -= arm.cross(cf.force);
      if constexpr (S::rolling) ti -= cf.rolling_torque;
    }
  }

  // flatten: the contact law and the Eigen expressions inline into the loop (GCC left
  // evaluate_contact and some 3-vector kernels out of line: 25 % of a sphere run in calls).
  /// kKick: also the closing half kick of the step on each particle's final force and torque
  /// (sets kick_finite_).
  template <bool kMeasure, bool kDry, bool kKick = false>
  [[gnu::flatten]] void forces(DemState& s, double dt, std::vector<ContactRecord>* records) {
    const int nthreads = kDry ? 1 : s.threads;
    const std::size_t n = s.n;
    const std::size_t np = s.pi.size();
    for (auto& t : s.tally) {
      t.elastic_normal = 0.0;
      t.elastic_tangential = 0.0;
    }
    // 1) pairs: thread t accumulates into its own buffers (thread 0 into f/tq), static schedule,
    //    so the sums are the same for a given thread count.
#pragma omp parallel num_threads(nthreads)
    {
      const int t = omp_get_thread_num();
      Vec3* f = t == 0 ? s.f.data() : s.tf[t].data();
      Vec3* tq = t == 0 ? s.tq.data() : s.ttq[t].data();
      std::fill(f, f + n, Vec3::Zero());
      if constexpr (kRotation) std::fill(tq, tq + n, Vec3::Zero());
      DissipationTally& tally = s.tally[t];
      ContactCounters& counters = s.counters[t];
      // Chunks dealt round-robin (still a fixed assignment for a thread count, so the sums stay
      // reproducible): the particles are in spatial order, and halves of the list would give one
      // thread the dense bed and the other the falling column.
#pragma omp for schedule(static, kPairChunk)
      for (std::size_t p = 0; p < np; ++p)
        pair_contact<kMeasure, kDry>(s, p, dt, f, tq, tally, counters, records);
    }
    // 2) per particle: reduce the thread buffers, add gravity and the walls near it.
    if (walls_stale_) refresh_walls(s);
    const std::size_t nplanes = s.boundary.planes.size();
    const bool cyl = s.boundary.cylinder.has_value();
    const CylinderWall cw = cyl ? *s.boundary.cylinder : CylinderWall{};
    const int wall_count = s.walls;
    const std::uint32_t* wall_begin = wall_begin_.data();
    const std::uint32_t* wall_list = wall_list_.data();
    const double h = 0.5 * s.dt;
    const double* inv_inertia = kKick ? sphere_inverse_inertia(s) : nullptr;
    bool finite = true;
#pragma omp parallel num_threads(nthreads) reduction(&& : finite)
    {
      const int t = omp_get_thread_num();
      DissipationTally& tally = s.tally[t];
#pragma omp for schedule(static, kParticleChunk)
      for (std::size_t i = 0; i < n; ++i) {
        Vec3 fi = s.f[i];
        Vec3 ti = kRotation ? s.tq[i] : Vec3::Zero();
        for (int u = 1; u < nthreads; ++u) {
          fi += s.tf[u][i];
          if constexpr (kRotation) ti += s.ttq[u][i];
        }
        fi += s.mass[i] * s.g;
        for (std::uint32_t k = wall_begin[i]; k < wall_begin[i + 1]; ++k) {
          const std::size_t w = wall_list[k];
          if (w < nplanes) {
            wall_contact<kMeasure, kDry>(s, i, int(w), s.boundary.planes[w], dt, fi, ti, tally, records);
            continue;
          }
          // The cylinder as the tangent plane at the particle's azimuth (exact for spheres).
          Vec3 radial(s.x[i].x() - cw.centre_x, s.x[i].y() - cw.centre_y, 0.0);
          const double rho = radial.norm();
          radial = rho > 0.0 ? Vec3(radial / rho) : Vec3::UnitX();
          Plane plane;
          plane.normal = -radial;
          plane.offset = -(radial.x() * cw.centre_x + radial.y() * cw.centre_y) - cw.radius;
          wall_contact<kMeasure, kDry>(s, i, wall_count - 1, plane, dt, fi, ti, tally, records);
        }
        if constexpr (!kDry) {
          s.f[i] = fi;
          if constexpr (kRotation) s.tq[i] = ti;
        }
        if constexpr (kKick) {
          Vec3& vi = s.v[i];
          vi += (h * s.inv_mass[i]) * fi;
          if constexpr (kRotation) {
            if constexpr (kSpheres) {
              s.w[i] += (h * inv_inertia[i]) * ti;
            } else {
              s.L[i] += h * ti;
              s.w[i] = s.q[i] * (s.q[i].conjugate() * s.L[i]).cwiseQuotient(s.inertia[i]);
            }
          }
          // Summed rather than branched on: NaN or infinity anywhere makes the sum non-finite.
          finite = finite && std::isfinite(s.x[i].sum() + vi.sum());
        }
      }
    }
    if constexpr (kKick) kick_finite_ = finite;
  }

  /// 1 / I of each sphere (isotropic), so that the kicks multiply instead of divide; rebuilt
  /// from DemState::inertia when empty (at the start and after a permutation).
  const double* sphere_inverse_inertia(const DemState& s) {
    if constexpr (kSpheres && kRotation) {
      if (inv_inertia_.size() != s.n) {
        inv_inertia_.resize(s.n);
        for (std::size_t i = 0; i < s.n; ++i) inv_inertia_[i] = 1.0 / s.inertia[i][0];
      }
    }
    return inv_inertia_.data();
  }
  std::vector<double> inv_inertia_;
  bool kick_finite_ = true;
  bool walls_stale_ = true;
  std::vector<std::uint32_t> wall_begin_;  ///< per particle (n + 1): its range in wall_list_
  std::vector<std::uint32_t> wall_list_;   ///< walls within reach of each particle at the last build
};

template <class Friction, class Damping, class Rolling>
std::unique_ptr<DemStepper> pick_geometry(bool spheres) {
  using S = Species<HertzNormal, Friction, Damping, Rolling>;
  if (spheres) return std::make_unique<Stepper<S, true>>();
  return std::make_unique<Stepper<S, false>>();
}

template <class Friction, class Damping>
std::unique_ptr<DemStepper> pick_rolling(bool rolling, bool spheres) {
  if (rolling) return pick_geometry<Friction, Damping, ConstantTorqueRolling>(spheres);
  return pick_geometry<Friction, Damping, NoRolling>(spheres);
}

template <class Friction>
std::unique_ptr<DemStepper> pick_damping(bool damping, bool rolling, bool spheres) {
  if (damping) return pick_rolling<Friction, RestitutionDamping>(rolling, spheres);
  return pick_rolling<Friction, NoDamping>(rolling, spheres);
}

}  // namespace

std::unique_ptr<DemStepper> make_dem_stepper(const DemEffects& e, bool all_spheres) {
  if (e.friction) return pick_damping<MindlinFriction>(e.damping, e.rolling_resistance, all_spheres);
  return pick_damping<NoFriction>(e.damping, e.rolling_resistance, all_spheres);
}

}  // namespace grainpack::detail
