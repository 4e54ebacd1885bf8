// The instruction-set extensions the library was compiled for, e.g. "x86_64 sse4.2 avx avx2 fma
// avx512f". Floating-point results depend on them (vector widths, fused multiply-adds), so a run
// resumes bit-identically only under the same set: checkpoints record it and resuming checks it.
#pragma once

#include <string>

namespace tdes {

std::string BuildIsa();

}  // namespace tdes
