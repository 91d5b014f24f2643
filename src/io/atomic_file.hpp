#pragma once
// Files that are either complete or absent: written to a temporary name in the
// same folder and renamed into place only when fully written and flushed.
#include <functional>
#include <ostream>
#include <string>

namespace demix {

// Calls write(stream); on success renames into `path`. Throws RunError (with
// the path and the system's reason) when the file cannot be written.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace demix
