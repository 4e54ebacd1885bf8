#include "tdes/core/build_isa.h"

namespace tdes {

std::string BuildIsa() {
  std::string isa;
  const auto add = [&isa](const char* name) {
    if (!isa.empty()) isa += ' ';
    isa += name;
  };
#if defined(__x86_64__)
  add("x86_64");
#elif defined(__aarch64__)
  add("aarch64");
#else
  add("other");
#endif
  // the extensions that change what Eigen and GCC emit for double arithmetic
#ifdef __SSE4_2__
  add("sse4.2");
#endif
#ifdef __AVX__
  add("avx");
#endif
#ifdef __AVX2__
  add("avx2");
#endif
#ifdef __FMA__
  add("fma");
#endif
#ifdef __AVX512F__
  add("avx512f");
#endif
#ifdef __AVX512DQ__
  add("avx512dq");
#endif
#ifdef __ARM_FEATURE_FMA
  add("fma");
#endif
#ifdef __ARM_FEATURE_SVE
  add("sve");
#endif
  return isa;
}

}  // namespace tdes
