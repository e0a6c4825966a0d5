#pragma once
// write_file_atomically lives in base; this name stays so that io's callers keep compiling.
#include "debias/base/text_file.hpp"

namespace debias::io {
using base::write_file_atomically;
}  // namespace debias::io
