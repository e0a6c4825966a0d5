#pragma once
// Result files (reports, plots, summaries) are written next to their target and renamed into
// place, so a reader, a hard-linked copy of the results or a killed run never sees half a file.
#include <filesystem>
#include <string_view>

namespace debias::base {

/// Writes `content` to `path` (parent folders created) via "<path>.tmp" and an atomic rename.
/// Throws InputError naming the file and the reason (a full disk, a read-only folder) when it
/// cannot be written; the old file is then unchanged.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace debias::base
