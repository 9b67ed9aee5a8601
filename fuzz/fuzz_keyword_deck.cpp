// libFuzzer target: the LS-DYNA keyword reader (tokenizer, reader and conversion to a Scene).
// Any input must either import or be refused with app::InputError; another exception, a crash,
// a sanitizer report or a hang is a bug.
#include <app/keyword_deck.h>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, const std::size_t size)
{
  std::istringstream deck(std::string(reinterpret_cast<const char *>(data), size));
  try
    {
      const app::KeywordImport imported = app::import_keyword_deck(deck, "fuzz.k");
      // touch the result so that nothing is optimised away
      volatile std::size_t n = imported.warnings.size() + imported.scene.insertions.size();
      (void)n;
    }
  catch (const app::InputError &)
    {
      // a refused deck: the expected outcome for most inputs
    }
  return 0;
}
