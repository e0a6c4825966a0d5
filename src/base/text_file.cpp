#include "debias/base/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "debias/base/error.hpp"

namespace debias::base {

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.has_parent_path() && !fs::create_directories(path.parent_path(), ec) && ec) {
    throw InputError("cannot create the folder of " + path.string() + ": " + ec.message());
  }
  const fs::path tmp = path.string() + ".tmp";
  {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError("cannot write " + tmp.string() + ": " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) {
      const int err = errno;
      fs::remove(tmp, ec);
      throw InputError("cannot write " + tmp.string() + ": " + std::strerror(err) + "; " + path.string() +
                       " is unchanged");
    }
  }
  fs::rename(tmp, path, ec);  // a new inode: hard links to the old file keep the old content
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError("cannot replace " + path.string() + ": " + ec.message() + "; it is unchanged");
  }
}

}  // namespace debias::base
