// deltacast-sim: the paper's redistribution simulations (Figs. 7-12), serial, counts only.
#include <exception>
#include <iostream>

#include "deltacast/check.h"
#include "deltacast/sim_options.h"

int main(int argc, char** argv) {
  try {
    const deltacast::SimParseResult parsed = deltacast::parse_sim_options(argc, argv);
    if (parsed.exit_now) {
      std::cout << parsed.message << "\n";
      return 0;
    }
    deltacast::run_sim(parsed.options, std::cout);
  } catch (const deltacast::UserError& e) {
    std::cerr << "deltacast-sim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "deltacast-sim: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
