// Contact in the simulator view (docs/contact.md, "Browser"): the floor at the ground height
// (hidden while the ground is off), every contact point of the last step, each contact's force
// (normal + friction, on the body) as a line from its point, and each foot's ground reaction as
// an arrow at its centre of pressure. All in the viewer's z-up core group; sizes from the
// frame layout (a fixed-capacity contact block, wasm/anthrodyn.d.ts FrameLayout).
//
// Per frame (update) the frame buffer is read in place and written into preallocated vertex
// buffers (draw ranges set to the count): nothing is allocated per frame.
import * as THREE from 'three';

/// Force arrows and lines: metres per body weight of the human the body belongs to.
export const M_PER_BODY_WEIGHT = 0.5;
/// Weight of a human = its mass times standard gravity [m/s^2] (the presets with a ground use it).
export const G0 = 9.81;
const FOOT_COLORS = [0xffa94d, 0x63e6be]; // a human's first foot (right), second (left)

/// The translucent floor plane, 40 m square, in the core's z = 0 plane (shared with mocap.js).
export function floorMesh() {
  return new THREE.Mesh(
    new THREE.PlaneGeometry(40, 40),
    new THREE.MeshBasicMaterial({ color: 0x8aa0b8, transparent: true, opacity: 0.16, side: THREE.DoubleSide, depthWrite: false }),
  );
}

/// Drawn over the bodies (the contact points and the foot arrows start inside the feet).
function onTop(obj) {
  obj.material.depthTest = false;
  obj.renderOrder = 10;
}

const HEAD_LENGTH = 0.1, HEAD_WIDTH = 0.06; // [m]

/// A force arrow for setForceArrow: a THREE.ArrowHelper (shaft + cone, 10 cm by 6 cm head) whose
/// matrices setForceArrow writes itself (matrixAutoUpdate off; the shaft and the cone have it off
/// already). Hidden until set. (Shared with mocap.js.)
export function makeForceArrow(color) {
  const arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), new THREE.Vector3(), 1, color, HEAD_LENGTH, HEAD_WIDTH);
  arrow.matrixAutoUpdate = false;
  arrow.updateMatrix();
  arrow.visible = false;
  return arrow;
}

/// Point an arrow of makeForceArrow from the point at P[p..p+2] along the force at F[f..f+2],
/// s.mPerN metres per newton (at least 5 cm); hidden when |force| <= s.minForce or the point is not
/// finite. Returns whether it is shown. The same placement as ArrowHelper.setDirection and
/// setLength (the shortest rotation of +y onto the force), written straight into the matrices:
/// per frame this allocates nothing (no double crosses a call, no three.js temporaries; the
/// arguments are arrays, offsets and one object). (Shared with mocap.js.)
export function setForceArrow(arrow, P, p, F, f, s) {
  const fx = F[f], fy = F[f + 1], fz = F[f + 2], px = P[p], py = P[p + 1], pz = P[p + 2];
  const n = Math.sqrt(fx * fx + fy * fy + fz * fz);
  // (x - x === 0: x is finite; Number.isFinite and Math.max box a double in V8's Maglev tier)
  const ok = n > s.minForce && n < Infinity && px - px === 0 && py - py === 0 && pz - pz === 0;
  arrow.visible = ok;
  if (!ok) return false;
  const ux = fx / n, uy = fy / n, uz = fz / n;
  // R e_y = u: R = c I + [v]x + v v^T / (1 + c), v = e_y x u = (uz, 0, -ux), c = uy (Rodrigues);
  // as ArrowHelper: the identity for u ~ +y, a half turn about x for u ~ -y.
  let r00 = 1, r01 = 0, r02 = 0, r10 = 0, r11 = 1, r12 = 0, r20 = 0, r21 = 0, r22 = 1;
  if (uy < -0.99999) {
    r11 = -1;
    r22 = -1;
  } else if (uy <= 0.99999) {
    const vx = uz, vz = -ux, k = 1 / (1 + uy);
    r00 = uy + vx * vx * k; r01 = -vz; r02 = vx * vz * k;
    r10 = vz; r11 = uy; r12 = -vx;
    r20 = vx * vz * k; r21 = vx; r22 = uy + vz * vz * k;
  }
  const e = arrow.matrix.elements; // column-major
  e[0] = r00; e[1] = r10; e[2] = r20;
  e[4] = r01; e[5] = r11; e[6] = r21;
  e[8] = r02; e[9] = r12; e[10] = r22;
  e[12] = px; e[13] = py; e[14] = pz;
  arrow.matrixWorldNeedsUpdate = true; // (the renderer's updateMatrixWorld takes the children along)
  const scaled = s.mPerN * n, length = scaled > 0.05 ? scaled : 0.05;
  // ArrowHelper.setLength: shaft scale (1, length - head, 1); cone scale (w, head, w) at y = length
  arrow.line.matrix.elements[5] = length - HEAD_LENGTH > 0.0001 ? length - HEAD_LENGTH : 0.0001;
  arrow.cone.matrix.elements[13] = length;
  return true;
}

export class ContactView {
  /// viewer: the Viewer (viewer.js); its `core` group is z-up.
  constructor(viewer) {
    this.viewer = viewer;
    this.group = new THREE.Group();
    this.floor = floorMesh();
    this.floor.visible = false;
    this.group.add(this.floor);
    this.capacity = -1;
    this.points = null;
    this.lines = null;
    this.feet = []; // {arrow, body, human, weight, mPerN, minForce}
    this.bodyWeight = new Float64Array(0); // weight of each body's human [N]
    this.shown = { contacts: 0, lines: 0, footArrows: 0 };
    this.groundKey = '';
    viewer.core.add(this.group);
  }

  /// A new model: the contact block's capacity, the feet, each body's human weight.
  setModel(model, at) {
    const humanMass = new Float64Array(model.humans);
    for (let b = 0; b < model.nbodies; ++b) humanMass[model.bodyHuman[b]] += model.masses[b];
    this.bodyWeight = new Float64Array(model.nbodies);
    for (let b = 0; b < model.nbodies; ++b) this.bodyWeight[b] = humanMass[model.bodyHuman[b]] * G0;
    this.humanWeight = humanMass.map((m) => m * G0); // [N] (a Float64Array)
    if (at.maxContacts !== this.capacity) this.makeContactBuffers(at.maxContacts);
    for (const f of this.feet) this.group.remove(f.arrow);
    const seen = new Map(); // feet per human so far: the colour
    this.feet = model.footBodies.map((body) => {
      const h = model.bodyHuman[body], k = seen.get(h) ?? 0;
      seen.set(h, k + 1);
      const arrow = makeForceArrow(FOOT_COLORS[k % 2]);
      onTop(arrow.line);
      onTop(arrow.cone);
      this.group.add(arrow);
      const weight = this.bodyWeight[body];
      return { arrow, body, human: h, weight, mPerN: M_PER_BODY_WEIGHT / weight, minForce: 1e-3 * weight };
    });
    this.shown.contacts = this.shown.lines = this.shown.footArrows = 0;
    this.viewer.dirty = true;
  }

  makeContactBuffers(capacity) {
    if (this.points) {
      this.group.remove(this.points, this.lines);
      this.points.geometry.dispose();
      this.lines.geometry.dispose();
    }
    this.capacity = capacity;
    const pg = new THREE.BufferGeometry();
    pg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * Math.max(1, capacity)), 3).setUsage(THREE.DynamicDrawUsage));
    pg.setDrawRange(0, 0);
    this.points = new THREE.Points(pg, new THREE.PointsMaterial({ color: 0xff6b6b, size: 0.035, sizeAttenuation: true }));
    const lg = new THREE.BufferGeometry();
    lg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6 * Math.max(1, capacity)), 3).setUsage(THREE.DynamicDrawUsage));
    lg.setDrawRange(0, 0);
    this.lines = new THREE.LineSegments(lg, new THREE.LineBasicMaterial({ color: 0xffe066 }));
    onTop(this.points);
    onTop(this.lines);
    // the vertices move every frame: no culling by a stale bounding sphere
    this.points.frustumCulled = false;
    this.lines.frustumCulled = false;
    this.group.add(this.points, this.lines);
  }

  setVisible(on) {
    if (this.group.visible !== on) this.viewer.dirty = true;
    this.group.visible = on;
  }

  /// The floor for the ground settings in force ({enabled, height, normal}): the plane
  /// n . x = height, drawn only when enabled.
  setGround(g) {
    if (!g) return;
    const key = `${g.enabled} ${g.height} ${g.normal}`;
    if (key === this.groundKey) return;
    this.groundKey = key;
    const n = g.normal;
    this.floor.visible = g.enabled;
    this.floor.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), new THREE.Vector3(n[0], n[1], n[2]));
    this.floor.position.set(n[0] * g.height, n[1] * g.height, n[2] * g.height);
    this.viewer.dirty = true;
  }

  /// Contacts and foot loads of one frame (view: the Float64Array, at: its offsets).
  update(view, at) {
    // (indices read from the buffer are doubles: `| 0` makes them integers, else V8's Maglev tier
    // boxes each one to index with it, an allocation per contact)
    const n = Math.min(view[at.contactCount] | 0, this.capacity);
    const P = this.points.geometry.attributes.position.array;
    const L = this.lines.geometry.attributes.position.array;
    let lines = 0;
    for (let i = 0; i < n; ++i) {
      const o = at.contacts + at.contactStride * i; // point (3), normal (3), f_n, friction (3), body, other
      const px = view[o], py = view[o + 1], pz = view[o + 2], fn = view[o + 6];
      const s = M_PER_BODY_WEIGHT / this.bodyWeight[view[o + 10] | 0];
      P[3 * i] = px;
      P[3 * i + 1] = py;
      P[3 * i + 2] = pz;
      L[6 * i] = px;
      L[6 * i + 1] = py;
      L[6 * i + 2] = pz;
      L[6 * i + 3] = px + s * (fn * view[o + 3] + view[o + 7]);
      L[6 * i + 4] = py + s * (fn * view[o + 4] + view[o + 8]);
      L[6 * i + 5] = pz + s * (fn * view[o + 5] + view[o + 9]);
      if (fn > 0) ++lines;
    }
    this.points.geometry.setDrawRange(0, n);
    this.lines.geometry.setDrawRange(0, 2 * n);
    this.points.geometry.attributes.position.needsUpdate = true;
    this.lines.geometry.attributes.position.needsUpdate = true;
    let arrows = 0;
    for (let f = 0; f < this.feet.length; ++f) {
      const o = at.feet + at.footStride * f; // body, contacts, force (3), cop (3)
      const foot = this.feet[f];
      if (setForceArrow(foot.arrow, view, o + 5, view, o + 2, foot)) ++arrows;
    }
    this.shown.contacts = n;
    this.shown.lines = lines;
    this.shown.footArrows = arrows;
    this.viewer.dirty = true;
  }

  /// Vertical ground force on human h's feet [N], in frame order, into out[0] and out[1] (NaN
  /// for a foot it does not have), and on all its bodies from the ground into out[2].
  groundReaction(view, at, bodyHuman, h, out) {
    let k = 0;
    for (let f = 0; f < this.feet.length && k < 2; ++f)
      if (this.feet[f].human === h) out[k++] = view[at.feet + at.footStride * f + 4];
    for (; k < 2; ++k) out[k] = NaN;
    const n = Math.min(view[at.contactCount] | 0, this.capacity);
    // the sum in out[2], not in a local: Maglev may keep a loop-carried double as a boxed number
    // (a HeapNumber per addition; seen as 13.6 B per frame in tests/web/browser/alloc.test.mjs)
    out[2] = 0;
    for (let i = 0; i < n; ++i) {
      const o = at.contacts + at.contactStride * i;
      if (view[o + 11] < 0 && bodyHuman[view[o + 10] | 0] === h) out[2] += view[o + 6] * view[o + 5] + view[o + 9];
    }
  }

  /// For the test hook.
  state() {
    return {
      visible: this.group.visible,
      floor: this.floor.visible,
      floorHeight: this.floor.position.z,
      contacts: this.shown.contacts,
      forceLines: this.shown.lines,
      footArrows: this.shown.footArrows,
      arrows: this.shown.lines + this.shown.footArrows,
    };
  }
}
