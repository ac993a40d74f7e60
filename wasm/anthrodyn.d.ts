// TypeScript declarations of the anthrodyn WebAssembly module (wasm/bindings_simulation.cpp:
// Simulation over the core Scene, core/sim/scene.hpp; wasm/bindings_mocap.cpp: Mocap).
//
// Conventions (docs/conventions.md): SI units, world frame z up, spatial vectors angular first,
// quaternions (x, y, z, w), free-joint velocity in the body frame.
//
// Every method that takes an index or a name checks it and throws a JavaScript Error with
// a message naming the argument and the valid range (e.g. "DOF index = 40: must be an
// integer index in [0, 39)"); errors raised by the C++ core (bad height, non-finite state,
// ...) are thrown as Errors carrying the C++ message.
//
// In Node (>= 18) pass `wasmBinary` (read with fs) to the factory: the module is built for
// the web environment and would otherwise fetch() its .wasm by URL.

/** Anthropometric inputs of one human; fields left out keep their current/default value. */
export interface HumanParams {
  /** "male" | "female" */
  sex: string;
  /** years; the range depends on the population (see the core's populationAgeRange) */
  age: number;
  /** stature [m], [0.5, 2.5] */
  height: number;
  /** body mass [kg], [2, 300], BMI in [10, 80] */
  mass: number;
  /** one of populationNames() */
  population: string;
}

export type ControlMode = 'free' | 'torque' | 'locked' | 'angle' | 'velocity' | 'acceleration';
export type AlgorithmName = 'aba' | 'lagrange';
export type IntegratorName = 'euler' | 'rk4';
/** A DOF by index into dofNames() or by name ("h0/r_knee_flexion"). */
export type Dof = number | string;
export type Vec3Like = ArrayLike<number>;

export interface Visual {
  present: boolean;
  /** ellipsoid centre in the body frame [m] */
  center: [number, number, number];
  /** semi-axes along the body frame's x, y, z [m] */
  semiAxes: [number, number, number];
}

export interface HumanRange {
  firstBody: number;
  bodyCount: number;
  firstDof: number;
  dofCount: number;
  firstQ: number;
  nq: number;
}

/** Offsets (in doubles) of the blocks of the frame buffer; `length` = total size. */
export interface FrameLayout {
  time: number;
  kinetic: number;
  potential: number;
  /** kinetic + potential */
  energy: number;
  /** 6: [angular momentum about the world origin (3); linear momentum (3)], world frame */
  momentum: number;
  /** 3: angular momentum about the centre of mass, world frame */
  angularMomentumCom: number;
  /** 3: centre of mass, world frame */
  com: number;
  /** 1: number of unlocked DOFs */
  activeDofs: number;
  /** 1: DOFs whose acceleration was prescribed (controls, active limits) in the last step */
  prescribedDofs: number;
  /** 7 per body: [px, py, pz, qx, qy, qz, qw], world pose */
  poses: number;
  /** nq */
  q: number;
  /** nv */
  v: number;
  /** nv: joint accelerations of the last step */
  qdd: number;
  /** nv: generalized forces applied in the last step */
  tau: number;
  /** 6 per body: spatial force [n; f] the joint transmits parent -> child, body coordinates */
  jointForces: number;
  /** 1: contacts of the last step in the contact block (Simulator::contactCount(), first dynamics evaluation) */
  contactCount: number;
  /** 1: overlapping pairs beyond the contact buffers so far (they get no force) */
  contactOverflow: number;
  /** footStride per foot (footBodies() order): [body, contacts, fx, fy, fz, cop_x, cop_y, cop_z],
   *  total ground force on the foot [N] and its centre of pressure [m], world */
  feet: number;
  /** size: number of feet */
  footCount: number;
  /** size: doubles per foot (8) */
  footStride: number;
  /** contactStride per contact, maxContacts of them (the first contactCount in use):
   *  [px, py, pz, nx, ny, nz, fn, ftx, fty, ftz, body, other], world; the force on `body` is
   *  fn n + ft (other: the body pushing it, -1 = the ground) */
  contacts: number;
  /** size: doubles per contact (12) */
  contactStride: number;
  /** size: capacity of the contact block (Simulator::maxContacts()) */
  maxContacts: number;
  length: number;
}

/** The ground half-space (core/contact/ground.hpp): n . x = height, n out of the ground. */
export interface GroundSettings {
  enabled: boolean;
  /** [m], any finite */
  height: number;
  /** unit normal (read only here: +z for the scenes) */
  normal: [number, number, number];
  /** Coulomb mu >= 0 of segment-ground contacts (default 0.8) */
  friction: number;
  /** Newton e in [0, 1] (the rigid model; the compliant one takes its restitution from the dissipation) */
  restitution: number;
}

/** Contact model and parameters (core/contact/contact_settings.hpp, docs/contact.md). */
export interface ContactSettings {
  /** one of contactModelNames() */
  model: string;
  /** Hunt-Crossley k [N/m^p], > 0 (default 1e6) */
  stiffness: number;
  /** p in [1, 3] (default 1.5) */
  exponent: number;
  /** c [s/m] >= 0 (default 2) */
  dissipation: number;
  /** smooth Coulomb v_s [m/s] > 0 (default 0.05) */
  transitionVelocity: number;
  /** mu of segment-segment contacts >= 0 (default 0.5) */
  friction: number;
  /** segment contact within one human (default off) */
  selfCollision: boolean;
  /** segment contact between humans (default off) */
  bodyCollision: boolean;
}

export interface Contact {
  body: number;
  /** -1: the ground */
  other: number;
  point: [number, number, number];
  normal: [number, number, number];
  depth: number;
  normalForce: number;
  friction: [number, number, number];
}

export interface FootLoad {
  body: number;
  force: [number, number, number];
  cop: [number, number, number];
  contacts: number;
}

export class Simulation {
  /** Does this module have threads? (true only for anthrodyn-mt.mjs) */
  static threadsAvailable(): boolean;
  /** One default human (male, 30 y, 1.75 m, 75 kg) standing at the origin; ABA, RK4, dt = 1 ms. */
  constructor();
  delete(): void;

  // ---- humans (every change rebuilds the scene model; other humans keep state and controls)
  humanCount(): number;
  human(index: number): HumanParams;
  /** Replace all humans (1..100); states start from the standing layout. */
  setHumans(humans: Partial<HumanParams>[]): void;
  /** Append a human (missing fields copied from the last human); returns its index. */
  addHuman(params?: Partial<HumanParams>): number;
  removeHuman(index: number): void;
  /** Rebuild one human with new parameters; its joint state and controls are kept (a
   *  preset's angle trajectories become fixed targets). Gravity and settings are kept. */
  setHuman(index: number, params: Partial<HumanParams>): void;
  /** 1..100: removes from the end or appends copies of the last human. */
  setHumanCount(count: number): void;
  humanRange(index: number): HumanRange;
  humanOfBody(body: number): number;

  // ---- scenario presets (scenarioNames(): free, freefall, astronaut, somersault, twist, drop, stand, topple, ...)
  /** Replace the simulation by a core preset with as many humans as now; the presets build
   *  default humans and set their own dt, integrator, gravity and controls. */
  runScenario(name: string): void;
  /** The last preset run, or "custom" after any rebuild. */
  scenario(): string;

  // ---- model description
  nq(): number;
  nv(): number;
  nbodies(): number;
  dofNames(): string[];
  bodyNames(): string[];
  jointNames(): string[];
  bodyParents(): number[];
  /** body whose joint owns each DOF */
  dofBodies(): number[];
  dofLower(): Float64Array;
  dofUpper(): Float64Array;
  /** index in q of each DOF's scalar coordinate, -1 for free-joint DOFs */
  dofQIndex(): number[];
  /** first q index of each body's joint */
  bodyQIndex(): number[];
  bodyNq(): number[];
  bodyMasses(): number[];
  visuals(): Visual[];
  /** The scene model as the core's JSON model file ("anthrodyn-model" v1, docs/model-format.md):
   *  placements, inertias, joint axes, limits; numbers exact (shortest round-trip form). */
  modelJson(): string;
  dofIndex(name: string): number;

  // ---- state (copies)
  time(): number;
  q(): Float64Array;
  v(): Float64Array;
  /** Checked (sizes, finite, unit quaternions); time back to 0; becomes the reset state. */
  setState(q: ArrayLike<number>, v: ArrayLike<number>): void;
  reset(): void;

  // ---- settings
  setAlgorithm(name: AlgorithmName): void;
  algorithm(): AlgorithmName;
  setIntegrator(name: IntegratorName): void;
  integrator(): IntegratorName;
  /** (0, 0.1] s */
  setTimeStep(dt: number): void;
  timeStep(): number;
  /** Threads of a step, in [1, 64] (core Simulator::setThreads; same results bit for bit). More
   *  than 1 only in the threaded module (anthrodyn-mt.mjs), at most its threadPool + 1. */
  setThreads(n: number): void;
  threads(): number;
  setGravity(g: Vec3Like): void;
  /** The ground half-space on/off (a new scene has it on; the weightless presets off). */
  setGroundEnabled(on: boolean): void;
  groundEnabled(): boolean;
  /** Any subset of {enabled, height, friction, restitution} over the ground in force; checked
   *  by the core (an Error naming the field; unknown fields are an error). */
  setGround(ground: Partial<Omit<GroundSettings, 'normal'>>): void;
  ground(): GroundSettings;
  /** Any subset of the fields over the settings in force; checked by the core (an Error naming
   *  the field). */
  setContactSettings(settings: Partial<ContactSettings>): void;
  contactSettings(): ContactSettings;
  /** contacts of the last step (a query; the page reads the frame's contact block) */
  contactCount(): number;
  contacts(): Contact[];
  /** per foot of footBodies() (empty before the first step) */
  footLoads(): FootLoad[];
  footBodies(): number[];
  /** capacity of the frame's contact block */
  maxContacts(): number;
  contactOverflow(): number;
  setLimitsEnabled(on: boolean): void;
  limitsEnabled(): boolean;
  /** Time constant [s] of the velocity and angle tracking laws, (0, 10]; default 0.05. */
  setTrackingTimeConstant(T: number): void;
  trackingTimeConstant(): number;
  /** How acceleration targets are met. */
  setAccelerationSolver(name: 'hybrid' | 'test-force'): void;
  accelerationSolver(): 'hybrid' | 'test-force';

  // ---- per-DOF control
  setControl(dof: Dof, mode: ControlMode, target?: number): void;
  controlMode(dof: Dof): ControlMode;
  controlTarget(dof: Dof): number;
  controlModes(): ControlMode[];
  /** controlTarget() of every DOF, in one call (a copy). */
  controlTargets(): Float64Array;
  lock(dof: Dof): void;
  unlock(dof: Dof): void;
  isLocked(dof: Dof): boolean;
  activeDofs(): number;
  prescribedDofs(): number;
  activeBodies(): number;

  // ---- external forces (stay until cleared)
  /** Force (world frame, N) at a point given in body coordinates (m). */
  setExternalForce(body: number, pointBody: Vec3Like, forceWorld: Vec3Like): void;
  clearExternalForces(): void;
  /** [px, py, pz, vx, vy, vz]: world position and velocity of a body point now. */
  bodyPoint(body: number, pointBody: Vec3Like): Float64Array;

  // ---- stepping
  /** n fixed steps (0..1e6); throws (and keeps the last good state) if the state turns non-finite. */
  step(n: number): void;

  // ---- per-frame output: ONE call fills the buffer
  /** Fill the frame buffer; returns its byte address: new Float64Array(HEAPF64.buffer, ptr, layout.length). */
  frame(): number;
  framePointer(): number;
  /** A view over the frame buffer (no copy); take it again after anything that may grow memory. */
  frameView(): Float64Array;
  frameLayout(): FrameLayout;

  /** Stateless forward dynamics on the current model by a core method (ABA, CRBA + Cholesky,
   *  or Baraff's Lagrange multipliers), for cross-checks. */
  forwardDynamics(q: ArrayLike<number>, v: ArrayLike<number>, tau: ArrayLike<number>, method: 'aba' | 'crba' | 'lagrange'): Float64Array;
}

/** Offsets (in doubles) of the blocks of a Mocap buffer; block X holds frameCount() rows of XStride values, row-major. */
export interface MocapLayout {
  /** joint coordinates per frame (nq: root position, quaternion x y z w, joint angles) */
  q: number; qStride: number;
  /** smoothed velocities (nv) */
  v: number; vStride: number;
  /** smoothed accelerations (nv) */
  a: number; aStride: number;
  /** inverse dynamics (RNEA with the foot forces applied) per DOF (nv): [0..5] the residual left at the root (pelvis frame), then joint torques [N m] (divide by mass() for N m/kg) */
  tau: number; tauStride: number;
  /** force part of the residual wrench left at the pelvis once the feet carry their share, world [N] (x, y, z; z up): small in support phases */
  rootForce: number; rootForceStride: number;
  /** its moment about the centre of mass, world [N m] */
  rootMoment: number; rootMomentStride: number;
  /** centre of mass, world [m] */
  com: number; comStride: number;
  /** the whole external force the motion needs, M (a_com - g), world [N]: ~body weight when standing */
  externalForce: number; externalForceStride: number;
  /** ground reaction force per foot, world [N]: right (x, y, z), then left (x, y, z) */
  footForce: number; footForceStride: number;
  /** centre of pressure per foot on the floor, world [m]: right (x, y, z), left (x, y, z); NaN without vertical load */
  footCop: number; footCopStride: number;
  /** vertical free moment per foot [N m]: right, left */
  footFreeMoment: number; footFreeMomentStride: number;
  /** contact flag per foot (1 in contact, 0 not): right, left */
  footContact: number; footContactStride: number;
  /** body poses from q (7 per body: position, quaternion x y z w), as Simulation frame poses */
  poses: number; posesStride: number;
  length: number;
}

/**
 * A BVH clip run once through the core's motion-capture pipeline (core/mocap/mocap_dynamics.hpp): parse
 * the text, retarget onto ONE human built from `human` (names without the h<k>/ prefix; joints mapped
 * from the skeleton itself), Savitzky-Golay differentiation, the ground reaction under each foot
 * (estimated from the kinematics), inverse dynamics per frame with those foot forces applied. Frames the core trims at the
 * ends (a reference pose that jumps away from the clip) are left out: row k is file frame
 * firstFrame() + k. Bad text throws an Error naming the line, e.g.
 * "BVH: line 4: expected a number for OFFSET of joint Hips, found \"x\"".
 * Free with delete().
 */
export class Mocap {
  /** unit: "auto" (default: inferred from the skeleton), "m", "cm", "mm", "in", "cmu"; source names the text in messages */
  constructor(bvhText: string, human: Partial<HumanParams>, unit?: string, source?: string);
  /** frames used (after trimming) */
  frameCount(): number;
  /** frames in the file */
  fileFrameCount(): number;
  firstFrame(): number;
  /** [s] */
  frameTime(): number;
  /** rows [interiorBegin, interiorEnd) have a centred differentiation window (the end rows are noisier) */
  interiorBegin(): number;
  interiorEnd(): number;
  cutoffHz(): number;
  unit(): string;
  unitInferred(): boolean;
  /** our leg length / the BVH's (root path scaling) */
  scale(): number;
  /** how the segment map was found from the skeleton (legs, spine, arms) */
  mapSummary(): string;
  /** world height of the floor under the feet [m] (estimated from the soles) */
  floorHeight(): number;
  /** [kg] */
  mass(): number;
  /** m |g| [N] */
  bodyWeight(): number;
  human(): HumanParams;
  nq(): number;
  nv(): number;
  nbodies(): number;
  dofNames(): string[];
  bodyNames(): string[];
  bodyParents(): number[];
  dofBodies(): number[];
  /** index in q of each DOF's scalar coordinate, -1 for the free root's DOFs */
  dofQIndex(): number[];
  visuals(): Visual[];
  /** ALL results in one buffer: a view over the heap (no copy; detached when memory grows — take it again or slice() it) */
  data(): Float64Array;
  /** byte address of the buffer: new Float64Array(HEAPF64.buffer, ptr, dataLength()) */
  dataPointer(): number;
  dataLength(): number;
  layout(): MocapLayout;
  delete(): void;
}

export interface AnthrodynModule {
  Simulation: typeof Simulation;
  Mocap: typeof Mocap;
  scenarioNames(): string[];
  /** the contact models of the core (contactModelNames(): "compliant", ...) */
  contactModelNames(): string[];
  scenarioDescription(name: string): string;
  /** suggested duration to watch [s] */
  scenarioDuration(name: string): number;
  populationNames(): string[];
  HEAPF64: Float64Array;
}

export interface ModuleOptions {
  /** the .wasm bytes (required in Node) */
  wasmBinary?: ArrayBuffer | Uint8Array;
  /** anthrodyn-mt.mjs only (required there): Web Workers to preload for threads; setThreads(n)
   *  needs n - 1 idle ones (web/physics.worker.js passes 2 (n - 1)) */
  threadPool?: number;
  locateFile?: (path: string, prefix: string) => string;
}

export default function createAnthrodyn(options?: ModuleOptions): Promise<AnthrodynModule>;
