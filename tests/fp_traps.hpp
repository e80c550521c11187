// Floating-point traps for tests: invalid, divide-by-zero and overflow raise SIGFPE.
#pragma once

#include <cfenv>

namespace tribo::test {

inline void enable_fp_traps() { feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW); }

// Turns the traps off for a scope (for third-party code that probes floating-point limits).
class FpTrapsOff {
 public:
  FpTrapsOff() : saved_(fegetexcept()) { fedisableexcept(FE_ALL_EXCEPT); }
  ~FpTrapsOff() {
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(saved_);
  }
  FpTrapsOff(const FpTrapsOff&) = delete;
  FpTrapsOff& operator=(const FpTrapsOff&) = delete;

 private:
  int saved_;
};

}  // namespace tribo::test
