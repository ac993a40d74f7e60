#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/human/human.hpp"
#include "core/io/model_io.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
template <class M>
bool sameM(const M& a, const M& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index k = 0; k < a.size(); ++k)
    if (!same(a.data()[k], b.data()[k])) return false;
  return true;
}

// Bit-for-bit comparison of everything a Model stores. With `inertia_ulps`, the
// rotational inertia about the origin (Ibar) may differ by that many units in the last
// place of the inertia's largest entry: a Model built in code can hold Ibar bits that
// no (CoM, CoM inertia) pair of doubles reproduces (see docs/model-format.md, "Exactness").
void expectBitIdentical(const Model& a, const Model& b, double inertia_ulps = 0.0) {
  ASSERT_EQ(a.nbodies(), b.nbodies());
  ASSERT_EQ(a.nq, b.nq);
  ASSERT_EQ(a.nv, b.nv);
  EXPECT_EQ(a.parent, b.parent);
  EXPECT_EQ(a.idx_q, b.idx_q);
  EXPECT_EQ(a.idx_v, b.idx_v);
  EXPECT_EQ(a.root, b.root);
  EXPECT_EQ(a.body_names, b.body_names);
  EXPECT_EQ(a.joint_names, b.joint_names);
  EXPECT_EQ(a.dof_names, b.dof_names);
  EXPECT_EQ(a.dof_body, b.dof_body);
  EXPECT_TRUE(sameM(a.lower, b.lower));
  EXPECT_TRUE(sameM(a.upper, b.upper));
  EXPECT_TRUE(sameM(a.gravity, b.gravity));
  for (int i = 0; i < a.nbodies(); ++i) {
    SCOPED_TRACE("body " + a.body_names[i]);
    EXPECT_EQ(a.joints[i].type, b.joints[i].type);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(sameM(a.joints[i].axes[k], b.joints[i].axes[k])) << "axis " << k;
    EXPECT_TRUE(sameM(a.Xtree[i].E, b.Xtree[i].E));
    EXPECT_TRUE(sameM(a.Xtree[i].r, b.Xtree[i].r));
    EXPECT_TRUE(same(a.inertia[i].m, b.inertia[i].m));
    EXPECT_TRUE(sameM(a.inertia[i].h, b.inertia[i].h));
    if (inertia_ulps == 0.0) {
      EXPECT_TRUE(sameM(a.inertia[i].Ibar, b.inertia[i].Ibar));
    } else {
      const double scale = a.inertia[i].inertiaAboutCom().cwiseAbs().maxCoeff() + a.inertia[i].Ibar.cwiseAbs().maxCoeff();
      EXPECT_LE((a.inertia[i].Ibar - b.inertia[i].Ibar).cwiseAbs().maxCoeff(),
                inertia_ulps * std::numeric_limits<double>::epsilon() * scale);
    }
    EXPECT_EQ(a.visuals[i].present, b.visuals[i].present);
    EXPECT_TRUE(sameM(a.visuals[i].center, b.visuals[i].center));
    EXPECT_TRUE(sameM(a.visuals[i].semi_axes, b.visuals[i].semi_axes));
  }
}

// A random tree decorated with limits, visuals and non-default gravity so that every
// field of the format is exercised.
Model decoratedRandomTree(unsigned seed, bool floating) {
  std::mt19937 rng(seed);
  Model m = makeRandomTree(rng, 30, floating);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (int d = 0; d < m.nv; ++d)
    if (m.dofHasCoordinate(d) && d % 2 == 0) {
      const double a = U(rng), b = U(rng);
      m.setLimits(d, std::min(a, b), std::max(a, b));
    }
  for (int i = 0; i < m.nbodies(); i += 3) {
    m.visuals[i].present = true;
    m.visuals[i].center = Vec3(U(rng), U(rng), U(rng));
    m.visuals[i].semi_axes = Vec3(U(rng), U(rng), U(rng)).cwiseAbs();
  }
  m.gravity = Vec3(U(rng), U(rng), -9.80665);
  return m;
}

// write -> read -> write is byte-identical and the second read is bit-identical to the
// first; the first read equals the original to `inertia_ulps` (0 = bit-identical). Read
// without folding (the file's bodies exactly); a model without massless bodies has
// nothing to fold and reads back the same with the default options too.
void expectRoundTrip(const Model& m, double inertia_ulps) {
  ModelReadOptions exact;
  exact.fold = false;
  const std::string f1 = writeModelJson(m);
  const Model m1 = readModelJson(f1, "f1", exact);
  expectBitIdentical(m, m1, inertia_ulps);
  const std::string f2 = writeModelJson(m1);
  EXPECT_EQ(f1, f2);
  expectBitIdentical(m1, readModelJson(f2, "f2", exact));
  bool massless = false;
  for (const Inertia& I : m.inertia) massless = massless || I.m == 0.0;
  if (!massless) expectBitIdentical(m1, readModelJson(f1, "f1"));
}

using anthrodyn::test::readText;

// A valid minimal model; the error tests each break one thing in it.
const char* kPendulumJson = R"({
  "format": "anthrodyn-model", "version": 1,
  "bodies": [
    {"name": "link", "parent": null,
     "joint": {"name": "hinge", "type": "revolute", "axis": [0, 1, 0]},
     "mass": 1.0, "com": [0, 0, -1], "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]}
  ]
})";

void expectError(const std::string& text, std::initializer_list<const char*> parts) {
  try {
    readModelJson(text, "bad.json");
    ADD_FAILURE() << "no exception for:\n" << text;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "message \"" << msg << "\" lacks \"" << p << "\"";
  }
}

using anthrodyn::test::replaced;

}  // namespace

TEST(ModelIo, HumanoidRoundTripIsExact) {
  expectRoundTrip(makeHumanoidTree(), 0.0);
  expectRoundTrip(makeHumanoidTree(true), 0.0);
}

TEST(ModelIo, AnthropometricHumanRoundTrip) {
  HumanParams p;
  p.sex = "female";
  p.height = 1.68;
  p.mass = 60;
  // Diagonal-free CoM offsets of the human's segments leave no cancellation: bit-identical.
  expectRoundTrip(buildHuman(p), 0.0);
  expectRoundTrip(buildScene({p, HumanParams()}), 0.0);
}

TEST(ModelIo, RandomTreesRoundTripIsExact) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    // Random full inertia tensors about offset CoMs: off-diagonal entries of Ibar that
    // come from cancellation may be unreachable; they are then off by at most one ulp
    // of the tensor's scale (2 allows for the scale estimate).
    expectRoundTrip(decoratedRandomTree(seed, seed % 3 != 0), 2.0);
  }
}

TEST(ModelIo, ExampleFilesAreCurrent) {
  // data/models/humanoid.json is makeHumanoidTree() written by this writer; reading it
  // gives the same Model (bit for bit but Ibar: makeHumanoidTree computes it in code, and
  // compilers round its a b + c terms differently, GCC 12 and clang 14 contracting different
  // ones into fused multiply-adds: 1 ulp here), and writing it again gives the same bytes.
  const std::string path = test::sourcePath("data/models/humanoid.json");
  const Model m = readModelJsonFile(path);
  expectBitIdentical(makeHumanoidTree(), m, 4.0);
  EXPECT_EQ(readText(path), writeModelJson(m));
}

TEST(ModelIo, PendulumFileMatchesAnalyticDynamics) {
  // theta'' = -m g l sin(theta) / (I_yy + m l^2) for the pendulum of data/models/pendulum.json
  // (m = 1 kg, l = 1 m, I_yy about the CoM = 1e-3 kg m^2). One ABA pass: ~1e-15 relative.
  const Model m = readModelJsonFile(test::sourcePath("data/models/pendulum.json"));
  ASSERT_EQ(m.nv, 1);
  Data d(m);
  VecX q(1), v(1), tau(1);
  q << 0.7;
  v << 0.0;
  tau << 0.0;
  const double expected = -1.0 * 9.81 * 1.0 * std::sin(0.7) / (1e-3 + 1.0);
  EXPECT_NEAR(aba(m, d, q, v, tau)[0], expected, 1e-12 * std::abs(expected));
  EXPECT_EQ(m.lower[0], -3.0);
  EXPECT_EQ(m.upper[0], 3.0);
  EXPECT_TRUE(m.visuals[0].present);
}

TEST(ModelIo, MinimalModelReads) {
  const Model m = readModelJson(kPendulumJson);
  EXPECT_EQ(m.nv, 1);
  EXPECT_EQ(m.dof_names[0], "hinge");
  EXPECT_EQ(m.gravity, Vec3(0, 0, -9.81));
  EXPECT_TRUE(m.Xtree[0].E.isIdentity());
}

TEST(ModelIo, NonUnitAxesAreNormalised) {
  const Model m = readModelJson(replaced(kPendulumJson, "[0, 1, 0]", "[0, 2, 0]"));
  EXPECT_EQ(m.joints[0].axes[0], Vec3(0, 1, 0));
}

TEST(ModelIo, SequenceAndAxesAreEquivalent) {
  const std::string a = replaced(kPendulumJson, R"("type": "revolute", "axis": [0, 1, 0])", R"("type": "euler", "sequence": "zxy")");
  const std::string b = replaced(kPendulumJson, R"("type": "revolute", "axis": [0, 1, 0])",
                                 R"("type": "euler", "axes": [[0, 0, 1], [1, 0, 0], [0, 1, 0]])");
  expectBitIdentical(readModelJson(a), readModelJson(b));
}

TEST(ModelIo, BadInputNamesPathAndExpectation) {
  const std::string P = kPendulumJson;
  expectError("{\"format\": \"anthrodyn-model\",\n \"version\": 1,\n \"bodies\": [}", {"bad.json", "malformed JSON", "line 3", "column"});
  expectError(replaced(P, "\"revolute\"", "\"hinge\""), {"bodies[0].joint.type", "hinge", "must be one of"});
  expectError(replaced(P, "\"com\": [0, 0, -1]", "\"com\": [0, -1]"), {"bodies[0].com", "array of 3 numbers"});
  expectError(replaced(P, "[0, 0.01, 0]", "[0, 0.01]"), {"bodies[0].inertia[1]", "array of 3 numbers"});
  expectError(replaced(P, "\"mass\": 1.0", "\"mass\": 1e999"), {"bad.json", "1e999", "finite"});
  expectError(replaced(P, "\"mass\": 1.0", "\"mass\": \"heavy\""), {"bodies[0].mass", "expected a number"});
  expectError(replaced(P, "\"mass\": 1.0", "\"mass\": -1.0"), {"bodies[0].mass", ">= 0"});
  expectError(replaced(P, "\"mass\": 1.0, ", ""), {"bodies[0].mass", "missing required field"});
  expectError(replaced(P, "\"parent\": null", "\"parent\": \"torso\""), {"bodies[0].parent", "torso", "no earlier body"});
  expectError(replaced(P, "\"mass\"", "\"mas\""), {"bodies[0].mas", "unknown field"});
  expectError(replaced(P, "\"axis\": [0, 1, 0]", "\"axis\": [0, 0, 0]"), {"bodies[0].joint.axis", "non-zero"});
  expectError(replaced(P, "\"axis\": [0, 1, 0]", "\"sequence\": \"y\""), {"bodies[0].joint.sequence", "not allowed"});
  expectError(replaced(P, "\"version\": 1", "\"version\": 2"), {"version", "expected 1"});
  expectError(replaced(P, "\"type\": \"revolute\", \"axis\": [0, 1, 0]", "\"type\": \"euler\", \"sequence\": \"zqy\""),
              {"bodies[0].joint.sequence", "x, y or z"});
  expectError(replaced(P, "\"type\": \"revolute\", \"axis\": [0, 1, 0]", "\"type\": \"universal\", \"sequence\": \"zxy\""),
              {"bodies[0].joint.sequence", "2 letters"});
  expectError(replaced(P, "\"axis\": [0, 1, 0]}", "\"axis\": [0, 1, 0], \"dofs\": [\"a\", \"b\"]}"),
              {"bodies[0].joint.dofs", "array of 1 DOFs"});
  expectError(replaced(P, "\"axis\": [0, 1, 0]}", "\"axis\": [0, 1, 0], \"dofs\": [{\"name\": \"a\", \"lower\": 1, \"upper\": 0}]}"),
              {"bodies[0].joint.dofs[0]", "lower <= upper"});
  expectError(replaced(P, "\"type\": \"revolute\", \"axis\": [0, 1, 0]}", "\"type\": \"spherical\", \"dofs\": [{\"name\": \"a\", \"lower\": 0}, \"b\", \"c\"]}"),
              {"bodies[0].joint.dofs[0]", "no scalar coordinate"});
  expectError(replaced(P, "\"mass\"", "\"placement\": {\"rotation\": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, \"mass\""),
              {"bodies[0].placement.rotation", "proper rotation"});
  expectError(replaced(P, "[0, 0, 0.001]", "[0, 0, 0.5]"), {"bodies[0]", "triangle inequality"});
  expectError(replaced(P, "[[0.01, 0, 0]", "[[0.01, 0.2, 0]"), {"bodies[0].inertia", "symmetric"});
  expectError(replaced(P, "\"anthrodyn-model\"", "\"urdf\""), {"format", "anthrodyn-model"});
  expectError("[1, 2]", {"(top level)", "expected an object"});
  expectError(replaced(P, "\"mass\": 1.0", "\"mass\": 1.0, \"mass\": 2.0"), {"duplicate field \"mass\""});
}

TEST(ModelIo, DuplicateNamesAreRejected) {
  std::string two = kPendulumJson;
  const std::string body = R"({"name": "link", "parent": "link",
     "joint": {"name": "hinge2", "type": "revolute", "axis": [0, 1, 0]},
     "mass": 1.0, "com": [0, 0, -1], "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]})";
  two = replaced(two, "0.001]]}\n", "0.001]]},\n" + body + "\n");
  expectError(two, {"bodies[1]", "link", "already used"});
}

TEST(ModelIo, MissingFileIsAnInvalidArgument) {
  EXPECT_THROW(readModelJsonFile("/nonexistent/model.json"), std::invalid_argument);
}

TEST(ModelIo, ConfigurationNamesCoverQ) {
  const Model m = makeHumanoidTree();
  const auto names = configurationNames(m);
  ASSERT_EQ(static_cast<int>(names.size()), m.nq);
  EXPECT_EQ(names[0], "pelvis_joint.px");
  EXPECT_EQ(names[6], "pelvis_joint.qw");
  EXPECT_EQ(names[7], m.dof_names[6]);
}
