#pragma once
// The shared fixtures (DEBIAS_DATA_DIR, ../shared/data by default, read only) are not part of the
// repository: a test that needs one is skipped, naming the path it looked for, when it is absent,
// instead of failing inside a reader with a message about the reader.
#include <gtest/gtest.h>

#include <filesystem>

/// Skips the current test unless DEBIAS_DATA_DIR/<relative> exists.
#define DEBIAS_REQUIRE_SHARED_DATA(relative)                                                             \
  do {                                                                                                   \
    const std::filesystem::path shared_data_path_ = std::filesystem::path(DEBIAS_DATA_DIR) / (relative); \
    if (!std::filesystem::exists(shared_data_path_))                                                     \
      GTEST_SKIP() << "shared test data " << shared_data_path_.string()                                  \
                   << " is absent (configure with -DDEBIAS_SHARED_DATA=<folder>)";                       \
  } while (false)
