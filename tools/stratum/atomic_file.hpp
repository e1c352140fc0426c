#pragma once
// Atomic file replacement (issue 7 "Checkpoints ... written atomically", test 3 "a run killed
// during output leaves the previous outputs valid"): the new content goes to a temporary file in
// the same directory (so rename(2) stays on one filesystem and is atomic), is fsync'ed, and only
// then renamed over the target; the directory is fsync'ed so the rename itself survives a power
// cut. A reader therefore sees either the complete old file or the complete new one, never a
// truncated one.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace stratum::driver {

/// Replaces `target` by `contents` atomically. Throws std::runtime_error naming the path and the
/// system error; on failure the previous file (if any) is untouched and no temporary is left.
void write_file_atomically(const std::filesystem::path& target, std::string_view contents);

/// Replaces `target` by whatever `write_to` writes to the temporary path it is given (for library
/// writers such as VTK and HDF5 that open files by name). If `write_to` throws, or leaves no file,
/// the temporary is removed, the previous target is untouched and the exception propagates.
void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(const std::filesystem::path& temp)>& write_to);

/// The temporary name used for `target`: ".<name>.tmp<pid>.<n>" beside it (hidden, and not ending
/// in the target's extension so globbing for *.vtp never picks a half-written file).
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

} // namespace stratum::driver
