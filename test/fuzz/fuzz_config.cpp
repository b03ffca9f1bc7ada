// libFuzzer harness: the parameter-file and --set parser (lib/config) on arbitrary text.
//
// Each input is read three ways: as a JSON config, as a YAML config (both loaded into the plant
// parameter groups, as --config does) and as one `--set group.field=value` per line. Any input
// must either be accepted or throw gaitlab::Error. Seeds: test/fuzz/seeds/config/.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "lib/config.h"
#include "plant/params.h"

namespace {

void Bind(gaitlab::ConfigSet* set, gaitlab::PlantParams* p) {
  set->Bind("contact", &p->contact);
  set->Bind("ground", &p->ground);
  set->Bind("limits", &p->limits);
  set->Bind("sim", &p->sim);
}

void LoadAs(const std::string& text, bool yaml) {
  gaitlab::PlantParams p;
  gaitlab::ConfigSet set;
  Bind(&set, &p);
  try {
    set.Load(gaitlab::ParseConfigText(text, "fuzz", yaml), "fuzz");
  } catch (const gaitlab::Error&) {
  }
}

void ApplyLines(const std::string& text) {
  gaitlab::PlantParams p;
  gaitlab::ConfigSet set;
  Bind(&set, &p);
  std::vector<std::string> sets;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) sets.push_back(line);
  try {
    set.ApplySets(sets);
  } catch (const gaitlab::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  LoadAs(text, false);
  LoadAs(text, true);
  ApplyLines(text);
  return 0;
}
