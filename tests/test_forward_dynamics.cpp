// ForwardDynamics (core/algorithms/forward_dynamics.hpp): the one entry point that every caller
// choosing a method goes through. Each method against the dense reference computed here
// independently (M from CRBA, bias from RNEA, an Eigen LLT solve), names and parsing.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>

#include "core/algorithms/crba.hpp"
#include "core/algorithms/forward_dynamics.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::relDiff;

// Every method on random trees with every joint type and external forces: qdd = M^-1 (tau -
// bias + J^T fext), with M and bias (rnea with zero acceleration and the same fext) from a
// separate Data. 1e-9 relative: the same bound as Lagrange = ABA (test_lagrange), cond(M) up
// to ~1e5 on these trees.
TEST(ForwardDynamics, EveryMethodMatchesTheDenseSolveOnRandomTrees) {
  for (unsigned seed : {3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 12);
    const VecX q = model.randomConfiguration(rng);
    const VecX v = randomVector(rng, model.nv);
    const VecX tau = randomVector(rng, model.nv, 5.0);
    ExternalForces fext(model.nbodies());
    for (auto& f : fext) f = randomVector(rng, 6, 2.0);
    Data ref(model);
    const MatX M = crba(model, ref, q);
    const VecX b = biasForces(model, ref, q, v, &fext);
    const VecX expected = M.llt().solve(tau - b);
    for (Algorithm a : {Algorithm::ABA, Algorithm::CRBA, Algorithm::Lagrange}) {
      ForwardDynamics fd(model, a);
      EXPECT_EQ(fd.algorithm(), a);
      EXPECT_EQ(fd.lagrange() != nullptr, a == Algorithm::Lagrange);
      const VecX got = fd(model, q, v, tau, &fext);
      EXPECT_LT(relDiff(got, expected), 1e-9) << algorithmName(a) << " seed " << seed;
      ForwardDynamics moved = std::move(fd);  // the workspace moves with it
      EXPECT_LT(relDiff(moved(model, q, v, tau, &fext), expected), 1e-9) << algorithmName(a) << " after a move";
    }
  }
}

TEST(ForwardDynamics, NamesRoundTripAndBadNamesAreNamed) {
  ASSERT_EQ(algorithmNames().size(), 3u);
  for (const std::string& n : algorithmNames()) EXPECT_EQ(algorithmName(algorithmFromName(n)), n);
  try {
    algorithmFromName("featherstone");
    FAIL() << "an unknown name must throw";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("\"featherstone\""), std::string::npos) << m;
    EXPECT_NE(m.find("aba, crba, lagrange"), std::string::npos) << m;
  }
}

// Lagrange cannot take a massless body that is not folded away: the constructor says which.
TEST(ForwardDynamics, LagrangeRefusesAMasslessBodyByName) {
  Model m;
  m.addBody(-1, Joint::revolute(Vec3::UnitZ()), Transform(), Inertia(), "ghost", "j0");
  m.addBody(0, Joint::revolute(Vec3::UnitX()), Transform::translation(Vec3(0.1, 0, 0)),
            Inertia::fromMassComInertia(1.0, Vec3(0, 0, 0.2), Mat3::Identity() * 0.01), "arm", "j1");
  EXPECT_NO_THROW(ForwardDynamics(m, Algorithm::ABA));
  try {
    ForwardDynamics fd(m, Algorithm::Lagrange);
    FAIL() << "a massless body must be refused by Lagrange";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"ghost\""), std::string::npos) << e.what();
  }
}
