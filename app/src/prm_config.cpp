#include <app/input_error.h>
#include <app/prm_text.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace app
{
  namespace
  {
    std::string join(const std::set<std::string> &names)
    {
      std::string s;
      for (const std::string &n : names)
        s += (s.empty() ? "" : ", ") + n;
      return s;
    }
  } // namespace

  PrmConfig::PrmConfig(const std::filesystem::path &file, const std::set<std::string> &sections,
                       const std::set<std::string> &entries)
    : file_(file.string())
  {
    if (file.extension() != ".prm")
      throw InputError(file_, 0, "", "", "a configuration is a .prm file", ".prm");
    std::ifstream in(file);
    if (!in)
      throw InputError(file_, 0, "", "", "no such file, or it cannot be read");
    std::ostringstream text;
    text << in.rdbuf();
    text_ = scan_prm_text(text.str(), file_);
    for (const auto &[path, line] : text_.sections)
      if (!sections.count(path))
        throw InputError(file_, line, path, "", "unknown section", join(sections));
    for (const auto &[path, e] : text_.entries)
      if (!entries.count(path))
        {
          std::set<std::string> siblings;
          const std::string parent = path.substr(0, path.rfind('/') + 1);
          for (const std::string &k : entries)
            if (k.rfind(parent, 0) == 0 && k.find('/', parent.size()) == std::string::npos)
              siblings.insert(k.substr(parent.size()));
          throw InputError(file_, e.line, path, e.value, "unknown entry", join(siblings));
        }
  }

  std::size_t PrmConfig::line(const std::string &path) const
  {
    if (const auto it = text_.entries.find(path); it != text_.entries.end())
      return it->second.line;
    const auto s = text_.sections.find(path.substr(0, path.rfind('/')));
    return s == text_.sections.end() ? 0 : s->second;
  }

  std::string PrmConfig::text(const std::string &path, const std::string &fallback) const
  {
    const auto it = text_.entries.find(path);
    return it == text_.entries.end() ? fallback : it->second.value;
  }

  double PrmConfig::number(const std::string &path, const double fallback, const double lo,
                           const double hi, const std::string &range) const
  {
    const auto it = text_.entries.find(path);
    if (it == text_.entries.end())
      return fallback;
    const std::string &v = it->second.value;
    char *end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(x))
      throw InputError(file_, it->second.line, path, v, "not a finite number", range);
    if (!(x >= lo && x <= hi))
      throw InputError(file_, it->second.line, path, v, "out of range", range);
    return x;
  }

  double PrmConfig::integer(const std::string &path, const double fallback, const double lo,
                            const double hi, const std::string &range) const
  {
    const double x = number(path, fallback, lo, hi, range);
    if (x != std::floor(x))
      throw InputError(file_, line(path), path, text(path), "not a whole number", range);
    return x;
  }

  std::vector<double> PrmConfig::numbers(const std::string &path, const std::string &range) const
  {
    const std::string v = text(path);
    std::vector<double> out;
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ','))
      {
        char *end = nullptr;
        const double x = std::strtod(item.c_str(), &end);
        while (end && *end == ' ')
          ++end;
        if (item.find_first_not_of(' ') == std::string::npos || *end != '\0' || !std::isfinite(x))
          throw InputError(file_, line(path), path, v, "not a list of finite numbers", range);
        out.push_back(x);
      }
    if (out.empty())
      throw InputError(file_, line(path), path, v, "not set", range);
    return out;
  }
} // namespace app
