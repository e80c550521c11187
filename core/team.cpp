// The thread team: parked workers, one wake-up per job, a spinning barrier with back-off.
#include "core/team.hpp"

#include <stdexcept>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace tribo::core {
namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Spins on `pred` for a while, then yields the core between tries.
template <class Pred>
inline void spin_until(Pred pred) {
  for (int k = 0; !pred(); ++k) {
    if (k < 1024) {
      cpu_relax();
    } else {
      std::this_thread::yield();
    }
  }
}

}  // namespace

Team::Team(int size) : size_(size) {
  if (size < 1) throw std::invalid_argument("Team: size must be at least 1");
  waiting_.store(size_);
  threads_.reserve(static_cast<std::size_t>(size_ - 1));
  for (int r = 1; r < size_; ++r) threads_.emplace_back([this, r] { worker(r); });
}

Team::~Team() {
  quit_.store(true);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : threads_) t.join();
}

int Team::hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

void Team::start_job() {
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
}

void Team::worker(int rank) {
  std::uint32_t seen = 0;
  for (;;) {
    // Spin a moment (a damage pass re-solves at once), then sleep on the futex: a spinning core slows the
    // caller's serial phases between solves (measured: the narrow phase 30 % slower).
    for (int k = 0; k < 256 && generation_.load(std::memory_order_acquire) == seen; ++k) cpu_relax();
    generation_.wait(seen, std::memory_order_acquire);
    seen = generation_.load(std::memory_order_acquire);
    if (quit_.load()) return;
    job_(job_arg_, rank);
    barrier();
  }
}

void Team::barrier() {
  const std::uint32_t phase = phase_.load(std::memory_order_relaxed);
  if (waiting_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    waiting_.store(size_, std::memory_order_relaxed);
    phase_.store(phase + 1, std::memory_order_release);
    return;
  }
  spin_until([&] { return phase_.load(std::memory_order_acquire) != phase; });
}

}  // namespace tribo::core
