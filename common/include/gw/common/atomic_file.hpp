#pragma once
// Atomic output: write to a temporary file beside the target, then rename into place,
// so an interrupted run never leaves a half-written result under the final name.
#include <filesystem>
#include <functional>
#include <string_view>
#include <utility>
#include <vector>

namespace gw {

/// Temporary path in the same directory as `target` (same filesystem, so rename is atomic).
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

/// Calls write(tmp) and renames tmp onto target. If write throws, tmp is removed and the
/// exception propagates; target is untouched. Throws gw::Error if the rename fails.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// Moves a finished temporary onto target (or, inside an OutputTransaction for target's
/// directory, leaves it for the commit). Throws gw::Error if the rename fails.
void move_into_place(const std::filesystem::path& tmp, const std::filesystem::path& target);

/// Makes the files of one result (field files and their sidecars, reports, plots) appear
/// together or not at all. While one is open on this thread, every atomic write whose target
/// lies directly in `dir` leaves its finished temporary in place; commit() renames them all into
/// place in the order written (renames need no space, so a full disk fails before any of them);
/// destroyed without commit (an error, an interrupt), it removes them, and the previous result
/// stays whole. Files in subdirectories (plot-data/) are written at once: they are inputs of the
/// plotting that follows.
class OutputTransaction {
 public:
  explicit OutputTransaction(std::filesystem::path dir);
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  void commit();

 private:
  friend void move_into_place(const std::filesystem::path&, const std::filesystem::path&);
  std::filesystem::path dir_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // (tmp, target)
  OutputTransaction* outer_;
};

/// Atomically writes `bytes` (text or binary) to target, flushed to the device before the rename.
/// A failure (a full disk, say) throws gw::Error naming target and the system's reason
/// ("No space left on device"); target is then untouched and no temporary is left.
void write_text_atomically(const std::filesystem::path& target, std::string_view bytes);

/// Creates `dir` (and parents) and checks it is writable; throws gw::Error naming it otherwise.
void ensure_writable_directory(const std::filesystem::path& dir);

}  // namespace gw
