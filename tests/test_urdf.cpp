#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <fstream>
#include <sstream>

#include "core/human/human.hpp"
#include "core/io/model_io.hpp"
#include "core/io/urdf.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::relDiff;

namespace {

// ABA of the native model and of its URDF export read back, on random states mapped
// between the two. Both are O(n) recursions over the same physical system; the only
// differences are the rpy round trip of placements (~1e-16) and, for spherical joints,
// the change to Euler-angle coordinates (a 3x3 solve, conditioned by 1/cos(pitch)).
// Returns the largest relative difference. `fold`: read the chains back as one joint
// (the default) or keep one body per URDF link.
double maxAbaMismatch(const Model& native, bool floating, unsigned seed, int states, const UrdfExportOptions& opt = {},
                      bool fold = true) {
  UrdfReadOptions ro;
  ro.floating_base = floating;
  ro.fold = fold;
  const Model urdf = readUrdf(writeUrdf(native, opt), ro);
  const UrdfStateMap map(native, urdf);
  Data dn(native), du(urdf);
  std::mt19937 rng(seed);
  double worst = 0.0;
  for (int s = 0; s < states; ++s) {
    const VecX q = native.randomConfiguration(rng);
    const VecX v = test::randomVector(rng, native.nv, 2.0);
    const VecX tau = test::randomVector(rng, native.nv, 20.0);
    VecX qu, vu;
    map.toUrdf(q, v, qu, vu);
    // tau maps like v's dual; identical on every joint except spherical ones, so only
    // use models without spherical joints for nonzero tau (see below).
    VecX tauu = VecX::Zero(urdf.nv);
    bool hasSpherical = false;
    for (const Joint& j : native.joints) hasSpherical = hasSpherical || j.type == JointType::Spherical;
    VecX taun = hasSpherical ? VecX::Zero(native.nv) : tau;
    if (!hasSpherical) tauu = tau;
    const VecX an = aba(native, dn, q, v, taun);
    VecX a;
    map.accelerationToNative(q, v, aba(urdf, du, qu, vu, tauu), a);
    worst = std::max(worst, relDiff(an, a));
  }
  return worst;
}

const char* kUrdf = R"(<?xml version="1.0"?>
<robot name="test">
  <link name="base">
    <inertial>
      <origin xyz="0.1 0 0.2" rpy="0 0 1.5707963267948966"/>
      <mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="slider"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="wheel"><inertial><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="sensor"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.5" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="2.0" effort="10" velocity="3"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="arm"/><child link="slider"/>
    <axis xyz="0 0 2"/>
    <limit lower="-0.1" upper="0.3" effort="10" velocity="1"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="slider"/><child link="wheel"/>
  </joint>
  <joint name="mount" type="fixed">
    <parent link="arm"/><child link="sensor"/>
  </joint>
</robot>
)";

void expectUrdfError(const std::string& xml, std::initializer_list<const char*> parts) {
  try {
    readUrdf(xml, false);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "message \"" << msg << "\" lacks \"" << p << "\"";
  }
}

using anthrodyn::test::replaced;

/// a and b are the same text but for numbers within `ulps` units in the last place of each
/// other (same tokens otherwise): the generated example's inertias, computed in code, round
/// differently under compilers that fuse different a b + c terms (GCC 12, clang 14: 1 ulp).
void expectSameTextUpToUlps(const std::string& a, const std::string& b, double ulps) {
  const char* pa = a.c_str();
  const char* pb = b.c_str();
  int numbers = 0;
  while (*pa && *pb) {
    const bool num_a = std::isdigit(static_cast<unsigned char>(*pa)) || (*pa == '-' && std::isdigit(pa[1]));
    const bool num_b = std::isdigit(static_cast<unsigned char>(*pb)) || (*pb == '-' && std::isdigit(pb[1]));
    if (num_a && num_b) {
      char *ea, *eb;
      const double x = std::strtod(pa, &ea), y = std::strtod(pb, &eb);
      ASSERT_LE(std::abs(x - y), ulps * std::numeric_limits<double>::epsilon() * std::max(std::abs(x), std::abs(y)))
          << "number " << numbers << ": " << std::string(pa, ea - pa) << " vs " << std::string(pb, eb - pb);
      pa = ea, pb = eb, ++numbers;
      continue;
    }
    ASSERT_EQ(*pa, *pb) << "text differs at byte " << (pa - a.c_str()) << ": \"" << std::string(pa).substr(0, 40)
                        << "\" vs \"" << std::string(pb).substr(0, 40) << "\"";
    ++pa, ++pb;
  }
  EXPECT_EQ(*pa, *pb) << "one text is longer";
  EXPECT_GT(numbers, 100);
}

/// Read options that keep one body per URDF link (no folding).
UrdfReadOptions unfolded(bool floating_base = false) {
  UrdfReadOptions o;
  o.floating_base = floating_base;
  o.fold = false;
  return o;
}

}  // namespace

TEST(Urdf, ImportsLinksJointsInertiaAndLimits) {
  const Model m = readUrdf(kUrdf, unfolded());
  ASSERT_EQ(m.nbodies(), 5);
  EXPECT_EQ(m.body_names, (std::vector<std::string>{"base", "arm", "slider", "wheel", "sensor"}));
  EXPECT_EQ(m.joints[0].type, JointType::Fixed);  // root welded to the world
  EXPECT_EQ(m.joints[1].type, JointType::Revolute);
  EXPECT_EQ(m.joints[2].type, JointType::Prismatic);
  EXPECT_EQ(m.joints[3].type, JointType::Revolute);  // continuous
  EXPECT_EQ(m.joints[4].type, JointType::Fixed);
  EXPECT_EQ(m.nv, 3);
  EXPECT_EQ(m.dof_names, (std::vector<std::string>{"shoulder", "slide", "spin"}));
  EXPECT_EQ(m.lower[0], -1.5);
  EXPECT_EQ(m.upper[0], 2.0);
  EXPECT_EQ(m.lower[2], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.joints[2].axes[0], Vec3(0, 0, 1));  // normalised
  EXPECT_EQ(m.joints[3].axes[0], Vec3(1, 0, 0));  // URDF default axis
  // Inertial frame rotated 90 deg about z: Ixx and Iyy swap in the link frame.
  const Mat3 Ic = m.inertia[0].inertiaAboutCom();
  EXPECT_NEAR(Ic(0, 0), 0.2, 1e-15);
  EXPECT_NEAR(Ic(1, 1), 0.1, 1e-15);
  EXPECT_NEAR(Ic(2, 2), 0.25, 1e-15);
  EXPECT_LT((m.inertia[0].com() - Vec3(0.1, 0, 0.2)).norm(), 1e-15);
  EXPECT_NEAR(m.inertia[1].inertiaAboutCom()(0, 1), 0.001, 1e-16);
  EXPECT_EQ(m.inertia[4].m, 0.0);
  // Joint origin rpy = (0.1, 0.2, 0.3): R = Rz(0.3) Ry(0.2) Rx(0.1).
  const Mat3 R = (Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(0.2, Vec3::UnitY()) *
                  Eigen::AngleAxisd(0.1, Vec3::UnitX())).toRotationMatrix();
  EXPECT_LT((m.Xtree[1].rotation() - R).norm(), 1e-15);
  EXPECT_EQ(m.Xtree[1].r, Vec3(0, 0, 0.5));

  const Model f = readUrdf(kUrdf, unfolded(true));
  EXPECT_EQ(f.joints[0].type, JointType::Free);
  EXPECT_EQ(f.nv, 9);

  // By default the massless sensor frame on its fixed joint is folded away (welded into
  // the arm); nothing else changes.
  FoldReport rep;
  UrdfReadOptions o;
  o.report = &rep;
  const Model folded = readUrdf(kUrdf, o);
  EXPECT_EQ(folded.body_names, (std::vector<std::string>{"base", "arm", "slider", "wheel"}));
  EXPECT_EQ(rep.removed_bodies, (std::vector<std::string>{"sensor"}));
  EXPECT_EQ(folded.dof_names, m.dof_names);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(folded.Xtree[i].E, m.Xtree[i].E);
}

TEST(Urdf, WorldRootLinkIsTheWorldFrame) {
  const char* xml = R"(<robot name="arm">
  <link name="world"/>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="shoulder" type="revolute">
    <parent link="world"/><child link="upper"/><origin xyz="0 0 1.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>)";
  const Model m = readUrdf(xml, false);
  ASSERT_EQ(m.nbodies(), 1);
  EXPECT_EQ(m.parent[0], -1);
  EXPECT_EQ(m.Xtree[0].r, Vec3(0, 0, 1.5));
  EXPECT_EQ(m.nv, 1);
  EXPECT_THROW(readUrdf(xml, true), std::invalid_argument);
  // A non-free root is exported with a world link and reads back the same way.
  const Model back = readUrdf(writeUrdf(m), false);
  EXPECT_EQ(writeModelJson(back), writeModelJson(m));
}

TEST(Urdf, HumanoidExportMatchesNativeDynamics) {
  const Model native = makeHumanoidTree();
  const Model urdf = readUrdf(writeUrdf(native), true);
  // 39 DOFs through 1-DOF chains: 16 bodies + 2 massless links per Euler joint (7) and
  // 1 per universal joint (4) in the file; folded back into 16 bodies on import.
  EXPECT_EQ(urdf.nv, native.nv);
  EXPECT_EQ(urdf.nbodies(), 16);
  EXPECT_EQ(readUrdf(writeUrdf(native), unfolded(true)).nbodies(), 16 + 14 + 4);
  // DOF names survive (URDF joints are named after DOFs), except the free root's.
  for (int d = 6; d < native.nv; ++d) EXPECT_EQ(urdf.dof_names[d], native.dof_names[d]);
  for (bool fold : {false, true}) {
    const double err = maxAbaMismatch(native, true, 7, 20, {}, fold);
    EXPECT_LT(err, 1e-10) << "fold " << fold;
    std::printf("humanoid native vs URDF (%s): max relative ABA difference %.3g\n",
                fold ? "chains folded on import" : "revolute chains", err);
  }
}

TEST(Urdf, AnthropometricHumanExportMatchesNativeDynamics) {
  // The 39-DOF human: free pelvis whose placement (standing height) is folded into the
  // URDF root's coordinates, Euler/universal joints as revolute chains with limits.
  for (const char* sex : {"male", "female"}) {
    HumanParams p;
    p.sex = sex;
    const Model native = buildHuman(p);
    const Model urdf = readUrdf(writeUrdf(native), true);
    EXPECT_EQ(urdf.nv, 39);
    for (int d = 6; d < native.nv; ++d) {
      EXPECT_EQ(urdf.dof_names[d], native.dof_names[d]);
      EXPECT_EQ(urdf.lower[d], native.lower[d]) << native.dof_names[d];
      EXPECT_EQ(urdf.upper[d], native.upper[d]) << native.dof_names[d];
    }
    for (bool fold : {false, true}) {
      const double err = maxAbaMismatch(native, true, 21, 20, {}, fold);
      EXPECT_LT(err, 1e-10) << sex << " fold " << fold;
      std::printf("human (%s) native vs URDF (%s): max relative ABA difference %.3g\n", sex,
                  fold ? "folded" : "revolute chains", err);
    }
  }
}

TEST(Urdf, RandomTreesExportMatchesNativeDynamics) {
  // Random trees use every joint type (free root, revolute, prismatic, universal, Euler
  // with random axes, spherical, fixed) and random placements (rpy round trip). The
  // differences track cond(M) (up to ~5e8 on these random states, near gimbal lock),
  // exactly as ABA vs CRBA on the native model do; 1e-10 is test_aba's bound.
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    const bool floating = seed % 2 == 1;
    const Model native = makeRandomTree(rng, 20, floating);
    for (bool fold : {false, true}) {
      const double err = maxAbaMismatch(native, floating, 100 + seed, 10, {}, fold);
      EXPECT_LT(err, 1e-10) << "seed " << seed << " fold " << fold;
      std::printf("random tree seed %u (%s): max relative ABA difference %.3g\n", seed, fold ? "folded" : "chains", err);
    }
  }
}

TEST(Urdf, SplitHumanoidMapsOntoItsFoldedImport) {
  // A native model with massless chain bodies (the split humanoid: 1-DOF joints only,
  // root = prismatic x, y, z + revolute z, x, y) exported and folded on import: its limb
  // chains become Euler / universal joints that span several native revolute joints;
  // UrdfStateMap maps the angles one to one all the same.
  const Model split = makeHumanoidTree(true);
  EXPECT_LT(readUrdf(writeUrdf(split), false).nbodies(), split.nbodies());
  for (bool fold : {false, true}) {
    const double err = maxAbaMismatch(split, false, 13, 10, {}, fold);
    EXPECT_LT(err, 1e-10) << "fold " << fold;
    std::printf("split humanoid native vs URDF (%s): max relative ABA difference %.3g\n", fold ? "folded" : "chains", err);
  }
}

TEST(Urdf, TinyInertiaOnMasslessLinksPerturbsLittle) {
  // MuJoCo needs positive mass on moving bodies. 1e-6 kg / 1e-9 kg m^2 on the 18
  // massless links of the humanoid export perturbs accelerations by about the added
  // inertia over the lightest segment's (hand, ~1e-3 kg m^2 about the wrist axes) times
  // the lever arms: measured ~2e-5 relative; the bound documents that order.
  const Model native = makeHumanoidTree();
  UrdfExportOptions opt;
  opt.massless_link_mass = 1e-6;
  opt.massless_link_inertia = 1e-9;
  const double err = maxAbaMismatch(native, true, 9, 10, opt);
  EXPECT_GT(err, 1e-12);  // it is a real perturbation...
  EXPECT_LT(err, 1e-4);   // ...but a small one
  std::printf("tiny inertia (1e-6 kg, 1e-9 kg m^2): max relative acceleration change %.3g\n", err);
}

TEST(Urdf, ExampleFileIsCurrent) {
  // data/models/humanoid.urdf = writeUrdf(makeHumanoidTree()) (anthrodyn example -o ...),
  // byte for byte but the last bits of a number (expectSameTextUpToUlps).
  std::ifstream in(test::sourcePath("data/models/humanoid.urdf"));
  std::ostringstream s;
  s << in.rdbuf();
  expectSameTextUpToUlps(s.str(), writeUrdf(makeHumanoidTree()), 4.0);
}

TEST(Urdf, ExportImportJsonRoundTripIsExact) {
  const Model urdf = readUrdf(writeUrdf(makeHumanoidTree()), true);
  const std::string j1 = writeModelJson(urdf);
  EXPECT_EQ(j1, writeModelJson(readModelJson(j1)));
}

TEST(Urdf, UrdfExportIsAFixpoint) {
  // export -> import -> export gives the same text (names, order and numbers stable).
  const Model native = makeHumanoidTree();
  const std::string u1 = writeUrdf(native);
  const Model m1 = readUrdf(u1, true);
  const Model m2 = readUrdf(writeUrdf(m1), true);
  EXPECT_EQ(writeModelJson(m1), writeModelJson(m2));
}

TEST(Urdf, UnexportableModelsAreRejected) {
  Model forest;
  forest.addBody(-1, Joint::free(), Transform(), Inertia::fromMassComInertia(1, Vec3::Zero(), Mat3::Identity()), "a", "ja");
  forest.addBody(-1, Joint::free(), Transform(), Inertia::fromMassComInertia(1, Vec3::Zero(), Mat3::Identity()), "b", "jb");
  EXPECT_THROW(writeUrdf(forest), std::invalid_argument);
}

TEST(Urdf, MalformedFilesNameElementAndLine) {
  const std::string U = kUrdf;
  expectUrdfError("<robot>\n<link name=\"a\">\n</robot>", {"line", "malformed XML"});
  expectUrdfError("<?xml version=\"1.0\"?>\n<model/>", {"line 2", "<model>", "<robot>"});
  expectUrdfError(replaced(U, "type=\"continuous\"", "type=\"planar\""), {"line 27", "<joint>", "planar", "not supported"});
  expectUrdfError(replaced(U, "<parent link=\"slider\"/>", "<parent link=\"slidr\"/>"), {"line 28", "<parent>", "slidr", "not defined"});
  expectUrdfError(replaced(U, "<mass value=\"2\"/>", "<mass value=\"two\"/>"), {"line 6", "<mass>", "two", "expected a number"});
  expectUrdfError(replaced(U, "<mass value=\"2\"/>", "<mass value=\"nan\"/>"), {"line 6", "finite"});
  expectUrdfError(replaced(U, "<mass value=\"2\"/>", ""), {"line 4", "<inertial>", "missing <mass"});
  expectUrdfError(replaced(U, "ixx=\"0.1\" ", ""), {"line 7", "<inertia>", "ixx"});
  expectUrdfError(replaced(U, "xyz=\"0 0 0.5\"", "xyz=\"0 0.5\""), {"line 18", "<origin>", "3 numbers"});
  expectUrdfError(replaced(U, "<parent link=\"arm\"/><child link=\"sensor\"/>", "<parent link=\"arm\"/><child link=\"wheel\"/>"),
                  {"<joint>", "wheel", "already has a parent"});
  expectUrdfError(replaced(U, "<joint name=\"mount\" type=\"fixed\">\n    <parent link=\"arm\"/><child link=\"sensor\"/>\n  </joint>", ""),
                  {"2 root links", "sensor"});
  expectUrdfError(replaced(U, "lower=\"-1.5\" upper=\"2.0\"", "lower=\"2.5\" upper=\"2.0\""), {"<limit>", "lower <= upper"});
  EXPECT_THROW(readUrdf("/nonexistent/robot.urdf", false), std::invalid_argument);
}
