// Real-time stepping on a fixed dt (docs/web.md, "Time stepping"): the physics worker asks
// this clock how many whole steps are due, takes them (as many as its compute slice allows)
// and reports how many it took. Pure arithmetic on the times it is given (no timers), so
// the Node tests drive it with made-up times.
//
// Catch-up is clamped twice: at most `maxCredit` seconds of wall time are credited per
// call (a stalled tab does not come back owing minutes), and when the steps owed exceed
// `maxBacklog` seconds of sim time the backlog is dropped: a scene too heavy for real time
// runs slower than real time (the measured real-time factor says by how much) instead of
// spiralling.

export class StepClock {
  constructor({ maxCredit = 0.1, maxBacklog = 0.1 } = {}) {
    this.maxCredit = maxCredit; // s of wall time credited per call at most
    this.maxBacklog = maxBacklog; // s of sim time owed at most (scaled by speed)
    this.owed = 0; // sim seconds owed
    this.last = 0; // wall time of the last call [ms]
    this.dropped = 0; // times the backlog was dropped
  }

  /// Start (or resume) at wall time `now` [ms] with nothing owed.
  start(now) {
    this.last = now;
    this.owed = 0;
  }

  /// Credit the wall time since the last call × speed; returns the whole steps of dt due.
  due(now, speed, dt) {
    const wall = Math.min(Math.max(now - this.last, 0) / 1000, this.maxCredit);
    this.last = now;
    this.owed += wall * speed;
    return Math.floor(this.owed / dt + 1e-9);
  }

  /// n steps of dt were taken. Drops the backlog if more than maxBacklog × speed is still owed.
  took(n, dt, speed) {
    this.owed = Math.max(this.owed - n * dt, 0);
    if (this.owed > this.maxBacklog * Math.max(speed, 1)) {
      this.owed = 0;
      ++this.dropped;
    }
  }

  /// Wall time [ms] until the next step is due (0 if one is due now).
  wait(speed, dt) {
    return Math.max((dt - this.owed) / speed, 0) * 1000;
  }
}
