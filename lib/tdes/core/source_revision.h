// The git revision the library was configured from (`git describe --always --dirty`), recorded in
// checkpoints and summaries. It lives in one generated file so a commit recompiles only that file.
#pragma once

namespace tdes {

const char* SourceRevision();

}  // namespace tdes

#define TDES_SOURCE_REVISION (::tdes::SourceRevision())
