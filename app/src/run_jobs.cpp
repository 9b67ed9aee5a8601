#include "run_jobs.h"

#include <app/input_error.h>
#include <app/output.h>
#include <app/prm_text.h>
#include <app/scene_file.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char **environ;

namespace app::runs
{
  namespace
  {
    namespace fs = std::filesystem;

    /// FNV-1a, 64 bits: the cache key of a run's scene text.
    std::uint64_t fnv1a(const std::string &s)
    {
      std::uint64_t h = 1469598103934665603ull;
      for (const unsigned char ch : s)
        {
          h ^= ch;
          h *= 1099511628211ull;
        }
      return h;
    }

    /// Starts `exe run scene --quiet [--threads n] [--restart checkpoint]` with stdout and
    /// stderr in run.log; `threads` > 0 replaces an automatic thread count.
    pid_t start(const fs::path &exe, const Job &job, const unsigned int threads)
    {
      std::vector<std::string> args = {exe.string(), "run", (job.directory / "scene.prm").string(),
                                       "--quiet"};
      if (job.automatic_threads && threads > 0)
        {
          args.push_back("--threads");
          args.push_back(std::to_string(threads));
        }
      if (fs::exists(job.directory / "checkpoint.bin"))
        {
          args.push_back("--restart");
          args.push_back((job.directory / "checkpoint.bin").string());
        }
      std::vector<char *> argv;
      for (std::string &a : args)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      const std::string log = (job.directory / "run.log").string();
      posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, 1, 2);
      pid_t pid = -1;
      const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (rc != 0)
        throw std::runtime_error("cannot start " + exe.string() + ": " + std::strerror(rc));
      return pid;
    }
  } // namespace

  void absolutize_files(Scene &scene, const fs::path &scene_file)
  {
    const fs::path dir = fs::absolute(scene_file).parent_path();
    auto absolute = [&](std::string &f) {
      if (!f.empty() && fs::path(f).is_relative())
        f = (dir / f).lexically_normal().string();
    };
    for (MeshWallSpec &m : scene.meshes)
      absolute(m.stl_file);
    for (InsertionSpec &i : scene.insertions)
      absolute(i.csv_file);
    for (StructureSpec &s : scene.structures)
      absolute(s.mesh_file);
  }

  Job make_job(Scene scene, const fs::path &runs_dir, const std::string &prefix, std::string label)
  {
    scene.output.directory = "";
    if (!(scene.output.vtu_interval > 0.0))
      scene.output.vtu_interval = scene.time.end_time; // the measurement reads the last snapshot
    std::ostringstream text;
    write_scene_file(scene, text);
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(text.str())));
    Job job;
    job.label = std::move(label);
    job.directory = fs::absolute(runs_dir / (prefix + "-" + hash));
    scene.output.directory = job.directory.string();
    std::ostringstream final_text;
    write_scene_file(scene, final_text);
    read_scene_text(final_text.str(), (job.directory / "scene.prm").string()); // refused here
    job.scene_text = final_text.str();
    job.automatic_threads = scene.time.n_threads == 0;
    if (std::ifstream finished(job.directory / "finished"); finished)
      {
        job.cached = true;
        finished >> job.cpu_seconds;
      }
    return job;
  }

  int run_jobs(std::vector<Job> &list, const fs::path &exe, const unsigned int jobs,
               const std::string &tool, std::ostream &log)
  {
    std::size_t to_do = 0;
    for (const Job &j : list)
      to_do += !j.cached;
    // runs side by side share the cores: each of `jobs` runs with an automatic thread count
    // gets cores / jobs threads (one run alone keeps the automatic count)
    const unsigned int cores = std::max(1u, std::thread::hardware_concurrency());
    const unsigned int side_by_side =
        static_cast<unsigned int>(std::min<std::size_t>(std::max(1u, jobs), to_do));
    const unsigned int threads = side_by_side > 1 ? std::max(1u, cores / side_by_side) : 0;
    std::map<pid_t, std::size_t> active;
    std::size_t next = 0, finished = 0;
    int result = 0;
    while (next < list.size() || !active.empty())
      {
        while (result == 0 && next < list.size() && active.size() < jobs)
          {
            Job &j = list[next];
            if (!j.cached)
              {
                fs::create_directories(j.directory);
                write_file_atomically(j.directory / "scene.prm", j.scene_text);
                active[start(exe, j, threads)] = next;
              }
            ++next;
          }
        if (active.empty())
          {
            if (result != 0)
              break;
            continue;
          }
        int status = 0;
        rusage usage{};
        const pid_t pid = ::wait4(-1, &status, 0, &usage);
        if (pid < 0)
          break;
        const auto it = active.find(pid);
        if (it == active.end())
          continue;
        Job &j = list[it->second];
        active.erase(it);
        ++finished;
        j.cpu_seconds = double(usage.ru_utime.tv_sec) + 1e-6 * double(usage.ru_utime.tv_usec) +
                        double(usage.ru_stime.tv_sec) + 1e-6 * double(usage.ru_stime.tv_usec);
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
          {
            char text[64];
            std::snprintf(text, sizeof text, "%.17g\n", j.cpu_seconds);
            write_file_atomically(j.directory / "finished", text);
            log << "  [" << finished << "/" << to_do << "] " << j.label << ": finished\n";
          }
        else
          {
            const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            j.failed = true;
            j.failure = "exit status " + std::to_string(code) + ", see " +
                        (j.directory / "run.log").string();
            log << "  [" << finished << "/" << to_do << "] " << j.label << ": FAILED ("
                << j.failure << ")\n";
            if (code == 130 && result == 0)
              {
                log << "demfem " << tool << ": interrupted; run it again to continue (finished "
                    << "runs are kept, interrupted ones restart from their checkpoint)\n";
                result = 130; // no new runs; wait for the ones running
              }
          }
      }
    return result;
  }
  std::map<std::string, std::vector<double>> read_columns(const fs::path &file)
  {
    std::ifstream in(file);
    if (!in)
      throw std::runtime_error(file.string() + ": cannot be read (did the run finish?)");
    std::string line;
    if (!std::getline(in, line))
      throw std::runtime_error(file.string() + ": empty");
    std::vector<std::string> names;
    {
      std::istringstream h(line);
      for (std::string n; std::getline(h, n, ',');)
        names.push_back(n);
    }
    std::map<std::string, std::vector<double>> columns;
    std::size_t row = 1;
    while (std::getline(in, line))
      {
        ++row;
        if (line.empty())
          continue;
        std::istringstream r(line);
        std::size_t k = 0;
        for (std::string v; std::getline(r, v, ','); ++k)
          {
            char *end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            if (k >= names.size() || end == v.c_str() || *end != '\0')
              throw std::runtime_error(file.string() + ":" + std::to_string(row) +
                                       ": not a row of " + std::to_string(names.size()) +
                                       " numbers");
            columns[names[k]].push_back(x);
          }
        if (k != names.size())
          throw std::runtime_error(file.string() + ":" + std::to_string(row) + ": " +
                                   std::to_string(k) + " values, the header has " +
                                   std::to_string(names.size()));
      }
    for (const std::string &n : names)
      if (columns[n].empty())
        throw std::runtime_error(file.string() + ": no rows");
    return columns;
  }

  const std::vector<double> &column(const std::map<std::string, std::vector<double>> &c,
                                    const std::string &name, const fs::path &file)
  {
    const auto it = c.find(name);
    if (it == c.end())
      throw std::runtime_error(file.string() + ": no column " + name);
    return it->second;
  }
  std::string format(const double x, const char *f)
  {
    char b[48];
    std::snprintf(b, sizeof b, f, x);
    return b;
  }

  void write_failures_and_warnings(std::ostream &md, const std::vector<std::string> &failures,
                                   const std::vector<std::string> &labels,
                                   const std::vector<std::vector<std::string>> &warnings)
  {
    bool any_warning = !failures.empty();
    for (const std::vector<std::string> &w : warnings)
      any_warning = any_warning || !w.empty();
    if (!any_warning)
      return;
    md << "\n## Failures and warnings\n\n";
    for (const std::string &f : failures)
      md << "- failed: " << f << "\n";
    for (std::size_t k = 0; k < warnings.size(); ++k)
      for (const std::string &w : warnings[k])
        md << "- " << labels.at(k) << ": " << w << "\n";
  }

  Scene read_material_scene(const std::filesystem::path &file)
  {
    Scene material = read_scene_file(file);
    absolutize_files(material, file);
    if (material.insertions.empty())
      throw InputError(file.string(), 0, "Insertion 1", "", "no insertion",
                       "a scene whose first insertion gives the material and size distribution");
    return material;
  }

  WallCommonSpec template_wall_card(const Scene &material)
  {
    WallCommonSpec common;
    common.coupling = material.contact.control.particle;
    if (!material.planes.empty())
      common = material.planes.front().common;
    else if (!material.cylinders.empty())
      common = material.cylinders.front().common;
    else if (!material.meshes.empty())
      common = material.meshes.front().common;
    common.velocity = common.angular_velocity = common.pivot = common.surface_velocity = Vector3{};
    return common;
  }

  double insertion_density(const Scene &material)
  {
    for (const MaterialSpec &m : material.materials)
      if (!material.insertions.empty() && m.name == material.insertions.front().material)
        return m.density;
    return 0.0;
  }

  Scene experiment_scene(const Scene &material, const std::string &title,
                         const std::string &length_name, const double length)
  {
    Scene s;
    s.title = title;
    s.materials = material.materials;
    s.contact = material.contact;
    s.gravity = material.gravity;
    s.time = material.time;
    if (s.time.n_threads == 0)
      s.time.n_threads = 1;
    s.seed = material.seed;
    s.coarse_graining = material.coarse_graining;
    s.coarse_graining.length_name = length_name;
    s.coarse_graining.length = length;
    return s;
  }

  InsertionSpec specimen_fill(const Scene &material, const Vector3 &lo, const Vector3 &hi,
                              const unsigned long count)
  {
    InsertionSpec fill;
    fill.name = "specimen";
    fill.kind = InsertionSpec::Kind::fill_box;
    fill.material = material.insertions.front().material;
    fill.size = material.insertions.front().size;
    fill.box_min = lo;
    fill.box_max = hi;
    fill.target = InsertionSpec::Target::count;
    fill.count = count;
    return fill;
  }

  void add_specimen_probes(Scene &scene, std::span<const char *const> walls,
                           const Vector3 &lo, const Vector3 &hi, const unsigned long interval)
  {
    for (const char *name : walls)
      {
        ProbeSpec q;
        q.name = name;
        q.kind = ProbeSpec::Kind::wall;
        q.wall = name;
        q.every_n_steps = interval;
        scene.probes.push_back(q);
      }
    ProbeSpec all;
    all.name = "specimen";
    all.kind = ProbeSpec::Kind::region;
    all.point = lo;
    all.end_point = hi;
    all.every_n_steps = interval;
    scene.probes.push_back(all);
  }

  unsigned int read_smoothing(const PrmConfig &t, const std::string &section,
                              const unsigned int fallback)
  {
    const std::string entry = section + "/Smoothing";
    const double smoothing = t.integer(entry, fallback, 1, 1001, "1 <= Smoothing <= 1001, odd");
    if (int(smoothing) % 2 == 0)
      throw InputError(t.file(), t.line(entry), entry, format(smoothing),
                       "even: the running mean needs a centre row", "an odd number of rows");
    return unsigned(smoothing);
  }

  std::set<std::string> experiment_entries(const std::string &section,
                                           std::initializer_list<const char *> own)
  {
    std::set<std::string> known;
    for (const char *e : {"Output directory", "Jobs", "Seeds", "Scene"})
      known.insert(section + "/" + e);
    for (const char *e : own)
      known.insert(section + "/" + e);
    return known;
  }

  ExperimentHead read_experiment_head(const PrmConfig &t, const std::string &section,
                                      const std::string &default_output)
  {
    const std::string h = section + "/";
    const std::string &name = t.file();
    ExperimentHead head;
    head.output = t.text(h + "Output directory", default_output);
    if (head.output.empty())
      throw InputError(name, t.line(h + "Output directory"), h + "Output directory", "", "empty",
                       "a directory, relative to the working directory");
    head.jobs = unsigned(t.integer(h + "Jobs", 2, 1, 64, "1 <= Jobs <= 64"));
    head.seeds = unsigned(t.integer(h + "Seeds", 1, 1, 100, "1 <= Seeds <= 100"));
    const std::string scene = t.text(h + "Scene", "");
    if (scene.empty())
      throw InputError(name, t.line(h + "Scene"), h + "Scene", "", "not set",
                       "a scene file (.prm or .json) with the material, relative to this file");
    const std::filesystem::path file(name);
    head.scene = std::filesystem::path(scene).is_absolute() ? std::filesystem::path(scene)
                                                            : file.parent_path() / scene;
    return head;
  }
} // namespace app::runs
