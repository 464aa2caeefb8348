// The man page and the bash completion the build makes (and cmake --install installs) against the
// CLI11 tree that parses gisim's command line: every command and option a user sees is in both.
#include "cli/commands.hpp"
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>

#include <set>
#include <sstream>

using namespace gisim;

namespace {

const std::string kManPage = GISIM_BINARY_DIR "/share/man/man1/gisim.1";
const std::string kCompletion = GISIM_BINARY_DIR "/share/bash-completion/completions/gisim";

// gisim's tree as main builds it.
struct Tree {
  CLI::App root{"gisim"};
  cli::Subcommands subcommands;
  Tree() {
    cli::add_version_flag(root);
    cli::add_commands(root, subcommands);
  }
};

// The tree walked with CLI11's own calls, not the generators' helpers (cli/cli_tree.hpp), so a
// fault there shows: what --help shows (the empty group is hidden), and the names a user types.
std::vector<const CLI::App*> commands_of(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App* s) { return !s->get_group().empty(); });
}
std::vector<const CLI::Option*> options_of(const CLI::App& app) {
  return app.get_options([](const CLI::Option* o) { return !o->get_group().empty(); });
}
bool is_argument(const CLI::Option& o) { return o.get_lnames().empty() && o.get_snames().empty(); }
std::vector<std::string> names_of(const CLI::Option& o) {
  if (is_argument(o)) return {o.get_name(true)};
  std::vector<std::string> names;
  for (const auto& s : o.get_snames()) names.push_back("-" + s);
  for (const auto& l : o.get_lnames()) names.push_back("--" + l);
  return names;
}
// IsMember's choices, which CLI11 describes in the type name as {a,b,c}.
std::set<std::string> choices_of(const CLI::Option& o) {
  const std::string type = o.get_type_name();
  const auto open = type.find('{');
  if (open == std::string::npos) return {};
  std::set<std::string> out;
  std::istringstream in(type.substr(open + 1, type.find('}', open) - open - 1));
  for (std::string c; std::getline(in, c, ',');) out.insert(c);
  return out;
}

// The man page as man shows it: plain text, lines wide enough that nothing wraps.
std::string rendered_man_page() {
  const auto r = test::run_command("groff -man -Tascii -P-cbou -rLL=400n " + kManPage);
  REQUIRE(r.exit_code == 0);
  return r.output;
}

// The rendered lines under a heading line ("   gisim run"), up to the next heading of that level.
std::string section(const std::string& text, const std::string& heading, const std::string& next_prefix) {
  std::istringstream in(text);
  std::string out;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line == heading) inside = true;
    else if (inside && (line.rfind(next_prefix, 0) == 0 || (!line.empty() && line[0] != ' '))) break;
    else if (inside) out += line + "\n";
  }
  return out;
}

// What the completion script offers for `words` (the last one being completed).
std::set<std::string> completions(const std::vector<std::string>& words) {
  std::string array;
  for (const auto& w : words) array += " '" + w + "'";
  const auto r = test::run_command(
      "bash -c 'source \"$0\"; COMP_WORDS=(\"${@}\"); COMP_CWORD=$(($# - 1)); _gisim; "
      "printf \"%s\\n\" \"${COMPREPLY[@]}\"' " +
      kCompletion + array);
  REQUIRE(r.exit_code == 0);
  std::set<std::string> out;
  std::istringstream in(r.output);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.insert(line);
  return out;
}

}  // namespace

TEST_CASE("the man page renders without a warning") {
  const auto r = test::run_command("groff -man -Tascii -ww -z " + kManPage);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.empty());
  const auto man = test::run_command("command -v man > /dev/null && MANWIDTH=100 man --warnings -l " + kManPage +
                                     " 2>&1 > /dev/null || true");
  CHECK(man.output.empty());
}

TEST_CASE("the man page names every command and each command's every argument and option") {
  Tree tree;
  const std::string text = rendered_man_page();
  const std::string root_options = section(text, "OPTIONS", "COMMANDS");
  for (const CLI::Option* o : options_of(tree.root))
    for (const auto& name : names_of(*o)) {
      INFO("gisim " << name);
      CHECK(root_options.find(name) != std::string::npos);
    }
  const auto commands = commands_of(tree.root);
  REQUIRE_FALSE(commands.empty());
  for (const CLI::App* command : commands) {
    const std::string heading = "   gisim " + command->get_name();
    INFO(heading);
    const std::string body = section(text, heading, "   gisim ");
    CHECK_FALSE(body.empty());
    for (const CLI::Option* o : options_of(*command))
      for (const auto& name : names_of(*o)) {
        INFO(name);
        CHECK(body.find(name) != std::string::npos);
      }
    CHECK(commands_of(*command).empty());  // a deeper level would need its own check
  }
  // The hidden commands that make these files are not a user's commands.
  CHECK(text.find("gisim man-page") == std::string::npos);
}

TEST_CASE("the bash completion offers every command and each command's every option and choice") {
  Tree tree;
  std::set<std::string> names;
  for (const CLI::App* command : commands_of(tree.root)) names.insert(command->get_name());
  CHECK(completions({"gisim", ""}) == names);
  std::set<std::string> root_options;
  for (const CLI::Option* o : options_of(tree.root))
    for (const auto& name : names_of(*o)) root_options.insert(name);
  CHECK(completions({"gisim", "-"}) == root_options);
  for (const CLI::App* command : commands_of(tree.root)) {
    INFO("gisim " << command->get_name());
    std::set<std::string> options;
    for (const CLI::Option* o : options_of(*command)) {
      if (is_argument(*o)) continue;
      for (const auto& name : names_of(*o)) options.insert(name);
      const auto choices = choices_of(*o);
      if (choices.empty()) continue;
      INFO(names_of(*o).back());
      CHECK(completions({"gisim", command->get_name(), names_of(*o).back(), ""}) == choices);
    }
    CHECK(completions({"gisim", command->get_name(), "-"}) == options);
    std::set<std::string> argument_choices;  // an argument with choices completes to them
    for (const CLI::Option* o : options_of(*command))
      if (is_argument(*o))
        for (const auto& c : choices_of(*o)) argument_choices.insert(c);
    if (!argument_choices.empty()) CHECK(completions({"gisim", command->get_name(), ""}) == argument_choices);
  }
  // One such argument: kernels-info DEVICE.
  CHECK(completions({"gisim", "kernels-info", ""}) == std::set<std::string>{"auto", "cuda", "cpu"});
}
