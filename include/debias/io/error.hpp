#pragma once
// InputError lives in base; this name stays so that io's callers keep compiling.
#include "debias/base/error.hpp"
