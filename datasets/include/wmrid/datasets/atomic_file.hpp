// Outputs are written whole or not at all (DESIGN.md §7): a temporary file in the destination's
// folder, fsync, rename over the destination, fsync of the folder.
#pragma once

#include <string>

namespace wmrid {

// Throws InputError(path, ...) if the folder is missing or unwritable, or any step fails; the
// temporary file is removed then and the destination is left as it was.
void WriteFileAtomic(const std::string& path, const std::string& content);

// The whole file as bytes. Throws InputError(path, ...) if it cannot be read.
std::string ReadFileBytes(const std::string& path);

}  // namespace wmrid
