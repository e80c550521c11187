// A stop asked from outside the computation (a signal: tribosim's handlers set it), polled by the long
// loops that run before the time loop (the random packing's relaxation) so that they end promptly.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>

namespace tribo::core {

// The signal number that asked to stop, 0 when none. Lock-free, so a signal handler may store into it.
inline std::atomic<int> stop_request{0};
static_assert(std::atomic<int>::is_always_lock_free);

// Thrown by a loop that saw stop_request set.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal, const std::string& where)
      : std::runtime_error("interrupted by signal " + std::to_string(signal) + " " + where), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Throws Interrupted when a stop was asked.
inline void throw_if_stop_requested(const char* where) {
  if (const int sig = stop_request.load(std::memory_order_relaxed); sig != 0) throw Interrupted(sig, where);
}

}  // namespace tribo::core
