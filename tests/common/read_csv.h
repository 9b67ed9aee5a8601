#pragma once
/// @file
/// The columns of a CSV file with a header line, by name (tests that read what `demfem run`
/// wrote).

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace demfem_test
{
  inline std::map<std::string, std::vector<double>> read_csv(const std::filesystem::path &file)
  {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    std::stringstream header(line);
    for (std::string n; std::getline(header, n, ',');)
      names.push_back(n);
    std::map<std::string, std::vector<double>> columns;
    while (std::getline(in, line))
      {
        std::stringstream row(line);
        std::string v;
        for (std::size_t k = 0; std::getline(row, v, ','); ++k)
          columns[names.at(k)].push_back(std::stod(v));
      }
    return columns;
  }
} // namespace demfem_test
