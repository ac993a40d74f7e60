// Records the run (one row per drawn frame while playing) and exports it as CSV.
//
// Header (documented in docs/web.md):
//   time,kinetic,potential,energy,h_ang_x,h_ang_y,h_ang_z,h_lin_x,h_lin_y,h_lin_z,
//   L_com_x,L_com_y,L_com_z,com_x,com_y,com_z,
//   then q:<coordinate> for every entry of q (scalar DOFs by DOF name; each free joint as
//   <joint>.px .py .pz .qx .qy .qz .qw), v:<dof> and tau:<dof> for every DOF.
// Units SI, world frame z up; quaternions (x, y, z, w); free-joint velocity in the body frame.
export const CSV_FIXED_HEADER = [
  'time', 'kinetic', 'potential', 'energy',
  'h_ang_x', 'h_ang_y', 'h_ang_z', 'h_lin_x', 'h_lin_y', 'h_lin_z',
  'L_com_x', 'L_com_y', 'L_com_z', 'com_x', 'com_y', 'com_z',
];

const MAX_VALUES = 8e6; // ~64 MB of samples; older rows are dropped beyond that

/// A label for every entry of q: the DOF name for scalar coordinates, <joint>.px ... .qw for
/// free joints and <joint>.qx ... .qw for spherical joints.
export function qLabels(model) {
  const labels = new Array(model.nq);
  for (let b = 0; b < model.nbodies; ++b) {
    const q0 = model.bodyQIndex[b], n = model.bodyNq[b];
    const dofs = model.bodyDofs[b];
    const names = n === 7 ? ['px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw'] : ['qx', 'qy', 'qz', 'qw'];
    for (let k = 0; k < n; ++k) {
      const d = dofs.find((dd) => model.dofQIndex[dd] === q0 + k);
      labels[q0 + k] = d !== undefined ? model.dofNames[d] : `${model.jointNames[b]}.${names[k] ?? k}`;
    }
  }
  return labels;
}

/// The rows live in a ring in one Float64Array of `capacity` rows, made when the model changes
/// (its pages are untouched, so not yet in memory, until rows are written): once it is full the
/// oldest row is overwritten, so recording allocates nothing, from the first row on.
export class Recorder {
  constructor() {
    this.data = new Float64Array(0);
    this.reset(null);
  }

  reset(model) {
    this.model = model;
    this.rowLength = model ? 16 + model.nq + 2 * model.nv : 16;
    this.capacity = Math.max(1, Math.floor(MAX_VALUES / this.rowLength));
    const size = model ? this.capacity * this.rowLength : 0; // (no rows without a model)
    if (this.data.length !== size) {
      this.data = new Float64Array(0); // (the old ring can go before the new one is made)
      this.data = new Float64Array(size);
    }
    this.head = 0; // ring index of the oldest row
    this.count = 0;
    this.header = model
      ? [
          ...CSV_FIXED_HEADER,
          ...qLabels(model).map((l) => `q:${l}`),
          ...model.dofNames.map((n) => `v:${n}`),
          ...model.dofNames.map((n) => `tau:${n}`),
        ]
      : CSV_FIXED_HEADER.slice();
  }

  /// One row from a frame (a Frame of bridge.js: view + offsets `at`).
  record(frame) {
    let k;
    if (this.count < this.capacity) {
      k = (this.head + this.count++) % this.capacity;
    } else {
      k = this.head; // full: overwrite the oldest
      this.head = (this.head + 1) % this.capacity;
    }
    const row = this.data, r = k * this.rowLength, f = frame.view, at = frame.at, nq = this.model.nq, nv = this.model.nv;
    row[r] = f[at.time]; row[r + 1] = f[at.kinetic]; row[r + 2] = f[at.potential]; row[r + 3] = f[at.energy];
    for (let i = 0; i < 6; ++i) row[r + 4 + i] = f[at.momentum + i];
    for (let i = 0; i < 3; ++i) {
      row[r + 10 + i] = f[at.angularMomentumCom + i];
      row[r + 13 + i] = f[at.com + i];
    }
    const q = r + 16, v = q + nq, tau = v + nv;
    for (let i = 0; i < nq; ++i) row[q + i] = f[at.q + i];
    for (let i = 0; i < nv; ++i) {
      row[v + i] = f[at.v + i];
      row[tau + i] = f[at.tau + i];
    }
  }

  /// The recorded rows, oldest first (views into the ring).
  rows() {
    const out = [];
    for (let i = 0; i < this.count; ++i) {
      const r = ((this.head + i) % this.capacity) * this.rowLength;
      out.push(this.data.subarray(r, r + this.rowLength));
    }
    return out;
  }

  toCsv() {
    const lines = [this.header.join(',')];
    for (const r of this.rows()) lines.push(Array.from(r, (x) => (Number.isFinite(x) ? x.toPrecision(12) : '')).join(','));
    return lines.join('\n') + '\n';
  }

  download(filename = 'anthrodyn-run.csv') {
    const blob = new Blob([this.toCsv()], { type: 'text/csv' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = filename;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  }
}
