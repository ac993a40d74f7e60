// web/pose.js: the 7-double body poses [px, py, pz, qx, qy, qz, qw] of the Simulation frame
// buffer and the Mocap buffer, read by poseAt (through poseOffset and the field offsets that the
// viewer's in-place loops use too, so these tests check the layout for both).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { poseAt, POSE_STRIDE } from '../../../web/pose.js';

test('reads body b of a poses block at an offset into THREE objects, in core coordinates', () => {
  assert.equal(POSE_STRIDE, 7);
  const offset = 5, nb = 3;
  const buf = new Float64Array(offset + POSE_STRIDE * nb + 4).fill(NaN);
  for (let b = 0; b < nb; ++b)
    for (let k = 0; k < 7; ++k) buf[offset + 7 * b + k] = 10 * b + k + 0.5;
  const p = new THREE.Vector3(), q = new THREE.Quaternion();
  for (let b = 0; b < nb; ++b) {
    poseAt(buf, offset, b, p, q);
    assert.deepEqual([p.x, p.y, p.z], [10 * b + 0.5, 10 * b + 1.5, 10 * b + 2.5]);  // no axis swap
    assert.deepEqual([q.x, q.y, q.z, q.w], [10 * b + 3.5, 10 * b + 4.5, 10 * b + 5.5, 10 * b + 6.5]);
  }
});

test('either output may be null; the other is still written', () => {
  const buf = [1, 2, 3, 0, 0, 0.6, 0.8];
  const p = new THREE.Vector3(9, 9, 9), q = new THREE.Quaternion();
  poseAt(buf, 0, 0, p, null);
  assert.deepEqual(p.toArray(), [1, 2, 3]);
  poseAt(buf, 0, 0, null, q);
  assert.deepEqual([q.x, q.y, q.z, q.w], [0, 0, 0.6, 0.8]);
});
