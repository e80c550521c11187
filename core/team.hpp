// A fixed team of threads that run one function together (SPMD), with a barrier between its phases: what the
// parallel Gauss-Seidel sweep needs (core/nlgs.hpp), and nothing more.
//
// Design note. The caller is member 0; the other members are threads started once and parked on an atomic
// (futex) between jobs, so a job costs one wake-up, not a thread start. Inside a job the members meet at a
// spinning barrier (a few hundred ns on this machine), which backs off to yielding when a member is late, so
// an oversubscribed machine degrades instead of burning its cores. A team of one runs the job inline.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <vector>

namespace tribo::core {

class Team {
 public:
  explicit Team(int size);  // size >= 1; size - 1 threads are started
  ~Team();
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  int size() const { return size_; }

  // Runs fn(rank) on every member (the caller as rank 0) and returns when all have finished. Not reentrant.
  template <class F>
  void run(F&& fn) {
    if (size_ == 1) {
      fn(0);
      return;
    }
    job_ = &invoke<std::remove_reference_t<F>>;
    job_arg_ = static_cast<void*>(&fn);
    start_job();
    fn(0);
    barrier();  // everyone done before the job's state goes out of scope
  }

  // Every member of a running job calls it; returns once all have arrived.
  void barrier();

  // The machine's hardware threads (at least 1).
  static int hardware_threads();

 private:
  template <class F>
  static void invoke(void* f, int rank) {
    (*static_cast<F*>(f))(rank);
  }
  void start_job();
  void worker(int rank);

  int size_;
  std::vector<std::thread> threads_;
  void (*job_)(void*, int) = nullptr;
  void* job_arg_ = nullptr;
  std::atomic<std::uint32_t> generation_{0};  // bumped to start a job (workers wait on it)
  std::atomic<bool> quit_{false};
  // barrier: arrivals counted down, the phase flipped by the last to arrive
  alignas(64) std::atomic<int> waiting_{0};
  alignas(64) std::atomic<std::uint32_t> phase_{0};
};

}  // namespace tribo::core
