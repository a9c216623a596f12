// rubblequake — the command line.  `rubblequake <subcommand> [options]`; see --help.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "parameters.h"
#include "rubblequake/core/errors.h"

#ifndef RQ_VERSION
#define RQ_VERSION "unknown"
#endif

namespace {
void usage(std::ostream& out) {
  out << "usage: rubblequake <subcommand> [options]\n"
         "       rubblequake --version | --help | --print-parameters\n\n"
         "Impact-induced seismic shaking on rubble-pile asteroids: seismic energy diffusion,\n"
         "surface shaking at a patch, collisional histories and regolith segregation.\n"
         "All quantities are SI (m, s, kg, J, m^2/s); the paper's km^2/s and years are converted\n"
         "at the edges (0.002 km^2/s = 2000 m^2/s).\n\nsubcommands:\n";
  for (const auto& [name, cmd] : rubblequake::app::subcommands()) {
    if (name.find(':') != std::string::npos) continue;  // internal model hooks
    std::string left = "  " + name;
    left.resize(14, ' ');
    out << left << cmd.summary << "\n";
  }
  out << "\n'rubblequake <subcommand> --help' describes each.  Errors: one line on stderr; exit\n"
         "status 2 for bad input, 1 for a failed run.\n";
}
}  // namespace

int main(int argc, char** argv) {
  using namespace rubblequake;
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty()) {
      usage(std::cerr);
      return 2;
    }
    const std::string first = args[0];
    if (first == "--help" || first == "-h" || first == "help") {
      usage(std::cout);
      return 0;
    }
    if (first == "--version") {
      std::cout << "rubblequake " << RQ_VERSION << "\n";
      return 0;
    }
    if (first == "--print-parameters") {
      app::print_parameters(std::cout);
      return 0;
    }
    const auto& cmds = app::subcommands();
    const auto it = cmds.find(first);
    if (it == cmds.end() || first.find(':') != std::string::npos) {
      std::string known;
      for (const auto& [name, cmd] : cmds)
        if (name.find(':') == std::string::npos) known += (known.empty() ? "" : ", ") + name;
      throw InputError(first, "unknown subcommand", known);
    }
    return it->second.run(std::vector<std::string>(args.begin() + 1, args.end()));
  } catch (const InputError& e) {
    std::cerr << "rubblequake: error: " << e.what() << "\n";
    return 2;
  } catch (const RunError& e) {
    std::cerr << "rubblequake: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::cerr << "rubblequake: error: " << what << "\n";
    return 1;
  }
}
