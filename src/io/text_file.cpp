#include "debias/io/text_file.hpp"

#include <fstream>
#include <stdexcept>
#include <string>

namespace debias::io {

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("failed writing " + tmp.string() + " (disk full?)");
    }
  }
  fs::rename(tmp, path);  // a new inode: hard links to the old file keep the old content
}

}  // namespace debias::io
