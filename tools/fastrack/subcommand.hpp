// Each `fastrack` subcommand lives in its own file and registers itself here
// at start-up, so adding a tool never touches main.cpp (can-utils' shape:
// one small program per file over shared libraries).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace fastrack::tools {

/// Adds its options to `app` and returns the function that runs it (exit code).
using SubcommandSetup = std::function<std::function<int()>(CLI::App& app)>;

struct SubcommandEntry {
  std::string name;
  std::string description;
  SubcommandSetup setup;
};

std::vector<SubcommandEntry>& subcommand_registry();

/// `static const RegisterSubcommand reg{"simulate", "…", setup};` in the subcommand's file.
struct RegisterSubcommand {
  RegisterSubcommand(std::string name, std::string description, SubcommandSetup setup) {
    subcommand_registry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

} // namespace fastrack::tools
