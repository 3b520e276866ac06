// fastrack: commissioning and test tools for a fastening station.
#include "subcommand.hpp"

#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

namespace fastrack::tools {
std::vector<SubcommandEntry>& subcommand_registry() {
  static std::vector<SubcommandEntry> registry;
  return registry;
}
} // namespace fastrack::tools

int main(int argc, char** argv) {
  using namespace fastrack::tools;
  CLI::App app{"fastrack — tools to simulate, replay, evaluate and commission a fastening station"};
  app.require_subcommand(1);

  auto& registry = subcommand_registry();
  std::sort(registry.begin(), registry.end(),
            [](const SubcommandEntry& a, const SubcommandEntry& b) { return a.name < b.name; });
  std::map<CLI::App*, std::function<int()>> runners;
  for (auto& entry : registry) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.description);
    runners[sub] = entry.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : runners) {
      if (sub->parsed()) {
        return run();
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "fastrack: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
