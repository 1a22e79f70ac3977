#pragma once
// Atomic output: write to a temporary file beside the target, then rename into place,
// so an interrupted run never leaves a half-written result under the final name.
#include <filesystem>
#include <functional>
#include <string_view>

namespace gw {

/// Temporary path in the same directory as `target` (same filesystem, so rename is atomic).
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

/// Calls write(tmp) and renames tmp onto target. If write throws, tmp is removed and the
/// exception propagates; target is untouched. Throws gw::Error if the rename fails.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// Atomically writes `bytes` (text or binary) to target, flushed to the device before the rename.
/// A failure (a full disk, say) throws gw::Error naming target and the system's reason
/// ("No space left on device"); target is then untouched and no temporary is left.
void write_text_atomically(const std::filesystem::path& target, std::string_view bytes);

/// Creates `dir` (and parents) and checks it is writable; throws gw::Error naming it otherwise.
void ensure_writable_directory(const std::filesystem::path& dir);

}  // namespace gw
