#pragma once
/// @file spin.hpp
/// The one primitive of the bounded polling waits (ClientOptions::busy_wait,
/// PoolConfig::fast_spin): a hint to the core that this thread is spinning.

namespace tlqr::runtime {

/// Less power and a free pipeline for the sibling hyperthread while polling.
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

}  // namespace tlqr::runtime
