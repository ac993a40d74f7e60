// The three.js viewer: one instanced ellipsoid per body (Model::visuals), a joint marker at
// every body origin (the proximal joint centre), ground grid, axes and an orbit camera.
//
// Draws only when something changed (new poses, colours, the camera, the size): an
// unchanged scene costs nothing. On a software WebGL renderer (SwiftShader, llvmpipe: no
// GPU, e.g. headless Chromium with --disable-gpu) every pixel and vertex is shaded on the
// CPU and, with software compositing, the page's thread waits for each drawn frame; there
// the viewer draws cheaper (no multisampling, Lambert instead of physically based shading,
// coarser ellipsoids). `?quality=high` / `?quality=low` in the URL forces either.
//
// The core is z-up, three.js is y-up. The conversion lives in ONE place: `this.core`, a
// group rotated -90 deg about x, holds everything given in core coordinates. Poses go into
// it unchanged; picking converts hit points back with core.worldToLocal.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { POSE_POSITION, POSE_QUATERNION, poseAt, poseOffset } from './pose.js';

const BASE_COLOR = new THREE.Color();
const SELECTED = new THREE.Color(0xffd43b);
const LOCKED = new THREE.Color(0xe8590c);
const MARKER = new THREE.Color(0x868e96);

// scratch of showArrow(): nothing is allocated per frame
const _dir = new THREE.Vector3();
const DAMPING_SETTLE_MS = 3000; // the orbit controls' damping (factor 0.05 per frame) is done by then

/// The WebGL renderer's name, and whether it is a software rasteriser.
export function probeRenderer() {
  try {
    const c = document.createElement('canvas');
    const gl = c.getContext('webgl2') || c.getContext('webgl');
    if (!gl) return { name: 'none', software: false };
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    const name = String(gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return { name, software: /swiftshader|llvmpipe|softpipe|software/i.test(name) };
  } catch (e) {
    return { name: 'unknown', software: false };
  }
}

export class Viewer {
  constructor(container) {
    this.container = container;
    this.gpu = probeRenderer();
    const q = new URLSearchParams(location.search).get('quality');
    this.low = q === 'low' || (q !== 'high' && this.gpu.software);
    this.renderer = new THREE.WebGLRenderer({ antialias: !this.low, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setSize(container.clientWidth, container.clientHeight);
    container.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1b1f24);
    this.camera = new THREE.PerspectiveCamera(45, container.clientWidth / container.clientHeight, 0.05, 500);
    this.camera.position.set(3.2, 1.8, 3.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 1, 0);
    this.controls.enableDamping = true;
    this.dirty = true; // draw at the next render()
    this.controls.addEventListener('change', () => { this.dirty = true; });
    // The controls need update() only while the user moves the camera and while its
    // damping settles afterwards (an idle update() costs allocations in three.js).
    this.controlsUntil = 0;
    this.controls.addEventListener('start', () => { this.controlsUntil = Infinity; });
    this.controls.addEventListener('end', () => { this.controlsUntil = performance.now() + DAMPING_SETTLE_MS; });

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(4, 8, 5);
    this.scene.add(sun);

    // z-up core frame inside the y-up three.js world: core (x, y, z) -> three (x, z, -y).
    this.core = new THREE.Group();
    this.core.rotation.x = -Math.PI / 2;
    this.scene.add(this.core);
    this.core.updateMatrixWorld(); // (constant: coreToWorld reads it without updating)

    this.grid = new THREE.GridHelper(20, 40, 0x556070, 0x303840); // the core's z = 0 plane
    this.scene.add(this.grid);
    this.core.add(new THREE.AxesHelper(0.5)); // red x (anterior), green y (left), blue z (up)

    this.arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 1, 0x74c0fc, 0.08, 0.05);
    this.arrow.visible = false;
    this.core.add(this.arrow);

    this.raycaster = new THREE.Raycaster();
    this.bodies = null;
    this.markers = null;
    this.selectedBody = -1;
    this.lockedBodies = new Set();

    window.addEventListener('resize', () => this.resize());
  }

  resize() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.renderer.setSize(w, h);
    this.dirty = true;
  }

  /// (Re)create the meshes for a model description from the bridge.
  setModel(model) {
    for (const m of [this.bodies, this.markers]) {
      if (m) {
        this.core.remove(m);
        m.geometry.dispose();
        m.material.dispose();
      }
    }
    this.model = model;
    this.visualBodies = []; // instance -> body
    model.visuals.forEach((v, b) => { if (v.present) this.visualBodies.push(b); });
    // per instance: the ellipsoid's centre (3) and semi-axes (3) in its body frame
    this.visualShape = new Float64Array(6 * this.visualBodies.length);
    this.visualBodies.forEach((b, i) => {
      const v = model.visuals[b];
      this.visualShape.set(v.center, 6 * i);
      this.visualShape.set(v.semiAxes, 6 * i + 3);
    });
    // coarser ellipsoids for crowds (100 humans are 1600 instances) and for software GL
    const [ws, hs] = model.humans > 20 ? (this.low ? [8, 6] : [14, 10]) : this.low ? [16, 12] : [24, 16];
    const geo = new THREE.SphereGeometry(1, ws, hs);
    const mat = this.low ? new THREE.MeshLambertMaterial() : new THREE.MeshStandardMaterial({ roughness: 0.6, metalness: 0.05 });
    this.bodies = new THREE.InstancedMesh(geo, mat, Math.max(1, this.visualBodies.length));
    this.bodies.count = this.visualBodies.length;
    this.bodies.frustumCulled = false;
    this.core.add(this.bodies);

    const mgeo = this.low ? new THREE.SphereGeometry(0.018, 8, 6) : new THREE.SphereGeometry(0.018, 12, 8);
    const mmat = this.low ? new THREE.MeshLambertMaterial() : new THREE.MeshStandardMaterial({ roughness: 0.4 });
    this.markers = new THREE.InstancedMesh(mgeo, mmat, Math.max(1, model.nbodies));
    this.markers.count = model.nbodies;
    this.markers.frustumCulled = false;
    this.markers.renderOrder = 1;
    mmat.depthTest = false; // markers stay visible inside the ellipsoids
    mmat.transparent = true;
    this.markers.visible = model.humans <= 20; // crowds: markers would hide the bodies (and cost)
    this.core.add(this.markers);
    this.updateColors();
  }

  humanColor(h) {
    return BASE_COLOR.clone().setHSL((0.58 + 0.618 * h) % 1, 0.35, 0.62);
  }

  /// Highlight the selected body and every body with a locked DOF.
  setHighlights(selectedBody, lockedBodies) {
    this.selectedBody = selectedBody;
    this.lockedBodies = lockedBodies;
    this.updateColors();
  }

  updateColors() {
    if (!this.bodies) return;
    this.visualBodies.forEach((b, i) => {
      let c = this.humanColor(this.model.bodyHuman[b]);
      if (this.lockedBodies.has(b)) c = c.clone().lerp(LOCKED, 0.75);
      if (b === this.selectedBody) c = SELECTED;
      this.bodies.setColorAt(i, c);
    });
    for (let b = 0; b < this.model.nbodies; ++b) {
      const c = b === this.selectedBody ? SELECTED : this.lockedBodies.has(b) ? LOCKED : MARKER;
      this.markers.setColorAt(b, c);
    }
    if (this.bodies.instanceColor) this.bodies.instanceColor.needsUpdate = true;
    if (this.markers.instanceColor) this.markers.instanceColor.needsUpdate = true;
    this.dirty = true;
  }

  /// Place every body from the poses (7 per body, core world frame, pose.js) starting at
  /// `offset` in `view`. Writes the instance matrices directly: per ellipsoid
  /// M = [R S | p + R c] with R the body rotation, S = diag(semi-axes), c the centre.
  update(view, offset) {
    // Reads the poses straight from the buffer (no Vector3/Quaternion in the loop, no call
    // with double arguments): the loop allocates nothing at any V8 tier that unboxes doubles.
    const out = this.bodies.instanceMatrix.array, shape = this.visualShape, vb = this.visualBodies;
    for (let i = 0; i < vb.length; ++i) {
      const pose = poseOffset(offset, vb[i]), o = pose + POSE_POSITION, oq = pose + POSE_QUATERNION;
      const qx = view[oq], qy = view[oq + 1], qz = view[oq + 2], qw = view[oq + 3];
      // rotation matrix of the unit quaternion (as THREE.Matrix4.compose)
      const x2 = qx + qx, y2 = qy + qy, z2 = qz + qz;
      const xx = qx * x2, xy = qx * y2, xz = qx * z2, yy = qy * y2, yz = qy * z2, zz = qz * z2;
      const wx = qw * x2, wy = qw * y2, wz = qw * z2;
      const r00 = 1 - (yy + zz), r01 = xy - wz, r02 = xz + wy;
      const r10 = xy + wz, r11 = 1 - (xx + zz), r12 = yz - wx;
      const r20 = xz - wy, r21 = yz + wx, r22 = 1 - (xx + yy);
      const k = 6 * i, cx = shape[k], cy = shape[k + 1], cz = shape[k + 2], sx = shape[k + 3], sy = shape[k + 4], sz = shape[k + 5];
      const m = 16 * i; // column-major
      out[m] = r00 * sx; out[m + 1] = r10 * sx; out[m + 2] = r20 * sx; out[m + 3] = 0;
      out[m + 4] = r01 * sy; out[m + 5] = r11 * sy; out[m + 6] = r21 * sy; out[m + 7] = 0;
      out[m + 8] = r02 * sz; out[m + 9] = r12 * sz; out[m + 10] = r22 * sz; out[m + 11] = 0;
      out[m + 12] = view[o] + r00 * cx + r01 * cy + r02 * cz;
      out[m + 13] = view[o + 1] + r10 * cx + r11 * cy + r12 * cz;
      out[m + 14] = view[o + 2] + r20 * cx + r21 * cy + r22 * cz;
      out[m + 15] = 1;
    }
    this.bodies.instanceMatrix.needsUpdate = true;
    this.dirty = true;
    if (this.markers.visible) {
      const mk = this.markers.instanceMatrix.array, nb = this.model.nbodies;
      for (let b = 0; b < nb; ++b) {
        const o = poseOffset(offset, b) + POSE_POSITION, m = 16 * b; // identity rotation, set once in setModel
        mk[m + 12] = view[o];
        mk[m + 13] = view[o + 1];
        mk[m + 14] = view[o + 2];
      }
      this.markers.instanceMatrix.needsUpdate = true;
    }
  }

  /// Aim the camera at the bodies: `count` poses at `offset` in `view` (core coordinates).
  frameAll(view, offset, count) {
    const box = new THREE.Box3();
    const p = new THREE.Vector3();
    for (let b = 0; b < count; ++b) {
      poseAt(view, offset, b, p, null);
      box.expandByPoint(p);
    }
    box.expandByScalar(0.6);
    this.core.updateMatrixWorld();
    box.applyMatrix4(this.core.matrixWorld);
    const c = box.getCenter(new THREE.Vector3());
    const r = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1.2);
    this.controls.target.copy(c);
    this.followInit = false;
    const dir = new THREE.Vector3(1, 0.55, 1).normalize();
    this.camera.position.copy(c).addScaledVector(dir, r / Math.sin((this.camera.fov * Math.PI) / 360));
    this.controls.update();
    this.dirty = true;
  }

  /// Keep the camera's offset to the origin of `body` (its pose at `offset` in `view`, core
  /// coordinates, pose.js): the orbit target follows it, so falling or drifting humans stay in
  /// view. Reads the buffer and writes the vectors' fields itself: allocates nothing.
  follow(view, offset, body) {
    const o = poseOffset(offset, body) + POSE_POSITION, x = view[o], y = view[o + 1], z = view[o + 2];
    const e = this.core.matrixWorld.elements; // core -> world (affine), as Vector3.applyMatrix4
    const t = this.controls.target;
    const dx = e[0] * x + e[4] * y + e[8] * z + e[12] - t.x;
    const dy = e[1] * x + e[5] * y + e[9] * z + e[13] - t.y;
    const dz = e[2] * x + e[6] * y + e[10] * z + e[14] - t.z;
    if (!this.followInit) {
      this.followInit = true;
      return;
    }
    if (dx === 0 && dy === 0 && dz === 0) return;
    const c = this.camera.position;
    t.x += dx; t.y += dy; t.z += dz;
    c.x += dx; c.y += dy; c.z += dz;
    this.dirty = true;
  }

  /// Body under a client (CSS pixel) position: {body, pointCore} or null.
  pick(clientX, clientY) {
    if (!this.bodies) return null;
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    this.bodies.computeBoundingSphere(); // (the instances move every frame; only picking needs it)
    const hits = this.raycaster.intersectObject(this.bodies, false);
    if (!hits.length) return null;
    const hit = hits[0];
    return { body: this.visualBodies[hit.instanceId], pointCore: this.core.worldToLocal(hit.point.clone()), pointWorld: hit.point.clone() };
  }

  /// Where the mouse ray meets the camera-facing plane through a three.js world point; in core coordinates.
  dragTarget(clientX, clientY, planePointWorld) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const normal = this.camera.getWorldDirection(new THREE.Vector3());
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, planePointWorld);
    const out = new THREE.Vector3();
    if (!this.raycaster.ray.intersectPlane(plane, out)) return null;
    return this.core.worldToLocal(out);
  }

  /// Core-frame point (a THREE.Vector3) -> three.js world point, into `out`.
  coreToWorld(p, out = new THREE.Vector3()) {
    return out.copy(p).applyMatrix4(this.core.matrixWorld);
  }

  /// Draw the drag force as an arrow from `from` along `force` (core coordinates).
  showArrow(from, force, length) {
    if (!from) {
      if (this.arrow.visible) this.dirty = true;
      this.arrow.visible = false;
      return;
    }
    const dir = _dir.set(force[0], force[1], force[2]);
    const n = dir.length();
    if (n < 1e-9) {
      if (this.arrow.visible) this.dirty = true;
      this.arrow.visible = false;
      return;
    }
    this.arrow.position.set(from[0], from[1], from[2]);
    this.arrow.setDirection(dir.divideScalar(n));
    this.arrow.setLength(Math.max(length, 0.05), 0.08, 0.05);
    this.arrow.visible = true;
    this.dirty = true;
  }

  /// Draw, if anything changed since the last draw (the orbit controls' damping counts).
  /// Returns whether it drew. now: the animation frame's time [ms].
  render(now = performance.now()) {
    if (now < this.controlsUntil) this.controls.update(); // (fires 'change' while the camera moves)
    if (!this.dirty) return false;
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
    return true;
  }
}
