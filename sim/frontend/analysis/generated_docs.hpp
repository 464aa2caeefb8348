#pragma once
// Tables in the READMEs generated from the specs the loaders use (as Mitsuba generates its plugin
// docs), so documentation and validation cannot drift apart. A README marks each generated block:
//   <!-- generated: NAME (gisim docs --write FILE) -->
//   ...table...
//   <!-- end generated -->
// NAME is "scenario keys" (sim/frontend/input/scenario_keys.hpp), "designs" (sim/common/design_catalogue.hpp),
// "platform costs" or "platform KIND" (vm_host, switched_cluster, fat_tree_cluster).
#include <string>

namespace gisim {

// The table a block of that name holds; throws InputError for an unknown name.
std::string generated_block(const std::string& name);

// `text` with every marked block's contents regenerated; throws InputError naming `file` for an
// unterminated block or an unknown name.
std::string with_generated_blocks(const std::string& text, const std::string& file);

}  // namespace gisim
