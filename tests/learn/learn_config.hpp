// Test helper: learning tests run a smaller configuration under AddressSanitizer, which is ~10x slower.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define VICTOR_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VICTOR_TEST_ASAN 1
#endif
#endif

namespace victor::test {
#ifdef VICTOR_TEST_ASAN
inline constexpr bool sanitized = true;
#else
inline constexpr bool sanitized = false;
#endif
inline constexpr long scaled_steps(long release_steps) { return sanitized ? release_steps / 3 : release_steps; }
}  // namespace victor::test
