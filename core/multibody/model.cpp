#include "core/multibody/model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace anthrodyn {

namespace {

bool finiteTransform(const Transform& X) { return X.E.allFinite() && X.r.allFinite(); }

}  // namespace

int Model::addBody(int parent_body, const Joint& joint, const Transform& placement, const Inertia& I,
                   const std::string& body_name, const std::string& joint_name,
                   const std::vector<std::string>& dof) {
  const int i = nbodies();
  if (parent_body < -1 || parent_body >= i)
    throw std::invalid_argument("body \"" + body_name + "\": parent index " + std::to_string(parent_body) +
                                " must be -1 (world) or an existing body in [0, " + std::to_string(i - 1) + "]");
  if (body_name.empty()) throw std::invalid_argument("body " + std::to_string(i) + ": name must not be empty");
  if (bodyIndex(body_name) >= 0) throw std::invalid_argument("body \"" + body_name + "\": name already used");
  if (joint_name.empty()) throw std::invalid_argument("body \"" + body_name + "\": joint name must not be empty");
  if (jointIndex(joint_name) >= 0) throw std::invalid_argument("joint \"" + joint_name + "\": name already used");
  if (!finiteTransform(placement))
    throw std::invalid_argument("body \"" + body_name + "\": joint placement must be finite");
  const Mat3 ortho = placement.E * placement.E.transpose() - Mat3::Identity();
  if (ortho.norm() > 1e-9 || placement.E.determinant() < 0)
    throw std::invalid_argument("body \"" + body_name + "\": joint placement rotation must be a proper rotation");
  if (!std::isfinite(I.m) || !I.h.allFinite() || !I.Ibar.allFinite())
    throw std::invalid_argument("body \"" + body_name + "\": inertia must be finite");
  if (I.m < 0.0) throw std::invalid_argument("body \"" + body_name + "\": mass must be >= 0");
  if (I.m > 0.0) {
    const Mat3 Ic = I.inertiaAboutCom();
    if ((Ic - Ic.transpose()).norm() > 1e-9 * (1.0 + Ic.norm()))
      throw std::invalid_argument("body \"" + body_name + "\": rotational inertia must be symmetric");
    Eigen::SelfAdjointEigenSolver<Mat3> es(Ic, Eigen::EigenvaluesOnly);
    const Vec3 ev = es.eigenvalues();
    const double tol = 1e-9 * (1.0 + ev.cwiseAbs().maxCoeff());
    if (ev.minCoeff() < -tol || ev[0] + ev[1] < ev[2] - tol)
      throw std::invalid_argument("body \"" + body_name +
                                  "\": principal moments must be >= 0 and satisfy the triangle inequality");
  } else if (I.h.norm() > 0.0 || I.Ibar.norm() > 0.0) {
    throw std::invalid_argument("body \"" + body_name + "\": a massless body must have zero inertia");
  }
  if (!dof.empty() && static_cast<int>(dof.size()) != joint.nv)
    throw std::invalid_argument("joint \"" + joint_name + "\": " + std::to_string(dof.size()) +
                                " DOF names given, joint has " + std::to_string(joint.nv));

  std::vector<std::string> generated;
  if (dof.empty())
    for (int k = 0; k < joint.nv; ++k)
      generated.push_back(joint.nv == 1 ? joint_name : joint_name + "_" + std::to_string(k));
  const std::vector<std::string>& names = dof.empty() ? generated : dof;
  for (const auto& n : names)
    if (dofIndex(n) >= 0) throw std::invalid_argument("DOF \"" + n + "\": name already used");

  parent.push_back(parent_body);
  joints.push_back(joint);
  Xtree.push_back(placement);
  inertia.push_back(I);
  idx_q.push_back(nq);
  idx_v.push_back(nv);
  root.push_back(parent_body < 0 ? i : root[parent_body]);
  body_names.push_back(body_name);
  joint_names.push_back(joint_name);
  visuals.emplace_back();
  lower.conservativeResize(nv + joint.nv);
  upper.conservativeResize(nv + joint.nv);
  for (int k = 0; k < joint.nv; ++k) {
    dof_names.push_back(names[k]);
    dof_body.push_back(i);
    lower[nv + k] = -std::numeric_limits<double>::infinity();
    upper[nv + k] = std::numeric_limits<double>::infinity();
  }
  nq += joint.nq;
  nv += joint.nv;
  return i;
}

std::vector<int> treeGroups(const Model& model) {
  std::vector<int> groups;
  // A group may start at root r if every body after r has its parent at or after r.
  int min_parent = model.nbodies();
  for (int i = model.nbodies() - 1; i >= 0; --i) {
    const int p = model.parent[i];
    if (p >= 0) {
      min_parent = std::min(min_parent, p);
    } else if (min_parent >= i) {
      groups.push_back(i);
    }
  }
  std::reverse(groups.begin(), groups.end());
  if (groups.empty() || groups.front() != 0) groups.insert(groups.begin(), 0);  // (a model always starts with a root)
  groups.push_back(model.nbodies());
  return groups;
}

std::vector<int> bodyGroups(const Model& model) {
  const std::vector<int> groups = treeGroups(model);
  std::vector<int> of(model.nbodies(), 0);
  for (std::size_t g = 0; g + 1 < groups.size(); ++g)
    for (int i = groups[g]; i < groups[g + 1]; ++i) of[i] = static_cast<int>(g);
  return of;
}

Model Model::concatenate(std::vector<Model> parts) {
  Model m;
  if (!parts.empty()) m.gravity = parts.front().gravity;
  std::size_t nb = 0, nv_total = 0;
  for (const Model& p : parts) {
    if (p.gravity != m.gravity)
      throw std::invalid_argument("Model::concatenate: every part must have the same gravity");
    nb += p.parent.size();
    nv_total += static_cast<std::size_t>(p.nv);
  }
  // Names are checked as views of the parts' strings (before the strings move into m),
  // sorted: one allocation per kind, O(n log n).
  auto unique = [&](std::vector<std::string> Model::*names, std::size_t n, const char* kind) {
    std::vector<std::string_view> all;
    all.reserve(n);
    for (const Model& p : parts)
      for (const auto& s : p.*names) all.emplace_back(s);
    std::sort(all.begin(), all.end());
    const auto dup = std::adjacent_find(all.begin(), all.end());
    if (dup != all.end()) throw std::invalid_argument(std::string(kind) + " \"" + std::string(*dup) + "\": name already used");
  };
  unique(&Model::body_names, nb, "body");
  unique(&Model::joint_names, nb, "joint");
  unique(&Model::dof_names, nv_total, "DOF");
  m.parent.reserve(nb);
  m.joints.reserve(nb);
  m.Xtree.reserve(nb);
  m.inertia.reserve(nb);
  m.idx_q.reserve(nb);
  m.idx_v.reserve(nb);
  m.root.reserve(nb);
  m.body_names.reserve(nb);
  m.joint_names.reserve(nb);
  m.visuals.reserve(nb);
  m.dof_names.reserve(nv_total);
  m.dof_body.reserve(nv_total);
  m.lower.resize(static_cast<Eigen::Index>(nv_total));
  m.upper.resize(static_cast<Eigen::Index>(nv_total));
  for (Model& p : parts) {
    const int b0 = m.nbodies();
    for (int i = 0; i < p.nbodies(); ++i) {
      m.parent.push_back(p.parent[i] < 0 ? -1 : p.parent[i] + b0);
      m.joints.push_back(p.joints[i]);
      m.Xtree.push_back(p.Xtree[i]);
      m.inertia.push_back(p.inertia[i]);
      m.idx_q.push_back(p.idx_q[i] + m.nq);
      m.idx_v.push_back(p.idx_v[i] + m.nv);
      m.root.push_back(p.root[i] + b0);
      m.body_names.push_back(std::move(p.body_names[i]));
      m.joint_names.push_back(std::move(p.joint_names[i]));
      m.visuals.push_back(p.visuals[i]);
    }
    for (int k = 0; k < p.nv; ++k) {
      m.dof_names.push_back(std::move(p.dof_names[k]));
      m.dof_body.push_back(p.dof_body[k] + b0);
    }
    m.lower.segment(m.nv, p.nv) = p.lower;
    m.upper.segment(m.nv, p.nv) = p.upper;
    m.nq += p.nq;
    m.nv += p.nv;
  }
  return m;
}

bool Model::dofHasCoordinate(int dof) const { return qIndexOfDof(dof) >= 0; }

int Model::qIndexOfDof(int dof) const {
  if (dof < 0 || dof >= nv) return -1;
  const int b = dof_body[dof];
  const JointType t = joints[b].type;
  if (t == JointType::Spherical || t == JointType::Free) return -1;
  return idx_q[b] + (dof - idx_v[b]);
}

void Model::setLimits(int dof, double lo, double hi) {
  if (dof < 0 || dof >= nv)
    throw std::invalid_argument("DOF index " + std::to_string(dof) + ": must be in [0, " + std::to_string(nv - 1) + "]");
  if (!dofHasCoordinate(dof))
    throw std::invalid_argument("DOF \"" + dof_names[dof] + "\": has no scalar coordinate to limit");
  if (std::isnan(lo) || std::isnan(hi) || lo > hi)
    throw std::invalid_argument("DOF \"" + dof_names[dof] + "\": limits [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "] must satisfy lower <= upper");
  lower[dof] = lo;
  upper[dof] = hi;
}

int Model::bodyIndex(const std::string& name) const {
  for (int i = 0; i < nbodies(); ++i)
    if (body_names[i] == name) return i;
  return -1;
}

int Model::jointIndex(const std::string& name) const {
  for (int i = 0; i < nbodies(); ++i)
    if (joint_names[i] == name) return i;
  return -1;
}

int Model::dofIndex(const std::string& name) const {
  for (int i = 0; i < nv; ++i)
    if (dof_names[i] == name) return i;
  return -1;
}

std::vector<int> Model::children(int i) const {
  std::vector<int> c;
  for (int j = i + 1; j < nbodies(); ++j)
    if (parent[j] == i) c.push_back(j);
  return c;
}

double Model::totalMass() const {
  double m = 0.0;
  for (const auto& I : inertia) m += I.m;
  return m;
}

VecX Model::neutral() const {
  VecX q(nq);
  for (int i = 0; i < nbodies(); ++i) joints[i].neutral(q.data() + idx_q[i]);
  return q;
}

VecX Model::randomConfiguration(std::mt19937& rng) const {
  VecX q(nq);
  for (int i = 0; i < nbodies(); ++i)
    joints[i].random(rng, lower.data() + idx_v[i], upper.data() + idx_v[i], q.data() + idx_q[i]);
  return q;
}

void Model::integrate(const VecX& q, const VecX& v, double dt, VecX& qout) const {
  if (qout.size() != nq) qout.resize(nq);
  for (int i = 0; i < nbodies(); ++i)
    joints[i].integrate(q.data() + idx_q[i], v.data() + idx_v[i], dt, qout.data() + idx_q[i]);
}

void Model::difference(const VecX& q0, const VecX& q1, VecX& v) const {
  if (v.size() != nv) v.resize(nv);
  for (int i = 0; i < nbodies(); ++i)
    joints[i].difference(q0.data() + idx_q[i], q1.data() + idx_q[i], v.data() + idx_v[i]);
}

void Model::dexpInv(const VecX& u, const VecX& xi, VecX& out) const {
  if (out.size() != nv) out.resize(nv);
  for (int i = 0; i < nbodies(); ++i)
    joints[i].dexpInv(u.data() + idx_v[i], xi.data() + idx_v[i], out.data() + idx_v[i]);
}

void Model::normalize(VecX& q) const {
  for (int i = 0; i < nbodies(); ++i) joints[i].normalize(q.data() + idx_q[i]);
}

void Model::checkVector(const VecX& x, int n, const std::string& what) {
  if (x.size() != n)
    throw std::invalid_argument(what + ": has " + std::to_string(x.size()) + " entries, expected " + std::to_string(n));
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(x[k]))
      throw std::invalid_argument(what + "[" + std::to_string(k) + "] = " + std::to_string(x[k]) + ": must be finite");
}

void Model::checkConfiguration(const VecX& q, const std::string& what, double quat_tol) const {
  checkVector(q, nq, what);
  for (int i = 0; i < nbodies(); ++i) {
    const double e = joints[i].quaternionNormError(q.data() + idx_q[i]);
    if (e > quat_tol) {
      std::ostringstream s;
      s << what << ": quaternion of joint \"" << joint_names[i] << "\" has norm error " << e
        << ", must be unit to within " << quat_tol;
      throw std::invalid_argument(s.str());
    }
  }
}

}  // namespace anthrodyn
