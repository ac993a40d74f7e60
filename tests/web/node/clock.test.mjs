// The real-time stepping clock of the physics worker (web/clock.js): steps due from wall
// time x speed, the two catch-up clamps, the wait until the next step. Made-up times only.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { StepClock } from '../../../web/clock.js';

const dt = 0.001;

test('due steps follow wall time x speed; taken steps are paid off', () => {
  const c = new StepClock();
  c.start(1000);
  assert.equal(c.due(1010, 1, dt), 10); // 10 ms at speed 1: ten 1 ms steps
  c.took(10, dt, 1);
  assert.ok(Math.abs(c.owed) < 1e-12);
  assert.equal(c.due(1020, 0.5, dt), 5); // half speed
  c.took(5, dt, 0.5);
  assert.equal(c.due(1020.4, 1, dt), 0); // 0.4 ms: not a whole step yet ...
  c.took(0, dt, 1);
  assert.equal(c.due(1021, 1, dt), 1); // ... it carries over
  c.took(1, dt, 1);
  assert.equal(c.due(1031, 4, dt), 40);
});

test('at most maxCredit of wall time is credited per call (a stalled page does not owe minutes)', () => {
  const c = new StepClock({ maxCredit: 0.1 });
  c.start(0);
  assert.equal(c.due(60000, 1, dt), 100);
  assert.equal(c.due(59000, 1, dt), 100, 'time going backwards credits nothing');
});

test('a backlog beyond maxBacklog is dropped (slower than real time instead of spiralling)', () => {
  const c = new StepClock({ maxCredit: 0.1, maxBacklog: 0.05 });
  c.start(0);
  const due = c.due(80, 1, dt);
  assert.equal(due, 80);
  c.took(20, dt, 1); // 60 ms still owed > 50 ms: dropped
  assert.equal(c.owed, 0);
  assert.equal(c.dropped, 1);
  assert.equal(c.due(90, 1, dt), 10);
  c.took(0, dt, 1); // 10 ms owed <= 50 ms: kept
  assert.equal(c.dropped, 1);
  assert.equal(c.due(90, 1, dt), 10);
});

test('wait: wall time until the next step is due', () => {
  const c = new StepClock();
  c.start(0);
  c.due(0.25, 1, dt);
  assert.ok(Math.abs(c.wait(1, dt) - 0.75) < 1e-9);
  assert.ok(Math.abs(c.wait(2, dt) - 0.375) < 1e-9);
  c.due(2, 1, dt);
  assert.equal(c.wait(1, dt), 0);
});
