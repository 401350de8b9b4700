#pragma once
// A scratch folder for one test.

#include <filesystem>
#include <string>

namespace rstar::test {

/// A fresh folder under TMPDIR (else /tmp), named after the running test, removed with everything
/// in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// Writes `bytes` to the file `name` in the folder (replacing it); its path. Throws when the
  /// file cannot be written.
  std::filesystem::path write(const std::string& name, const std::string& bytes) const;

 private:
  std::filesystem::path path_;
};

}  // namespace rstar::test
