// Inverse dynamics from motion capture: synthetic round trip (simulate -> BVH -> read ->
// retarget -> differentiate -> RNEA recovers the applied torques) of a motion supported at
// the pelvis (ground off), Newton's law for the external wrench on every frame, the residual
// left at the pelvis by the foot forces, the Lagrange route, the three real clips and the
// CSV. (Foot reactions themselves: tests/test_ground_reaction.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/crba.hpp"
#include "core/algorithms/integrators.hpp"
#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/momentum.hpp"
#include "core/mocap/mocap_dynamics.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A smooth controlled motion of the human: every joint DOF is driven by a PD law towards
/// a posture inside its range, tuned per DOF to 1.5 Hz with damping ratio 0.5 on M_dd
/// from CRBA at the start (Kp = M_dd w^2, Kd = 2 zeta w M_dd; the coupled modes are
/// faster, which the spectral bound below accounts for), and the environment pushes the
/// pelvis up with 0.6 of body weight (world-fixed direction). (Gains on the effective
/// inertia 1/(M^-1)_dd are too weak for the free-floating trunk: it folds under the lift.) Torques depend smoothly on the state only, so the
/// motion is smooth; they are recorded at every frame.
struct Synthetic {
  MatX Q, V, A, Tau;  // frames x (nq, nv, nv, nv)
  double dt = 1.0 / 120.0;
};

Synthetic simulate(const Model& m, double seconds) {
  Synthetic s;
  const int N = static_cast<int>(std::lround(seconds / s.dt)) + 1;
  Data data(m);
  VecX q = m.neutral(), v = VecX::Zero(m.nv), qt = m.neutral();
  for (int d = 6; d < m.nv; ++d) {
    const double lo = m.lower[d], hi = m.upper[d];
    q[m.qIndexOfDof(d)] = lo + 0.45 * (hi - lo);
    qt[m.qIndexOfDof(d)] = lo + (0.35 + 0.3 * std::abs(std::sin(1.7 * d))) * (hi - lo);
  }
  std::mt19937 rng(4);
  v = 0.3 * test::randomVector(rng, m.nv);
  const MatX M = crba(m, data, q);
  const double w = 2 * kPi * 1.5, zeta = 0.5;
  VecX kp(m.nv), kd(m.nv);
  for (int d = 0; d < m.nv; ++d) {
    kp[d] = d < 6 ? 0.0 : M(d, d) * w * w;
    kd[d] = d < 6 ? 0.0 : 2 * zeta * w * M(d, d);
  }
  const double lift = 0.6 * m.totalMass() * m.gravity.norm();
  auto torque = [&](const VecX& qq, const VecX& vv, VecX& tau) {
    tau.setZero(m.nv);
    for (int d = 6; d < m.nv; ++d) {
      const int iq = m.qIndexOfDof(d);
      tau[d] = kp[d] * (qt[iq] - qq[iq]) - kd[d] * vv[d];
    }
    // Root: world-vertical force through the pelvis origin, in pelvis coordinates.
    const Mat3 R = Quat(qq[6], qq[3], qq[4], qq[5]).toRotationMatrix();
    tau.segment<3>(3) = R.transpose() * Vec3(0, 0, lift);
  };
  IntegratorWorkspace ws(m);
  VecX tau(m.nv);
  auto fd = [&](const VecX& qq, const VecX& vv, VecX& qdd) {
    torque(qq, vv, tau);
    qdd = aba(m, data, qq, vv, tau);
  };
  s.Q.resize(N, m.nq);
  s.V.resize(N, m.nv);
  s.A.resize(N, m.nv);
  s.Tau.resize(N, m.nv);
  const int sub = 8;  // RK4 at 960 Hz: integration error far below the differentiation error
  for (int k = 0; k < N; ++k) {
    s.Q.row(k) = q.transpose();
    s.V.row(k) = v.transpose();
    torque(q, v, tau);
    s.Tau.row(k) = tau.transpose();
    s.A.row(k) = aba(m, data, q, v, tau).transpose();
    for (int j = 0; j < sub; ++j) stepRK4(m, ws, q, v, s.dt / sub, fd);
  }
  return s;
}

double rms(const MatX& x) { return std::sqrt(x.squaredNorm() / static_cast<double>(x.size())); }

}  // namespace

TEST(Mocap, SyntheticRoundTripRecoversAppliedTorques) {
  const Model m = buildHuman(HumanParams{});
  const Synthetic s = simulate(m, 2.0);
  const int N = static_cast<int>(s.Q.rows());
  // Write as BVH text (cm, 12 significant digits), read it back, run the pipeline.
  std::stringstream io;
  writeBvh(io, humanToBvh(m, s.Q, s.dt, BvhUnit::Centimeter));
  const BvhMotion b = parseBvh(io, "synthetic.bvh");
  MocapOptions opt;
  opt.retarget.unit = BvhUnit::Centimeter;
  opt.lagrange = true;
  opt.ground.enabled = false;  // the environment lifts the pelvis: no foot forces
  const MocapResult r = mocapInverseDynamics(m, b, opt);

  // 1. Kinematics survive the BVH text and retargeting to rounding.
  VecX d(m.nv);
  double eq = 0;
  for (int k = 0; k < N; ++k) {
    m.difference(s.Q.row(k).transpose(), r.retarget.q.row(k).transpose(), d);
    eq = std::max(eq, d.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(eq, 1e-9);

  // 2. The torque error is the differentiation error, nothing else: tau_id - tau_applied
  //    equals rnea(q, v_sg, a_sg) - rnea(q, v, a) (RNEA of the simulation's exact v, a
  //    reproduces the applied torques) up to the text rounding amplified by the SG
  //    weights (~1e-12 rad x 1/dt^2 ~ 1e-8 rad/s^2, i.e. < 1e-6 N m).
  Data data(m);
  MatX pred(N, m.nv);
  for (int k = 0; k < N; ++k) {
    const VecX q = s.Q.row(k).transpose();
    const VecX t_sg = rnea(m, data, q, r.v.row(k).transpose(), r.a.row(k).transpose());
    const VecX t_ex = rnea(m, data, q, s.V.row(k).transpose(), s.A.row(k).transpose());
    EXPECT_LT((t_ex - s.Tau.row(k).transpose()).cwiseAbs().maxCoeff(), 1e-8 * s.Tau.cwiseAbs().maxCoeff());
    pred.row(k) = (t_sg - t_ex).transpose();
  }
  const MatX err = r.tau - s.Tau;
  EXPECT_LT((err - pred).cwiseAbs().maxCoeff(), 1e-6);

  // 3. The differentiation error itself. Away from the ends (the window fully inside the
  //    clip) Savitzky-Golay is a linear time-invariant filter, so the acceleration error
  //    spectrum is (G_2(f) - 1) A(f), with G_2 the filter's response relative to the ideal
  //    second derivative (test_differentiate checks it on sinusoids). Predict the RMS error
  //    from the Hann-windowed spectrum of the exact accelerations and compare it with the
  //    measured (equally windowed) error: they must agree within a factor 2 (the window's
  //    leakage and the finite record make it approximate, not exact). This is the bound:
  //    the torque error is this acceleration error mapped through M(q) (step 2), so its
  //    RMS relative to the RMS torque must be below twice the predicted relative error too.
  const int h = r.half_width;
  const int Ni = r.interior_end - r.interior_begin;
  ASSERT_EQ(r.first_frame, 0);
  ASSERT_EQ(r.interior_begin, h);
  ASSERT_GT(Ni, 100);
  const SavitzkyGolay sg(h, opt.diff.order, s.dt);
  double e_pred = 0, meas = 0, sig = 0;
  for (int dof = 0; dof < m.nv; ++dof) {
    for (int kf = 0; kf < Ni; ++kf) {
      const double f = std::min(kf, Ni - kf) / (Ni * s.dt);
      double re = 0, im = 0;
      for (int n = 0; n < Ni; ++n) {
        const double win = 0.5 - 0.5 * std::cos(2 * kPi * n / (Ni - 1));
        const double x = win * s.A(h + n, dof), ph = 2 * kPi * kf * n / Ni;
        re += x * std::cos(ph);
        im -= x * std::sin(ph);
      }
      const double P = (re * re + im * im) / Ni;  // Parseval: sum_k P_k = sum_n (w x)^2
      e_pred += std::pow(1.0 - sg.relativeGain(2, f), 2) * P;
      sig += P;
    }
    for (int n = 0; n < Ni; ++n) {
      const double win = 0.5 - 0.5 * std::cos(2 * kPi * n / (Ni - 1));
      meas += std::pow(win * (r.a(h + n, dof) - s.A(h + n, dof)), 2);
    }
  }
  const double rel_pred = std::sqrt(e_pred / sig), rel_meas = std::sqrt(meas / sig);
  const MatX err_i = err.middleRows(h, Ni).rightCols(m.nv - 6);
  const double rel_tau = rms(err_i) / rms(s.Tau.middleRows(h, Ni).rightCols(m.nv - 6));
  std::cout << "SG half-width " << h << ", cut-off " << r.cutoff_hz << " Hz; interior relative RMS acceleration error "
            << rel_meas << " (predicted from the spectrum " << rel_pred << "), joint torque error " << rel_tau
            << " (max " << err_i.cwiseAbs().maxCoeff() << " N m of max " << s.Tau.rightCols(m.nv - 6).cwiseAbs().maxCoeff()
            << " N m); end frames max torque error " << err.topRows(h).cwiseAbs().maxCoeff() << " N m\n";
  EXPECT_LT(rel_meas, 2.0 * rel_pred);
  EXPECT_GT(rel_meas, 0.5 * rel_pred);
  EXPECT_LT(rel_tau, 2.0 * rel_pred);

  // 4. The root residual is the applied environment force (0.6 body weight, vertical).
  //    Its error is M (a_com error), bounded like the accelerations: 2 x predicted relative
  //    error of the (larger) RMS acceleration, times a generous 1 g of CoM acceleration scale.
  const double Wt = m.totalMass() * m.gravity.norm();
  for (int k = h; k < N - h; ++k) {
    EXPECT_NEAR(r.root_force_world(k, 2) / Wt, 0.6, 2.0 * rel_pred + 1e-3) << k;
    EXPECT_NEAR(r.root_force_world.row(k).head<2>().norm() / Wt, 0.0, 2.0 * rel_pred + 1e-3) << k;
  }

  //    And Newton for the whole body on every frame, ends included (an identity of any
  //    (q, v, a), so rounding only): F_root = M (a_com - g).
  for (int k = 0; k < N; ++k)
    EXPECT_LT((r.root_force_world.row(k).transpose() - m.totalMass() * (r.com_acc.row(k).transpose() - m.gravity)).norm(),
              1e-6 * Wt)
        << k;

  // 5. Lagrange multipliers with every DOF's acceleration prescribed give the same torques
  //    (both exact methods; 1e-8 relative covers the factorisation rounding).
  EXPECT_LT(r.lagrange_max_rel_diff, 1e-8);
}

TEST(Mocap, ExternalWrenchIsNewtonOnEveryFrame) {
  // F_ext(world) = M (a_com - g): checked against two independent quantities on every
  // frame of a real clip: the Newton-Euler sum of body momenta rates (com_acc) and the
  // central difference of computeMomentum along (v, a). Exact identities, so 1e-6 of
  // body weight covers rounding (and the O(delta^2) ~ 1e-10 difference error).
  const Model m = buildHuman(HumanParams{});
  const BvhMotion b = readBvh(test::sourcePath("data/mocap/cmu_02_01_walk.bvh"));
  const MocapResult r = mocapInverseDynamics(m, b, mocapOptionsFor(HumanParams{}));
  const double M = m.totalMass(), Wt = M * m.gravity.norm();
  Data data(m);
  const double delta = 1e-7;  // central difference: O(delta^2 |a|^3) and O(eps |h| / delta), both < 1e-6 N
  VecX qp(m.nq), qm(m.nq);
  for (int k = 0; k < r.q.rows(); ++k) {
    const Vec3 F = r.external_force_world.row(k).transpose();
    const Vec3 acom = r.com_acc.row(k).transpose();
    EXPECT_LT((F - M * (acom - m.gravity)).norm(), 1e-6 * Wt) << k;
    const VecX q = r.q.row(k).transpose(), v = r.v.row(k).transpose(), a = r.a.row(k).transpose();
    m.integrate(q, v, delta, qp);
    m.integrate(q, v, -delta, qm);
    computeMomentum(m, data, qp, v + delta * a);
    const Vec3 hp = linear(data.h0);
    computeMomentum(m, data, qm, v - delta * a);
    const Vec3 hm = linear(data.h0);
    const Vec3 hdot = (hp - hm) / (2 * delta);
    EXPECT_LT((F - (hdot - M * m.gravity)).norm(), 1e-6 * Wt) << k;
  }
}

TEST(Mocap, RealClipsGiveFiniteTorquesAndBodyWeightOnAverage) {
  const Model m = buildHuman(HumanParams{});
  const double Wt = m.totalMass() * m.gravity.norm();
  for (const char* file : {"data/mocap/cmu_02_01_walk.bvh", "data/mocap/pirouette.bvh",
                           "data/mocap/sfu_0005_Walking001.bvh"}) {
    const BvhMotion b = readBvh(test::sourcePath(file));
    MocapOptions opt = mocapOptionsFor(HumanParams{});
    opt.lagrange = true;
    const MocapResult r = mocapInverseDynamics(m, b, opt);
    ASSERT_TRUE(r.tau.allFinite()) << file;
    ASSERT_TRUE(r.root_force_world.allFinite()) << file;
    ASSERT_TRUE(r.external_force_world.allFinite()) << file;
    for (const auto& fr : r.joint_force)
      for (const Force& f : fr) ASSERT_TRUE(f.allFinite()) << file;
    // The internal forces balance every segment (Newton-Euler, body coordinates, about the
    // body origin): the force its joint transmits minus those it passes to its children, plus
    // the ground reaction on a foot, is I (a - g) + v x* I v, with v, a from forward kinematics
    // of the frame's (q, v, a) -- independently of the RNEA that produced them. A force in the
    // wrong frame, about the wrong point or from the wrong side of a joint breaks it.
    {
      Data d(m);
      const int foot_body[2] = {m.bodyIndex("r_foot"), m.bodyIndex("l_foot")};  // FootReactions order
      for (int k = r.interior_begin; k < r.interior_end; k += 25) {
        forwardKinematics(m, d, r.q.row(k).transpose(), r.v.row(k).transpose(), r.a.row(k).transpose());
        const auto& f = r.joint_force[k];
        double fmax = 0.0;
        for (const Force& fi : f) fmax = std::max(fmax, fi.norm());
        for (int i = 0; i < m.nbodies(); ++i) {
          Force net = f[i];
          for (int c = 0; c < m.nbodies(); ++c)
            if (m.parent[c] == i) net -= d.Xup[c].applyTransposeForce(f[c]);
          for (int ft = 0; ft < 2; ++ft)  // world wrench about the world origin -> body i
            if (i == foot_body[ft]) net += d.X0[i].applyForce(r.feet.wrench[ft].row(k).transpose());
          Motion g = Motion::Zero();
          g.tail<3>() = d.X0[i].rotation().transpose() * m.gravity;  // gravity in body coordinates
          const Force ne = m.inertia[i].apply(d.a[i] - g) + crossForce(d.v[i], m.inertia[i].apply(d.v[i]));
          EXPECT_LT((net - ne).norm(), 1e-9 * fmax) << file << " frame " << k << " " << m.body_names[i];
        }
      }
    }
    // Feet on the ground (walking, dancing): the environment carries the body weight on
    // average, since the mean vertical CoM acceleration over a clip is (v_end - v_0)/T ~ 0.
    // Statistics over the interior frames (centred windows; the ends are documented noisy).
    const int b0 = r.interior_begin, ni = r.interior_end - r.interior_begin;
    ASSERT_GT(ni, 100) << file;
    const double mean_fz = r.external_force_world.col(2).segment(b0, ni).mean() / Wt;
    EXPECT_NEAR(mean_fz, 1.0, 0.15) << file;
    // Joint torques of everyday motion stay below a few hundred N m.
    const double peak = r.tau.middleRows(b0, ni).rightCols(m.nv - 6).cwiseAbs().maxCoeff();
    EXPECT_LT(peak, 600.0) << file;
    // The Lagrange route, now with the foot forces as external forces, agrees with RNEA.
    EXPECT_LT(r.lagrange_max_rel_diff, 1e-8) << file;
    std::cout << file << ": unit " << bvhUnitName(r.retarget.unit) << ", scale " << r.retarget.scale << ", mean Fz/W "
              << mean_fz << ", Fz/W range [" << r.external_force_world.col(2).segment(b0, ni).minCoeff() / Wt << ", "
              << r.external_force_world.col(2).segment(b0, ni).maxCoeff() / Wt << "], trimmed " << r.first_frame
              << " + " << b.numFrames() - r.first_frame - r.q.rows() << ", peak joint torque " << peak
              << " N m, Lagrange vs RNEA " << r.lagrange_max_rel_diff << "\n";
  }
}

TEST(Mocap, ResidualIsWhatTheFeetLeave) {
  // RNEA with the foot wrenches applied: the root's residual in the world is the external
  // wrench minus the feet's, on every frame (force, and moment about the CoM), and the
  // joints above the pelvis do not see the feet at all (their torques are those of the run
  // without foot forces).
  const HumanParams p;
  const Model m = buildHuman(p);
  MocapOptions with = mocapOptionsFor(p), without = mocapOptionsFor(p);
  without.ground.enabled = false;
  const BvhMotion b = readBvh(test::sourcePath("data/mocap/cmu_02_01_walk.bvh"));
  const MocapResult r = mocapInverseDynamics(m, b, with), r0 = mocapInverseDynamics(m, b, without);
  const double Wt = m.totalMass() * m.gravity.norm();
  ASSERT_EQ(r.q.rows(), r0.q.rows());
  EXPECT_EQ(r0.feet.contact[0].sum() + r0.feet.contact[1].sum(), 0);
  int contact = 0;
  for (int k = 0; k < r.q.rows(); ++k) {
    Vec3 F = Vec3::Zero(), Mc = Vec3::Zero();
    const Vec3 c = r.com.row(k).transpose();
    for (int f = 0; f < 2; ++f) {
      const Vec3 ff = r.feet.wrench[f].block<1, 3>(k, 3).transpose(), n = r.feet.wrench[f].block<1, 3>(k, 0).transpose();
      F += ff;
      Mc += n - c.cross(ff);
      contact += r.feet.contact[f][k];
    }
    EXPECT_LT((r.root_force_world.row(k).transpose() - (r.external_force_world.row(k).transpose() - F)).norm(), 1e-9 * Wt) << k;
    EXPECT_LT((r.root_moment_com.row(k).transpose() - (r.external_moment_com.row(k).transpose() - Mc)).norm(), 1e-9 * Wt) << k;
    EXPECT_LT((r0.root_force_world.row(k) - r.external_force_world.row(k)).norm(), 1e-9 * Wt) << k;
    for (const char* d : {"lumbar_flexion", "neck_rotation", "r_shoulder_flexion", "l_elbow_flexion"})
      EXPECT_NEAR(r.tau(k, m.dofIndex(d)), r0.tau(k, m.dofIndex(d)), 1e-9) << k << " " << d;
  }
  EXPECT_GT(contact, r.q.rows());  // a walk: at least one foot down in every frame on average
}

TEST(Mocap, RunMocapWritesTheCsv) {
  const std::string out = std::string(::testing::TempDir()) + "mocap_sfu.csv";
  HumanParams p;
  p.sex = "female";
  p.height = 1.65;
  p.mass = 60;
  MocapRunInputs in;
  in.unit = "in";
  const std::string summary = runMocap(test::sourcePath("data/mocap/sfu_0005_Walking001.bvh"), p, in, out);
  EXPECT_NE(summary.find("unit: in (given)"), std::string::npos) << summary;
  EXPECT_NE(summary.find("r_ankle_dorsiflexion"), std::string::npos) << summary;  // the per-kg peaks table
  EXPECT_NE(summary.find("residual left at the pelvis"), std::string::npos) << summary;
  EXPECT_NE(summary.find("foot contact: r"), std::string::npos) << summary;
  std::ifstream csv(out);
  std::string line;
  int lines = 0;
  size_t cols = 0;
  std::vector<std::string> header;
  long tau_col = -1, per_kg_col = -1, fz_col = -1;
  while (std::getline(csv, line)) {
    const size_t c = static_cast<size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    std::vector<std::string> cells;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    if (lines == 0) {
      cols = c;
      header = cells;
      auto col = [&](const std::string& n) { return std::find(header.begin(), header.end(), n) - header.begin(); };
      tau_col = col("tau_r_knee_flexion");
      per_kg_col = col("tau_r_knee_flexion_per_kg");
      fz_col = col("r_foot_Fz_N");
      ASSERT_LT(static_cast<size_t>(per_kg_col), header.size());
      ASSERT_LT(static_cast<size_t>(fz_col), header.size());
      for (const char* n : {"l_foot_contact", "l_foot_measured", "l_foot_cop_x_m", "l_foot_Tz_Nm", "ext_Fz_N", "root_Fz_N",
                            "f_r_shank_fz_N_per_kg"})
        EXPECT_NE(std::find(header.begin(), header.end(), n), header.end()) << n;
    } else {
      EXPECT_NEAR(std::stod(cells[per_kg_col]), std::stod(cells[tau_col]) / p.mass, 1e-6) << "line " << lines + 1;
      EXPECT_GE(std::stod(cells[fz_col]), 0.0) << "line " << lines + 1;
    }
    EXPECT_EQ(c, cols) << "line " << lines + 1;
    ++lines;
  }
  EXPECT_EQ(lines, 271);  // header + 270 frames
  // time, interior + q (40) + v, a, tau, tau per kg (4 x 39) + root residual and external wrench
  // (2 x 6) + CoM (6) + 2 feet x 9 + 16 bodies x 6, absolute and per kg.
  EXPECT_EQ(cols, 2u + 40u + 156u + 12u + 6u + 18u + 192u);
  in.unit = "furlong";
  EXPECT_THROW(runMocap(test::sourcePath("data/mocap/sfu_0005_Walking001.bvh"), p, in, out), std::invalid_argument);
}
