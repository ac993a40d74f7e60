// Force-plate samples (core/io/force_plates.hpp) resampled onto the frames of a motion and
// expressed in the motion's world frame, ready to be applied to the feet.
//
// 1. Each plate's wrench is taken about the lab origin, w(t) = [p x F + T; F] (linear in the
//    samples, unlike the centre of pressure, which is undefined without load).
// 2. Frame k (plate time t_k = (first_frame + k) dt + time_offset) gets the mean of w over
//    [t_k - dt/2, t_k + dt/2] (exact integral of the linear interpolant): anti-aliasing for
//    plates sampled faster than the camera. Frames whose interval is not inside the plate
//    record are not covered.
// 3. The covered frames are smoothed with the Savitzky-Golay filter that differentiated the
//    kinematics (same half-width and degree; value weights, shifted windows at the ends of a
//    covered run): forces and kinematics filtered alike, as Bisseling & Hof (2006, J Biomech
//    39:2438) and Kristianslund et al. (2012, J Biomech 45:666) show is needed to avoid
//    artefacts in the joint moments.
// 4. Lab -> world: the plate files are in the BVH file's world frame (its axes, Y up, and its
//    origin; metres): F_w = W F, p_w = s W p with W and s the retargeting's axes and scale
//    (RetargetResult::W, ::scale), so plates and the scaled kinematics stay consistent.
#pragma once

#include <string>
#include <vector>

#include "core/io/force_plates.hpp"
#include "core/spatial/spatial.hpp"

namespace anthrodyn {

struct PlateFrames {
  std::vector<std::string> names;        ///< per plate
  std::vector<MatX> wrench;              ///< per plate: N x 6, [n; f] in the world about the world origin
  std::vector<std::vector<char>> covered;  ///< per plate and frame: 1 if the plate record covers the frame
};

/// Plate data onto N frames spaced dt starting at file frame first_frame. half_width and
/// order: the kinematics' Savitzky-Golay filter. Throws std::invalid_argument if no frame is
/// covered by the record (naming the two time ranges).
PlateFrames resamplePlates(const ForcePlateData& plates, int N, double dt, int first_frame, double time_offset,
                           const Mat3& W, double scale, int half_width, int order);

}  // namespace anthrodyn
