#pragma once
// An HDF5 file whose close failed (a full disk) is left half torn down by HDF5 1.10, and the
// library's own clean-up at process exit crashes on it. Such a file is abandoned, never closed
// again, and flagged here; the `debias` command then leaves with std::_Exit after its message.
#include <atomic>

namespace debias::io {

inline std::atomic<bool>& hdf5_file_abandoned() {
  static std::atomic<bool> abandoned{false};
  return abandoned;
}

}  // namespace debias::io
