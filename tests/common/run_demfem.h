// Running the `demfem` command of this build from a test: where it is, reading what it wrote,
// and one call that runs it and returns its exit status and standard error.
#pragma once

#include "common/unique_dir.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h> // WIFEXITED (POSIX)

namespace demfem_test
{
  /// The `demfem` of this build: the test executables live in <build>/tests, the command in
  /// <build>/app.
  inline std::filesystem::path demfem_executable()
  {
    return std::filesystem::canonical("/proc/self/exe").parent_path().parent_path() / "app" /
           "demfem";
  }

  /// The whole content of a file ("" when it cannot be read).
  inline std::string slurp(const std::filesystem::path &file)
  {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// The exit status of a std::system call, or −1 when the command did not exit normally.
  inline int exit_status(const int system_status)
  {
    return WIFEXITED(system_status) ? WEXITSTATUS(system_status) : -1;
  }

  /// Runs `demfem <args>` (args as the shell reads them); returns its exit status and puts its
  /// standard error in `err`.
  inline int demfem(const std::string &args, std::string &err)
  {
    const UniqueDir dir("command");
    const int status =
      std::system((demfem_executable().string() + " " + args + " 2>" + (dir / "err").string()).c_str());
    err = slurp(dir / "err");
    return exit_status(status);
  }
} // namespace demfem_test
