// core::drive, the one loop every stage steps through: it takes exactly the steps asked for, shows each to
// every observer in order, and ends where an observer, a failed step or a stop signal says, with the state
// where that left it.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <vector>

#include "core/driver.hpp"
#include "support/scene_builder.hpp"

using namespace tribo;

namespace {

// One disk falling freely under gravity from rest: no contact, so each Moreau-Jean step is exact for the
// constant acceleration (theta = 1/2: y_n = y_0 - g t_n^2 / 2, v_n = -g t_n).
struct Fall {
  core::Scene scene;
  core::State state;
  core::Workspace ws;
  static constexpr double g = 9.81, h = 1e-4, y0 = 1.0;
  Fall() {
    test::SceneSpec spec;
    spec.particles = {{0.0, y0, 1e-3}};
    spec.gy = -g;
    spec.h = h;
    test::build(spec, scene, state);
  }
};

// Records the steps it sees; ends the drive at step `stop_at`, or raises `signal` there.
struct Recorder final : core::StepObserver {
  std::vector<std::int64_t> steps;
  std::vector<int>* order = nullptr;
  int id = 0;
  std::int64_t stop_at = -1, signal_at = -1;
  std::atomic<int>* signal = nullptr;
  bool after_step(const core::Scene&, const core::State& s, const core::Workspace&) override {
    steps.push_back(s.step);
    if (order != nullptr) order->push_back(id);
    if (s.step == signal_at) signal->store(15);
    return s.step != stop_at;
  }
};

}  // namespace

TEST_CASE("drive: the steps asked for, each shown to every observer in order, the exact free fall",
          "[driver]") {
  Fall f;
  std::vector<int> order;
  Recorder a, b;
  a.order = b.order = &order;
  a.id = 1;
  b.id = 2;
  core::StepObserver* const observers[] = {&a, &b};
  const core::DriveResult r = core::drive(f.scene, f.state, f.ws, 50, observers);
  CHECK(r.end == core::DriveEnd::reached);
  CHECK(r.steps == 50);
  CHECK(f.state.step == 50);
  REQUIRE(a.steps.size() == 50);
  CHECK(a.steps.front() == 1);
  CHECK(a.steps.back() == 50);
  CHECK(b.steps == a.steps);
  for (std::size_t k = 0; k < order.size(); ++k) CHECK(order[k] == (k % 2 == 0 ? 1 : 2));
  const double t = 50 * Fall::h;
  CHECK(f.state.t == Approx(t).epsilon(1e-14));
  CHECK(f.state.v[0].vy == Approx(-Fall::g * t).epsilon(1e-12));
  CHECK(f.state.y[0] == Approx(Fall::y0 - 0.5 * Fall::g * t * t).epsilon(1e-12));
  // Asked again up to a step already passed: nothing to do.
  const core::DriveResult again = core::drive(f.scene, f.state, f.ws, 20, observers);
  CHECK(again.steps == 0);
  CHECK(f.state.step == 50);
}

TEST_CASE("drive: an observer, a stop signal or a failed step ends it there", "[driver]") {
  SECTION("an observer ends it after the step it returned false at; the later observers do not see that step") {
    Fall f;
    Recorder first, second;
    first.stop_at = 7;
    core::StepObserver* const observers[] = {&first, &second};
    const core::DriveResult r = core::drive(f.scene, f.state, f.ws, 100, observers);
    CHECK(r.end == core::DriveEnd::observer);
    CHECK(r.stopped_by == &first);
    CHECK(f.state.step == 7);
    CHECK(first.steps.size() == 7);
    CHECK(second.steps.size() == 6);
  }
  SECTION("a signal raised during a step ends it once every observer has seen that step") {
    Fall f;
    std::atomic<int> stop{0};
    Recorder first, second;
    first.signal = &stop;
    first.signal_at = 12;
    core::StepObserver* const observers[] = {&first, &second};
    const core::DriveResult r = core::drive(f.scene, f.state, f.ws, 100, observers, &stop);
    CHECK(r.end == core::DriveEnd::signal);
    CHECK(r.signal == 15);
    CHECK(f.state.step == 12);
    CHECK(second.steps.size() == 12);
  }
  SECTION("a step that fails (the disk moves more than half its radius) leaves the state at t_n, unseen") {
    Fall f;
    f.state.v[0].vy = -1e3;  // 0.1 m in a step of 1e-4 s: a runaway for a 1 mm disk
    const core::State before = f.state;
    Recorder seen;
    core::StepObserver* const observers[] = {&seen};
    const core::DriveResult r = core::drive(f.scene, f.state, f.ws, 100, observers);
    CHECK(r.end == core::DriveEnd::failed);
    CHECK(r.status == core::StepStatus::runaway);
    CHECK(r.steps == 0);
    CHECK(seen.steps.empty());
    CHECK(f.state == before);
  }
}
