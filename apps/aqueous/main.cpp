// aqueous — command-line entry point. Each subcommand lives in cmd_<name>.cpp;
// this file only dispatches and turns errors into one line and an exit code:
//   0 success, 2 bad input or a solver failure the user can act on, 1 internal error.
#include "aqueous/common/error.hpp"
#include "common_options.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App root{"aqueous: aqueous-humour flow and ocular drug transport in the anterior segment\n"
                "(full-order FE model of Begum et al.; reduced models come in later versions)"};
  root.require_subcommand(1);
  root.set_version_flag("--version", "aqueous 0.1.0");
  root.footer("Example: aqueous run --config paper --preset coarse --out out/paper\n"
              "Run 'aqueous <command> --help' for the options of a command.");

  std::vector<aqueous::app::Command> commands = {
      aqueous::app::add_run_command(root),
      aqueous::app::add_mesh_command(root),
      aqueous::app::add_heat_command(root),
      aqueous::app::add_flow_command(root),
      aqueous::app::add_bench_command(root),
      aqueous::app::add_mesh_study_command(root),
      aqueous::app::add_transport_command(root),
      aqueous::app::add_compare_routes_command(root),
      aqueous::app::add_train_command(root),
      aqueous::app::add_query_command(root),
      aqueous::app::add_verify_command(root),
      aqueous::app::add_explore_command(root),
  };

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = root.exit(e);
    return code == 0 ? 0 : 2;
  }
  const char* name = "aqueous";
  try {
    for (const auto& c : commands)
      if (c.app->parsed()) {
        name = c.app->get_name().c_str();
        return c.run();
      }
  } catch (const aqueous::InputError& e) {
    std::cerr << "aqueous " << name << ": error: " << e.what() << std::endl;
    return 2;
  } catch (const aqueous::SolverError& e) {
    std::cerr << "aqueous " << name << ": solver failed: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "aqueous " << name << ": internal error: " << e.what() << std::endl;
    return 1;
  }
  return 1;
}
