#include "train/option_table.h"

namespace cohex::train {

std::string config_reference_markdown(const std::vector<ConfigSection>& sections) {
  std::string out;
  for (const ConfigSection& section : sections) {
    out += section.name.empty() ? "Top level\n\n" : "`" + section.name + "`\n\n";
    out += "| key | type | default | meaning |\n|---|---|---|---|\n";
    for (const ConfigKey& k : section.keys) {
      // "" is a required key, "unset" one that has no value unless the config gives it.
      std::string value = k.default_value.empty() ? "required" : "`" + k.default_value + "`";
      if (k.default_value == "unset") value = "unset";
      out += fmt::format("| `{}` | {} | {} | {} |\n", k.key, k.type, value, k.comment);
    }
    out += "\n";
  }
  return out;
}

}  // namespace cohex::train
