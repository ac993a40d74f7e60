// Range-of-motion limit active set: engage with the slack, pivot (release pulling limits, hold leaving ones; one
// least-index flip per tree) (limits.hpp).
#include <gtest/gtest.h>

#include "core/control/limits.hpp"
#include "core/multibody/sample_models.hpp"

using namespace anthrodyn;

namespace {

Model limitedHumanoid() {
  Model m = makeHumanoidTree();
  for (int d = 6; d < m.nv; ++d) m.setLimits(d, -0.5, 0.5);
  return m;
}

}  // namespace

TEST(Limits, EngageBeyondTheBoundWithTheSlack) {
  const Model m = limitedHumanoid();
  LimitActiveSet limits(m);
  VecX q = m.neutral(), v = VecX::Zero(m.nv);
  const double Tl = 0.002;
  auto qi = [&](int d) { return m.qIndexOfDof(d); };
  q[qi(7)] = 0.6;                         // beyond the upper bound: engages
  v[7] = 0.3;
  q[qi(8)] = -0.5 - 2 * kLimitSlackQ;     // beyond the lower bound by more than the slack
  q[qi(9)] = 0.5 + 0.5 * kLimitSlackQ;    // within the slack, at rest: rounding, no limit
  q[qi(10)] = 0.5 + 0.5 * kLimitSlackQ;   // within the slack but moving outward: engages
  v[10] = 2 * kLimitSlackV;
  q[qi(11)] = -0.5 - 0.5 * kLimitSlackQ;  // within the slack, moving inward: no limit
  v[11] = 1.0;
  q[qi(12)] = 0.7;                        // beyond, but prescribed by a control: untouched
  DofTargets t(m.nv);
  t.prescribed[12] = 1;
  t.qdd[12] = 4.0;
  t.tau[7] = 1.5;  // a torque control under the limit keeps its applied torque
  EXPECT_EQ(limits.engage(m, q, v, Tl, t), 3);
  EXPECT_EQ(limits.side(7), 1);
  EXPECT_EQ(limits.side(8), -1);
  EXPECT_EQ(limits.side(9), 0);
  EXPECT_EQ(limits.side(10), 1);
  EXPECT_EQ(limits.side(11), 0);
  EXPECT_EQ(limits.side(12), 0);
  EXPECT_EQ(t.qdd[12], 4.0);
  EXPECT_EQ(t.tau[7], 1.5);
  EXPECT_EQ(t.prescribedCount(), 4);
  // The critically damped law towards the bound: qdd = -2/Tl v - (q - bound)/Tl^2.
  EXPECT_DOUBLE_EQ(t.qdd[7], -(2.0 / Tl) * 0.3 - (q[qi(7)] - 0.5) / (Tl * Tl));
  EXPECT_DOUBLE_EQ(t.qdd[8], -(q[qi(8)] + 0.5) / (Tl * Tl));
  EXPECT_DOUBLE_EQ(t.qdd[10], -(2.0 / Tl) * v[10] - (q[qi(10)] - 0.5) / (Tl * Tl));
  // The next engage starts from scratch.
  DofTargets t2(m.nv);
  EXPECT_EQ(limits.engage(m, m.neutral(), VecX::Zero(m.nv), Tl, t2), 0);
  EXPECT_EQ(limits.side(7), 0);
  EXPECT_EQ(t2.prescribedCount(), 0);
}

TEST(Limits, PivotFlipsOneViolatorAtATimeInDofOrder) {
  const Model m = limitedHumanoid();
  LimitActiveSet limits(m);
  VecX q = m.neutral();
  q[m.qIndexOfDof(7)] = 0.6;   // upper
  q[m.qIndexOfDof(8)] = 0.6;   // upper
  q[m.qIndexOfDof(9)] = -0.6;  // lower
  q[m.qIndexOfDof(10)] = -0.6; // lower
  DofTargets t(m.nv);
  t.tau[8] = 2.0;  // applied torque under the limit
  const double Tl = 0.002;
  ASSERT_EQ(limits.engage(m, q, VecX::Zero(m.nv), Tl, t), 4);
  const double law_up = -(0.6 - 0.5) / (Tl * Tl), law_lo = (0.6 - 0.5) / (Tl * Tl);
  VecX tau = VecX::Zero(m.nv), qdd = VecX::Zero(m.nv);
  qdd[7] = qdd[8] = law_up;  // held: their law
  qdd[9] = qdd[10] = law_lo;
  tau[7] = -3.0;  // upper bound pushing down: kept
  tau[8] = 2.5;   // constraint force 2.5 - 2.0 > 0 at the upper bound pulls: released first
  tau[9] = 1.0;   // lower bound pushing up: kept
  tau[10] = -1.0; // lower bound pulling: released, but only by the next pivot
  EXPECT_TRUE(limits.pivot(qdd, tau, t));
  EXPECT_TRUE(t.prescribed[7]);
  EXPECT_FALSE(t.prescribed[8]);
  EXPECT_TRUE(t.prescribed[10]);  // one flip per pivot (least index)
  EXPECT_EQ(limits.side(8), 0);
  // Re-solved: 8 now moves inward (slower than its law: consistent), 10 still pulls.
  qdd[8] = law_up - 1.0;
  EXPECT_TRUE(limits.pivot(qdd, tau, t));
  EXPECT_FALSE(t.prescribed[10]);
  EXPECT_EQ(limits.side(10), 0);
  EXPECT_TRUE(t.prescribed[7]);
  EXPECT_TRUE(t.prescribed[9]);
  // Re-solved: 10 moves inward too; nothing violates complementarity.
  qdd[10] = law_lo + 1.0;
  EXPECT_FALSE(limits.pivot(qdd, tau, t));
  // A released DOF accelerating outward faster than its law is held again, at its law.
  qdd[8] = law_up + 1.0;
  EXPECT_TRUE(limits.pivot(qdd, tau, t));
  EXPECT_TRUE(t.prescribed[8]);
  EXPECT_EQ(limits.side(8), 1);
  EXPECT_DOUBLE_EQ(t.qdd[8], law_up);
}

// Two trees (two humans of a scene): their limits form independent LCPs (M^-1 is
// block-diagonal), so one pivot flips the least-index violator of each tree -- the sequence each
// tree would have alone -- and leaves each tree's later violators for the next pivot.
TEST(Limits, PivotFlipsTheLeastIndexViolatorOfEveryTreeAtOnce) {
  const Model one = limitedHumanoid();
  Model other = limitedHumanoid();  // the second tree's names made unique (concatenate checks)
  for (auto* names : {&other.body_names, &other.joint_names, &other.dof_names})
    for (std::string& n : *names) n = "b/" + n;
  const Model m = Model::concatenate({limitedHumanoid(), other});
  const int n1 = one.nv;  // tree 1's DOF d is n1 + d
  LimitActiveSet limits(m);
  VecX q = m.neutral();
  for (int d : {7, 8, n1 + 9, n1 + 10}) q[m.qIndexOfDof(d)] = 0.6;  // all at their upper bounds
  DofTargets t(m.nv);
  const double Tl = 0.002;
  ASSERT_EQ(limits.engage(m, q, VecX::Zero(m.nv), Tl, t), 4);
  const double law = -(0.6 - 0.5) / (Tl * Tl);
  VecX tau = VecX::Zero(m.nv), qdd = VecX::Constant(m.nv, law);
  for (int d : {7, 8, n1 + 9, n1 + 10}) tau[d] = 1.0;  // every held limit pulls
  EXPECT_TRUE(limits.pivot(qdd, tau, t));
  EXPECT_FALSE(t.prescribed[7]);       // tree 0: its least-index violator
  EXPECT_TRUE(t.prescribed[8]);        //         its next one waits
  EXPECT_FALSE(t.prescribed[n1 + 9]);  // tree 1: its least-index violator, in the same pivot
  EXPECT_TRUE(t.prescribed[n1 + 10]);
  qdd[7] = qdd[n1 + 9] = law - 1.0;  // re-solved: the released ones move inward
  EXPECT_TRUE(limits.pivot(qdd, tau, t));
  EXPECT_FALSE(t.prescribed[8]);
  EXPECT_FALSE(t.prescribed[n1 + 10]);
  qdd[8] = qdd[n1 + 10] = law - 1.0;
  EXPECT_FALSE(limits.pivot(qdd, tau, t));
  // Only tree 1 violates: tree 0 is left alone.
  qdd[n1 + 9] = law + 1.0;  // released, now leaving faster than its law
  EXPECT_TRUE(limits.pivot(qdd, tau, t));
  EXPECT_TRUE(t.prescribed[n1 + 9]);
  EXPECT_FALSE(t.prescribed[7]);
  EXPECT_FALSE(t.prescribed[8]);
}
