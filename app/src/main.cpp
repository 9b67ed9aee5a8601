/// @file
/// The `demfem` command: a thin dispatcher over the app library.

#include <app/biaxial.h>
#include <app/calibrate.h>
#include <app/hopper.h>
#include <app/input_error.h>
#include <app/keyword_deck.h>
#include <app/output.h>
#include <app/run.h>
#include <app/scene_file.h>
#include <app/shear.h>
#include <app/sweep.h>
#include <fem_plugin/explicit_solid.h>
#include <fem_plugin/mpi_world.h>

#include <dem/core/error.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  constexpr const char *usage =
      "usage: demfem run <scene.prm|scene.json|deck.k> [--restart <checkpoint>] "
      "[--progress|--quiet]\n"
      "                  [--output-dir <directory>] [--end-time <seconds>] [--threads <n>]\n"
      "       demfem check <scene.prm|scene.json|deck.k>\n"
      "       demfem import <deck.k> -o <scene.prm>      (-o - writes to standard output; a "
      "deck\n"
      "                                                   with solids also writes "
      "<scene>.structure.msh)\n"
      "       demfem calibrate <config.prm>   (sweeps, response surfaces, identified pair)\n"
      "       demfem sweep <config.prm>       (one numerical setting: speed against error)\n"
      "       demfem hopper <config.prm>      (hopper discharge against orifice size, Beverloo fit)\n"
      "       demfem biaxial <config.prm>     (biaxial test: stress-strain, yield, peak and "
      "residual friction angle)\n"
      "       demfem shear <config.prm>       (direct shear box: peak and residual friction "
      "angle, Mohr-Coulomb line)\n"
      "       demfem --print-parameters\n"
      "       demfem --help\n"
      "exit status: 0 success, 1 bad input or failed output, 2 bad command line, 3 blow-up,\n"
      "             130 interrupted (a checkpoint was written)\n";

  /// A bad command line: the message and the usage go to stderr, exit status 2.
  struct UsageError : std::runtime_error
  {
    using std::runtime_error::runtime_error;
  };

  bool is_keyword_deck(const std::filesystem::path &p)
  {
    const std::string e = p.extension().string();
    return e == ".k" || e == ".key" || e == ".dyn";
  }

  /// MPI, made when a scene has a structure (the deal.II solid needs it) or when `demfem` was
  /// started on several ranks (mpirun -np P, P > 1: the DEM is decomposed over them), and
  /// finalised at the end of main(); a rigid scene on one process never starts MPI.
  std::optional<fem_plugin::MpiSession> mpi_session;
  int *main_argc = nullptr;
  char ***main_argv = nullptr;

  /// The number of ranks the MPI launcher started, from the variables Open MPI, MPICH (PMI) and
  /// PMIx set; 1 without a launcher.
  long launched_ranks()
  {
    for (const char *name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"})
      if (const char *value = std::getenv(name))
        if (const long n = std::strtol(value, nullptr, 10); n > 0)
          return n;
    return 1;
  }

  void start_mpi_for(const app::Scene &scene)
  {
    if ((!scene.structures.empty() || launched_ranks() > 1) && !mpi_session)
      mpi_session.emplace(*main_argc, *main_argv);
  }

  /// A scene from a scene file or, through the keyword importer, from an LS-DYNA deck.
  app::Scene load(const std::filesystem::path &file, app::SourceMap &source)
  {
    if (!is_keyword_deck(file))
      return app::read_scene_file(file, &source);
    app::KeywordImport imported = app::import_keyword_deck(file);
    if (imported.structure_mesh)
      throw app::InputError(file.string(), 0, "*ELEMENT_SOLID", "",
                            "a deck with a solid structure is run from its imported scene, which "
                            "has the structure's mesh beside it",
                            "demfem import " + file.string() +
                                " -o <scene>.prm, then demfem run <scene>.prm");
    for (const std::string &w : imported.warnings)
      std::cerr << "demfem: warning: " << w << "\n";
    source.file = file.string();
    return imported.scene;
  }

  int run(const std::vector<std::string> &args)
  {
    app::RunOptions options;
    std::string file;
    double end_time = 0.0; // 0: the scene's
    long threads = -1;     // -1: the scene's Time/Threads
    for (std::size_t i = 0; i < args.size(); ++i)
      {
        const std::string &a = args[i];
        auto value = [&]() -> std::string {
          if (i + 1 >= args.size())
            throw UsageError(a + " needs a value");
          return args[++i];
        };
        if (a == "--restart")
          options.restart = value();
        else if (a == "--output-dir")
          options.output_directory = value();
        else if (a == "--end-time")
          {
            const std::string v = value();
            char *end = nullptr;
            end_time = std::strtod(v.c_str(), &end);
            if (end == v.c_str() || *end != '\0' || !(end_time > 0.0) || !std::isfinite(end_time))
              throw UsageError("--end-time " + v + ": valid: a time > 0 in seconds (it replaces "
                               "the scene's Time/End time, e.g. for a shorter run)");
          }
        else if (a == "--threads")
          {
            const std::string v = value();
            char *end = nullptr;
            threads = std::strtol(v.c_str(), &end, 10);
            if (end == v.c_str() || *end != '\0' || threads < 0 || threads > 1024)
              throw UsageError("--threads " + v + ": valid: an integer 0 ... 1024 (it replaces "
                               "the scene's Time/Threads; 0: automatic; results do not depend "
                               "on it)");
          }
        else if (a == "--progress")
          options.progress = app::ProgressMode::always;
        else if (a == "--quiet")
          options.progress = app::ProgressMode::never;
        else if (!a.empty() && a[0] == '-')
          throw UsageError("unknown option " + a);
        else if (file.empty())
          file = a;
        else
          throw UsageError("more than one scene file: " + file + ", " + a);
      }
    if (file.empty())
      throw UsageError("run needs a scene file");
    app::SourceMap source;
    app::Scene scene = load(file, source);
    if (end_time > 0.0)
      scene.time.end_time = end_time;
    if (threads >= 0)
      scene.time.n_threads = static_cast<unsigned int>(threads);
    start_mpi_for(scene);
    app::RunResult r;
    try
      {
        r = app::run_scene(scene, file, &source, options, std::cerr);
      }
    catch (const dem::CheckpointError &e)
      {
        // a refused restart names the scene too; a checkpoint the run fails to write does not
        // say "restart"
        const bool restarting = !options.restart.empty() && e.path() == options.restart.string();
        std::cerr << "demfem: error: " << (restarting ? "cannot restart " + file + ": " : "")
                  << e.what() << "\n";
        return 1;
      }
    // every rank ends a run with the same status at the same step: rank 0 speaks for all
    const bool speaks = fem_plugin::world::rank() == 0;
    switch (r.status)
      {
      case app::RunResult::Status::finished:
        return 0;
      case app::RunResult::Status::interrupted:
        if (speaks)
          std::cerr << "demfem: " << r.message << "\n";
        return 130;
      case app::RunResult::Status::blew_up:
        if (speaks)
          std::cerr << "demfem: error: " << r.message << "\n";
        return 3;
      }
    return 1;
  }

  int check(const std::vector<std::string> &args)
  {
    if (args.size() != 1)
      throw UsageError("check needs exactly one scene file");
    app::SourceMap source;
    const app::Scene scene = load(args[0], source);
    start_mpi_for(scene);
    std::ostringstream out; // nothing is printed unless the whole check succeeds
    app::check_scene(scene, args[0], &source, out);
    std::cout << out.str();
    return 0;
  }

  int import(const std::vector<std::string> &args)
  {
    std::string deck, output;
    for (std::size_t i = 0; i < args.size(); ++i)
      if (args[i] == "-o")
        {
          if (i + 1 >= args.size())
            throw UsageError("-o needs a file name");
          output = args[++i];
        }
      else if (deck.empty())
        deck = args[i];
      else
        throw UsageError("more than one deck: " + deck + ", " + args[i]);
    if (deck.empty() || output.empty())
      throw UsageError("import needs a deck and -o <scene.prm>");
    if (output != "-")
      {
        // the scene must not replace the deck it comes from (-o x.k overwrote x.k)
        const std::filesystem::path out(output);
        std::error_code ec;
        // the scene is written as .prm text (write_scene_file); a .json name would hold text
        // that the JSON reader refuses
        if (out.extension() != ".prm")
          throw app::InputError(output, 0, "-o", output,
                                "the imported scene is written as a .prm scene file",
                                "-o <scene>.prm or -o -");
        if (std::filesystem::equivalent(deck, out, ec))
          throw app::InputError(output, 0, "-o", output,
                                "is the deck being imported: it would be overwritten",
                                "an output file other than the deck");
      }
    app::KeywordImport imported = app::import_keyword_deck(deck);
    if (imported.structure_mesh && output == "-")
      throw app::InputError(deck, 0, "-o", "-",
                            "the deck has *ELEMENT_SOLID: its mesh is written beside the scene "
                            "file, so the scene needs a file name",
                            "-o <scene>.prm (the mesh goes to <scene>.structure.msh)");
    for (const std::string &w : imported.warnings)
      std::cerr << "demfem: warning: " << w << "\n";
    if (output == "-")
      {
        std::ostringstream text;
        app::write_scene_file(imported.scene, text);
        std::cout << text.str();
      }
    else
      {
        const std::filesystem::path mesh = app::write_imported_scene(imported, output);
        if (!mesh.empty())
          std::cerr << "demfem: wrote " << output << " and its structure mesh " << mesh.string()
                    << "\n";
      }
    return 0;
  }
} // namespace

namespace
{
  int dispatch(int argc, char **argv);
}

int main(int argc, char **argv)
{
  main_argc = &argc;
  main_argv = &argv;
  const int status = dispatch(argc, argv);
  // on several MPI ranks an error (bad input, a failed output) may have struck this rank alone,
  // while the others wait for it in a collective: it ends them all (blow-ups and interruptions
  // strike every rank at the same step and end normally)
  if (status == 1 || status == 2)
    fem_plugin::world::abort(status);
  mpi_session.reset(); // MPI ends here, not among the static destructors
  return status;
}

namespace
{
int dispatch(int argc, char **argv)
{
  const std::vector<std::string> args(argv + 1, argv + argc);
  try
    {
      if (args.empty())
        throw UsageError("no command given");
      const std::string &command = args[0];
      const std::vector<std::string> rest(args.begin() + 1, args.end());
      if (command == "--help" || command == "-h")
        {
          std::cout << usage;
          return 0;
        }
      if (command == "--print-parameters")
        {
          std::ostringstream out;
          app::print_parameters(out);
          std::cout << out.str();
          return 0;
        }
      if (command == "run")
        return run(rest);
      if (command == "check")
        return check(rest);
      if (command == "import")
        return import(rest);
      if (command == "calibrate" || command == "sweep" || command == "hopper" ||
          command == "biaxial" || command == "shear")
        {
          if (rest.size() != 1)
            throw UsageError(command + " needs exactly one configuration file");
          // each run is this executable's `run`, started as a process of its own
          std::error_code ec;
          const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
          const std::filesystem::path exe = ec ? std::filesystem::path(argv[0]) : self;
          if (command == "hopper")
            return app::hopper(rest[0], exe, std::cerr);
          if (command == "biaxial")
            return app::biaxial(rest[0], exe, std::cerr);
          if (command == "shear")
            return app::shear(rest[0], exe, std::cerr);
          return command == "calibrate" ? app::calibrate(rest[0], exe, std::cerr)
                                        : app::sweep(rest[0], exe, std::cerr);
        }
      throw UsageError("unknown command '" + command + "'");
    }
  catch (const UsageError &e)
    {
      std::cerr << "demfem: " << e.what() << "\n" << usage;
      return 2;
    }
  catch (const app::InputError &e)
    {
      std::cerr << "demfem: error: " << e.what() << "\n";
      return 1;
    }
  catch (const dem::CheckpointError &e)
    {
      std::cerr << "demfem: error: " << e.what() << "\n";
      return 1;
    }
  catch (const std::exception &e)
    {
      std::cerr << "demfem: error: " << e.what() << "\n";
      return 1;
    }
}
} // namespace
