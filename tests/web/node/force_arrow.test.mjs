// contact.js's setForceArrow writes a force arrow's matrices itself (no allocation per frame);
// it must place the arrow exactly as three.js's ArrowHelper.setDirection + setLength would, so
// that the foot arrows look as before (docs/contact.md, "Browser").
import test from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { makeForceArrow, setForceArrow } from '../../../web/contact.js';

/// The world matrices of an arrow's shaft and cone after three.js updates them.
function worldMatrices(arrow) {
  arrow.updateMatrixWorld(true);
  return [arrow.line.matrixWorld.elements, arrow.cone.matrixWorld.elements];
}

test('setForceArrow places the arrow as ArrowHelper.setDirection and setLength', () => {
  const s = { mPerN: 0.5 / 700, minForce: 0.7 };
  const forces = [[0, 0, 700], [0, 0, -700], [0, 700, 0], [0, -700, 0], [1e-3, 700, 0], [1e-3, -700, 0],
    [30, -40, 650], [-200, 10, 80], [5, 5, -5], [1, 2, 3]];
  for (let i = 0; i < 40; ++i) forces.push([Math.sin(7 * i) * 500, Math.cos(3 * i) * 500, Math.sin(i) * 900]);
  for (const f of forces) {
    const p = [0.3, -1.2, 0.05];
    const a = makeForceArrow(0xffa94d);
    assert.equal(setForceArrow(a, p, 0, f, 0, s), true, `shown: ${f}`);
    assert.equal(a.visible, true);
    const n = Math.hypot(...f);
    const ref = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, 0xffa94d, 0.1, 0.06);
    ref.position.set(...p);
    ref.setDirection(new THREE.Vector3(f[0] / n, f[1] / n, f[2] / n));
    ref.setLength(Math.max(0.05, s.mPerN * n), 0.1, 0.06);
    const [la, ca] = worldMatrices(a), [lr, cr] = worldMatrices(ref);
    for (let k = 0; k < 16; ++k) {
      assert.ok(Math.abs(la[k] - lr[k]) < 1e-6, `shaft ${k}: ${la[k]} vs ${lr[k]} for ${f}`);
      assert.ok(Math.abs(ca[k] - cr[k]) < 1e-6, `cone ${k}: ${ca[k]} vs ${cr[k]} for ${f}`);
    }
  }
});

test('setForceArrow hides the arrow for a small force or a non-finite point', () => {
  const s = { mPerN: 1e-3, minForce: 1 };
  const a = makeForceArrow(0x63e6be);
  assert.equal(setForceArrow(a, [0, 0, 0], 0, [0, 0, 0.5], 0, s), false);
  assert.equal(a.visible, false);
  assert.equal(setForceArrow(a, [NaN, 0, 0], 0, [0, 0, 500], 0, s), false);
  assert.equal(setForceArrow(a, [0, 0, 0], 0, [Infinity, 0, 500], 0, s), false);
  assert.equal(setForceArrow(a, [0, 0, 0], 0, [NaN, 0, 500], 0, s), false);
  // offsets into one buffer (the frame's foot block: force at o + 2, centre of pressure at o + 5)
  const v = new Float64Array([9, 9, 0, 0, 500, 0.1, 0.2, 0]);
  assert.equal(setForceArrow(a, v, 5, v, 2, s), true);
  assert.deepEqual([a.matrix.elements[12], a.matrix.elements[13], a.matrix.elements[14]], [0.1, 0.2, 0]);
});
