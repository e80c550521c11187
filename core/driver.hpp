// The one loop that steps a scene: the preparation's compaction, a run's shear stage (fresh or restarted) and
// `check --probe` all go through drive(); what each stage does between steps (series, snapshots, checkpoints,
// the energy check, the rest criterion, progress) is its observers' (docs/architecture.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <span>
#include <utility>

#include "core/scene.hpp"
#include "core/state.hpp"
#include "core/step.hpp"

namespace tribo::core {

// Watches a driven run: called after every step that succeeded, in the order the observers are given, with
// the state at the step's end and the step's records. Returns false to end the run after this step (the
// observer keeps why). One call per step per observer, outside the solver's loops.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual bool after_step(const Scene& scene, const State& state, const Workspace& ws) = 0;

 protected:
  StepObserver() = default;
  StepObserver(const StepObserver&) = default;
  StepObserver& operator=(const StepObserver&) = default;
};

// An observer made of a callable bool(const Scene&, const State&, const Workspace&).
template <class F>
class ObserverFn final : public StepObserver {
 public:
  explicit ObserverFn(F f) : f_(std::move(f)) {}
  bool after_step(const Scene& scene, const State& state, const Workspace& ws) override { return f_(scene, state, ws); }

 private:
  F f_;
};

// Why drive() returned.
enum class DriveEnd : std::uint8_t {
  reached,   // the state is at the last step asked for
  failed,    // a step failed (DriveResult::status; the state as core::step leaves it: at t_n but for thermal_bound)
  observer,  // an observer ended the run (DriveResult::stopped_by)
  signal,    // *stop was raised (DriveResult::signal)
};

struct DriveResult {
  DriveEnd end = DriveEnd::reached;
  StepStatus status = StepStatus::ok;        // the failed step's status (end == failed)
  std::int64_t steps = 0;                    // steps that succeeded
  const StepObserver* stopped_by = nullptr;  // end == observer
  int signal = 0;                            // end == signal: the value *stop held
};

// Steps `state` until it reaches step `last_step`, a step fails, an observer returns false, or *stop is non-zero
// (polled after each step, once its observers have seen it).
DriveResult drive(const Scene& scene, State& state, Workspace& ws, std::int64_t last_step,
                  std::span<StepObserver* const> observers, const std::atomic<int>* stop = nullptr);

}  // namespace tribo::core
