#include "valvetrain_hil/output/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace valvetrain_hil::output {

AtomicFile::AtomicFile(std::string final_path)
    : final_path_(std::move(final_path)), temporary_path_(final_path_ + ".partial") {}

AtomicFile::~AtomicFile() {
  if (!committed_) std::remove(temporary_path_.c_str());
}

void AtomicFile::commit() {
  if (std::rename(temporary_path_.c_str(), final_path_.c_str()) != 0)
    throw std::runtime_error("cannot rename " + temporary_path_ + " to " + final_path_ + ": " +
                             std::strerror(errno));
  committed_ = true;
}

}  // namespace valvetrain_hil::output
