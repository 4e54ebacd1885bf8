// libFuzzer target (TDES_FUZZ=ON, scripts/fuzz.sh): tdes::fuzz::ResultsCsvInput of fuzz_inputs.h.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  tdes::fuzz::ResultsCsvInput(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
