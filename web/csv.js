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

/// The rows live in a ring of preallocated Float64Arrays: once it is full the oldest row's
/// array is overwritten, so recording allocates nothing in steady state.
export class Recorder {
  constructor() {
    this.reset(null);
  }

  reset(model) {
    this.model = model;
    this.rowLength = model ? 16 + model.nq + 2 * model.nv : 16;
    this.capacity = Math.max(1, Math.floor(MAX_VALUES / this.rowLength));
    this.ring = [];
    this.head = 0; // index in ring of the oldest row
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
      if (!this.ring[k]) this.ring[k] = new Float64Array(this.rowLength);
    } else {
      k = this.head; // full: overwrite the oldest
      this.head = (this.head + 1) % this.capacity;
    }
    const row = this.ring[k], f = frame.view, at = frame.at, nq = this.model.nq, nv = this.model.nv;
    row[0] = f[at.time]; row[1] = f[at.kinetic]; row[2] = f[at.potential]; row[3] = f[at.energy];
    for (let i = 0; i < 6; ++i) row[4 + i] = f[at.momentum + i];
    for (let i = 0; i < 3; ++i) {
      row[10 + i] = f[at.angularMomentumCom + i];
      row[13 + i] = f[at.com + i];
    }
    for (let i = 0; i < nq; ++i) row[16 + i] = f[at.q + i];
    for (let i = 0; i < nv; ++i) {
      row[16 + nq + i] = f[at.v + i];
      row[16 + nq + nv + i] = f[at.tau + i];
    }
  }

  /// The recorded rows, oldest first.
  rows() {
    const out = [];
    for (let i = 0; i < this.count; ++i) out.push(this.ring[(this.head + i) % this.capacity]);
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
