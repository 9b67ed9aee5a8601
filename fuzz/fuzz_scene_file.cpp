// libFuzzer target: the scene-file reader app::read_scene_text (deal.II ParameterHandler syntax,
// `.prm`; an input whose first byte is '{' is read as `.json`). Any input must either read or be
// refused with app::InputError; another exception, a crash, a sanitizer report or a hang is a
// bug.
#include <app/scene_file.h>

#include <app/input_error.h>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, const std::size_t size)
{
  const std::string text(reinterpret_cast<const char *>(data), size);
  const std::string name = (!text.empty() && text.front() == '{') ? "fuzz.json" : "fuzz.prm";
  try
    {
      const app::Scene scene = app::read_scene_text(text, name);
      volatile std::size_t n = scene.materials.size() + scene.insertions.size();
      (void)n;
    }
  catch (const app::InputError &)
    {
      // a refused scene: the expected outcome for most inputs
    }
  return 0;
}
