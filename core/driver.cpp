// The one loop that steps a scene.
#include "core/driver.hpp"

namespace tribo::core {

DriveResult drive(const Scene& scene, State& state, Workspace& ws, std::int64_t last_step,
                  std::span<StepObserver* const> observers, const std::atomic<int>* stop) {
  DriveResult r;
  while (state.step < last_step) {
    r.status = step(scene, state, ws);
    if (r.status != StepStatus::ok) {
      r.end = DriveEnd::failed;
      return r;
    }
    ++r.steps;
    for (StepObserver* o : observers) {
      if (!o->after_step(scene, state, ws)) {
        r.end = DriveEnd::observer;
        r.stopped_by = o;
        return r;
      }
    }
    if (stop != nullptr) {
      if (const int sig = stop->load(std::memory_order_relaxed); sig != 0) {
        r.end = DriveEnd::signal;
        r.signal = sig;
        return r;
      }
    }
  }
  return r;
}

}  // namespace tribo::core
