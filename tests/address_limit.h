// Whether this test build can set an address-space limit (RLIMIT_AS): AddressSanitizer reserves
// terabytes of address space at start, so under it no such limit can be set, and the cases that
// need one run in the default build only.
#pragma once

namespace tdes {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

}  // namespace tdes
