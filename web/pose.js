// Body poses in the module's buffers: 7 doubles per body, [px, py, pz, qx, qy, qz, qw] —
// the body origin in the world frame and the body's orientation as a quaternion (x, y, z, w),
// in core coordinates (z up, docs/conventions.md). The Simulation frame buffer's `poses`
// block and every row of a Mocap buffer's `poses` block use this layout. This file is the one
// place that defines it: poseAt reads a pose into objects, and the per-frame loops that read
// the buffer in place (viewer.js: no objects, no double-valued calls) use poseOffset and the
// field offsets below. Nothing here converts to three.js's y-up: the viewer's core group does.

export const POSE_STRIDE = 7;
/// Offsets within one pose: the position (x, y, z), then the quaternion (x, y, z, w).
export const POSE_POSITION = 0, POSE_QUATERNION = 3;

/// Index in the buffer of `body`'s pose in the poses block starting at `offset`.
export function poseOffset(offset, body) {
  return offset + POSE_STRIDE * body;
}

/// Pose of `body` from the poses block starting at `offset` in `view` (a Float64Array or any
/// array of numbers): position into outPosition (anything with set(x, y, z), e.g. a
/// THREE.Vector3), orientation into outQuaternion (set(x, y, z, w), e.g. a
/// THREE.Quaternion). Either output may be null. Allocates nothing.
export function poseAt(view, offset, body, outPosition, outQuaternion) {
  const o = poseOffset(offset, body), p = o + POSE_POSITION, q = o + POSE_QUATERNION;
  if (outPosition) outPosition.set(view[p], view[p + 1], view[p + 2]);
  if (outQuaternion) outQuaternion.set(view[q], view[q + 1], view[q + 2], view[q + 3]);
}
