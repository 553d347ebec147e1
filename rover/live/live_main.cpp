// ldrn_rover_live: the rover's live mode as its own binary (the same as `ldrn_rover live`).
#include <CLI/CLI.hpp>

namespace ldrn::rover {
CLI::App* add_live_options(CLI::App* cmd);
int run_live_command();
}  // namespace ldrn::rover

int main(int argc, char** argv) {
  CLI::App app{"ldrn_rover_live: LDRN rover on the network (same as `ldrn_rover live`)"};
  ldrn::rover::add_live_options(&app);
  CLI11_PARSE(app, argc, argv);
  return ldrn::rover::run_live_command();
}
