// embind bindings of motion capture: a BVH clip run once through the core's pipeline, its
// results in one buffer on the Wasm heap. API: wasm/anthrodyn.d.ts (class Mocap). Values are
// converted by wasm/convert.hpp (the same rules as the Simulation bindings).
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/algorithms/kinematics.hpp"
#include "core/human/human.hpp"
#include "core/mocap/mocap_dynamics.hpp"
#include "core/multibody/data.hpp"
#include "wasm/convert.hpp"

namespace anthrodyn::wasm {
namespace {

/// A BVH clip run once through the core's pipeline (core/mocap/mocap_dynamics.hpp: parse -> retarget onto
/// one human built from the given parameters -> Savitzky-Golay -> ground reactions under the feet -> RNEA
/// per frame with the foot forces applied). The
/// results live in ONE row-major buffer on the heap (layout(): offsets in doubles of each
/// block; block `name` holds frameCount() rows of `layout().<name>Stride` values), read
/// through data() (a view, no copy) or HEAPF64 at dataPointer().
class WasmMocap {
 public:
  WasmMocap(const std::string& text, const val& params) { guarded([&] { run(text, params, "auto", "BVH"); }); }
  WasmMocap(const std::string& text, const val& params, const std::string& unit) {
    guarded([&] { run(text, params, unit, "BVH"); });
  }
  WasmMocap(const std::string& text, const val& params, const std::string& unit, const std::string& source) {
    guarded([&] { run(text, params, unit, source); });
  }

  int frameCount() const { return n_; }
  int fileFrameCount() const { return file_frames_; }
  int firstFrame() const { return r_.first_frame; }
  double frameTime() const { return r_.dt; }
  int interiorBegin() const { return r_.interior_begin; }
  int interiorEnd() const { return r_.interior_end; }
  double cutoffHz() const { return r_.cutoff_hz; }
  std::string unit() const { return bvhUnitName(r_.retarget.unit); }
  bool unitInferred() const { return r_.retarget.unit_inferred; }
  double scale() const { return r_.retarget.scale; }
  /// How the segment map was found (the skeleton's legs, spine and arms).
  std::string mapSummary() const { return r_.retarget.map_summary; }
  /// World height of the floor the feet stand on [m] (estimated from the soles).
  double floorHeight() const { return r_.feet.floor_z; }
  double mass() const { return model_.totalMass(); }
  /// m |g| [N]: the root residual force divided by this is ~1 when standing.
  double bodyWeight() const { return model_.totalMass() * model_.gravity.norm(); }
  val human() const { return paramsToJs(params_); }
  int nq() const { return model_.nq; }
  int nv() const { return model_.nv; }
  int nbodies() const { return model_.nbodies(); }
  val dofNames() const { return toArray(model_.dof_names); }
  val bodyNames() const { return toArray(model_.body_names); }
  val bodyParents() const { return toArray(model_.parent); }
  val dofBodies() const { return toArray(model_.dof_body); }
  val dofQIndex() const { return wasm::dofQIndex(model_); }
  val visuals() const { return wasm::visuals(model_); }

  int dataPointer() const { return static_cast<int>(reinterpret_cast<uintptr_t>(buf_.data())); }
  int dataLength() const { return static_cast<int>(buf_.size()); }
  /// A Float64Array over the whole buffer (no copy; detached when memory grows: take it
  /// again, or copy it with slice()).
  val data() const { return val(emscripten::typed_memory_view(buf_.size(), buf_.data())); }
  val layout() const {
    val o = val::object();
    o.set("q", L_.q);
    o.set("qStride", model_.nq);
    o.set("v", L_.v);
    o.set("vStride", model_.nv);
    o.set("a", L_.a);
    o.set("aStride", model_.nv);
    o.set("tau", L_.tau);
    o.set("tauStride", model_.nv);
    o.set("rootForce", L_.root_force);
    o.set("rootForceStride", 3);
    o.set("rootMoment", L_.root_moment);
    o.set("rootMomentStride", 3);
    o.set("com", L_.com);
    o.set("comStride", 3);
    o.set("externalForce", L_.external_force);
    o.set("externalForceStride", 3);
    o.set("footForce", L_.foot_force);
    o.set("footForceStride", 6);
    o.set("footCop", L_.foot_cop);
    o.set("footCopStride", 6);
    o.set("footFreeMoment", L_.foot_moment);
    o.set("footFreeMomentStride", 2);
    o.set("footContact", L_.foot_contact);
    o.set("footContactStride", 2);
    o.set("poses", L_.poses);
    o.set("posesStride", 7 * model_.nbodies());
    o.set("length", static_cast<int>(buf_.size()));
    return o;
  }

 private:
  struct Layout {
    int q = 0, v = 0, a = 0, tau = 0, root_force = 0, root_moment = 0, com = 0, external_force = 0, foot_force = 0,
        foot_cop = 0, foot_moment = 0, foot_contact = 0, poses = 0;
  };

  void run(const std::string& text, const val& params, const std::string& unit, const std::string& source) {
    params_ = paramsFromJs(params).over(HumanParams());
    MocapOptions opt = mocapOptionsFor(params_);
    opt.retarget.unit = bvhUnitFromName(unit.empty() ? "auto" : unit);
    std::istringstream in(text);
    const BvhMotion motion = parseBvh(in, source);
    file_frames_ = motion.numFrames();
    if (file_frames_ < 1) throw std::invalid_argument(source + ": the clip has no frames");
    model_ = buildHuman(params_);
    r_ = mocapInverseDynamics(model_, motion, opt);
    n_ = static_cast<int>(r_.q.rows());
    const int nq = model_.nq, nv = model_.nv, nb = model_.nbodies();
    L_.q = 0;
    L_.v = L_.q + n_ * nq;
    L_.a = L_.v + n_ * nv;
    L_.tau = L_.a + n_ * nv;
    L_.root_force = L_.tau + n_ * nv;
    L_.root_moment = L_.root_force + 3 * n_;
    L_.com = L_.root_moment + 3 * n_;
    L_.external_force = L_.com + 3 * n_;
    L_.foot_force = L_.external_force + 3 * n_;
    L_.foot_cop = L_.foot_force + 6 * n_;
    L_.foot_moment = L_.foot_cop + 6 * n_;
    L_.foot_contact = L_.foot_moment + 2 * n_;
    L_.poses = L_.foot_contact + 2 * n_;
    buf_.assign(static_cast<size_t>(L_.poses + n_ * 7 * nb), 0.0);
    double* B = buf_.data();
    Data data(model_);
    for (int k = 0; k < n_; ++k) {  // Eigen matrices are column-major: copy row by row
      for (int c = 0; c < nq; ++c) B[L_.q + k * nq + c] = r_.q(k, c);
      for (int c = 0; c < nv; ++c) {
        B[L_.v + k * nv + c] = r_.v(k, c);
        B[L_.a + k * nv + c] = r_.a(k, c);
        B[L_.tau + k * nv + c] = r_.tau(k, c);
      }
      for (int c = 0; c < 3; ++c) {
        B[L_.root_force + 3 * k + c] = r_.root_force_world(k, c);
        B[L_.root_moment + 3 * k + c] = r_.root_moment_com(k, c);
        B[L_.com + 3 * k + c] = r_.com(k, c);
        B[L_.external_force + 3 * k + c] = r_.external_force_world(k, c);
      }
      for (int f = 0; f < 2; ++f) {  // per foot: right, then left
        for (int c = 0; c < 3; ++c) {
          B[L_.foot_force + 6 * k + 3 * f + c] = r_.feet.force[f](k, c);
          B[L_.foot_cop + 6 * k + 3 * f + c] = r_.feet.cop[f](k, c);
        }
        B[L_.foot_moment + 2 * k + f] = r_.feet.free_moment[f][k];
        B[L_.foot_contact + 2 * k + f] = r_.feet.contact[f][k];
      }
      // body poses (as Simulator::bodyPoses): forward kinematics at the frame's q
      const VecX q = r_.q.row(k).transpose();
      forwardKinematics(model_, data, q);
      worldPoses(model_, data, B + L_.poses + k * nb * 7);
    }
    r_.joint_force.clear();  // not exposed: keep the heap small
  }

  HumanParams params_;
  Model model_;
  MocapResult r_;
  int n_ = 0, file_frames_ = 0;
  Layout L_;
  std::vector<double> buf_;
};

}  // namespace
}  // namespace anthrodyn::wasm

EMSCRIPTEN_BINDINGS(anthrodyn_mocap) {
  using anthrodyn::wasm::WasmMocap;
  using namespace emscripten;
  class_<WasmMocap>("Mocap")
      .constructor<const std::string&, const val&>()
      .constructor<const std::string&, const val&, const std::string&>()
      .constructor<const std::string&, const val&, const std::string&, const std::string&>()
      .function("frameCount", &WasmMocap::frameCount)
      .function("fileFrameCount", &WasmMocap::fileFrameCount)
      .function("firstFrame", &WasmMocap::firstFrame)
      .function("frameTime", &WasmMocap::frameTime)
      .function("interiorBegin", &WasmMocap::interiorBegin)
      .function("interiorEnd", &WasmMocap::interiorEnd)
      .function("cutoffHz", &WasmMocap::cutoffHz)
      .function("unit", &WasmMocap::unit)
      .function("unitInferred", &WasmMocap::unitInferred)
      .function("scale", &WasmMocap::scale)
      .function("mapSummary", &WasmMocap::mapSummary)
      .function("floorHeight", &WasmMocap::floorHeight)
      .function("mass", &WasmMocap::mass)
      .function("bodyWeight", &WasmMocap::bodyWeight)
      .function("human", &WasmMocap::human)
      .function("nq", &WasmMocap::nq)
      .function("nv", &WasmMocap::nv)
      .function("nbodies", &WasmMocap::nbodies)
      .function("dofNames", &WasmMocap::dofNames)
      .function("bodyNames", &WasmMocap::bodyNames)
      .function("bodyParents", &WasmMocap::bodyParents)
      .function("dofBodies", &WasmMocap::dofBodies)
      .function("dofQIndex", &WasmMocap::dofQIndex)
      .function("visuals", &WasmMocap::visuals)
      .function("dataPointer", &WasmMocap::dataPointer)
      .function("dataLength", &WasmMocap::dataLength)
      .function("data", &WasmMocap::data)
      .function("layout", &WasmMocap::layout);
}
