// A file that is written under "<path>.partial" and renamed to <path> on commit(); if it is
// never committed, the partial file is removed. The final name never holds half a file.
#pragma once

#include <string>

namespace valvetrain_hil::output {

class AtomicFile {
 public:
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& temporary_path() const { return temporary_path_; }
  const std::string& final_path() const { return final_path_; }
  /// Renames the temporary file to the final path (replacing it); throws std::runtime_error.
  void commit();

 private:
  std::string final_path_;
  std::string temporary_path_;
  bool committed_ = false;
};

}  // namespace valvetrain_hil::output
