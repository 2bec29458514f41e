#pragma once
// The cell's one clock. Stages never count ticks themselves: they ask the
// clock whether their period is due.

namespace safecell::sim {

struct Clock {
  long tick = 0;    // ticks since t = 0
  double dt = 1e-3; // s, the control period

  double time() const { return static_cast<double>(tick) * dt; }
  // True on the ticks of a stage that runs every `every` ticks (>= 1), tick 0 included.
  bool Due(long every) const { return tick % every == 0; }
};

}  // namespace safecell::sim
