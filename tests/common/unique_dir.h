// A directory of its own for one test's files. Tests run in parallel (`ctest -j4`, each discovered
// test in its own process), so no test may write a fixed name in the temporary folder: two
// processes would overwrite (or delete) each other's files.
#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <stdlib.h> // mkdtemp (POSIX)

namespace demfem_test
{
  /// A fresh, empty directory `<temporary folder>/demfem_<suite>_<test>_XXXXXX` made by mkdtemp
  /// (unique across processes and repetitions), removed with its contents on destruction unless
  /// the environment variable DEMFEM_KEEP_TEST_FILES is set (to look at a failed test's files).
  class UniqueDir
  {
  public:
    /// @param tag optional extra word in the name, for a test that needs several directories.
    explicit UniqueDir(std::string_view tag = {})
    {
      std::string name = "demfem_";
      if (const auto *info = testing::UnitTest::GetInstance()->current_test_info())
        name += std::string(info->test_suite_name()) + "_" + info->name();
      if (!tag.empty())
        {
          name += '_'; // appended in two steps: "_" + string trips GCC 12's -Wrestrict (a false
          name += tag; // positive, GCC bug 105329)
        }
      for (char &c : name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
          c = '_';
      if (name.size() > 120) // keep well inside NAME_MAX with the suffix
        name.resize(120);
      std::string pattern = (std::filesystem::temp_directory_path() / (name + "_XXXXXX")).string();
      std::vector<char> buffer(pattern.begin(), pattern.end());
      buffer.push_back('\0');
      if (::mkdtemp(buffer.data()) == nullptr)
        throw std::system_error(errno, std::generic_category(), "mkdtemp " + pattern);
      path_ = buffer.data();
    }
    ~UniqueDir()
    {
      if (std::getenv("DEMFEM_KEEP_TEST_FILES") == nullptr)
        {
          std::error_code ignored;
          std::filesystem::remove_all(path_, ignored);
        }
    }
    UniqueDir(const UniqueDir &) = delete;
    UniqueDir &operator=(const UniqueDir &) = delete;

    /// The directory.
    const std::filesystem::path &path() const { return path_; }
    /// A path inside the directory.
    std::filesystem::path operator/(const std::filesystem::path &name) const { return path_ / name; }
    /// The directory as a path (for APIs that take one).
    operator const std::filesystem::path &() const { return path_; }

  private:
    std::filesystem::path path_;
  };
} // namespace demfem_test
