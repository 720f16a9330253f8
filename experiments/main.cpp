#include <iostream>
#include <string>

#include "asymtre/experiments/cli.hpp"
#include "asymtre/experiments/durable_write.hpp"

int main(int argc, char** argv) {
  const int rc = asymtre::experiments::run_cli(argc, argv, std::cout, std::cerr);
  // What a command printed must have reached stdout (a full disk, a closed pipe's reader gone
  // is SIGPIPE): a lost write is exit 2 naming stdout, never a silent 0 (issue 22).
  if (const std::string error = asymtre::experiments::flush_stdout(); !error.empty()) {
    std::cerr << "asymtre: stdout: write failed: " << error << "\n";
    return asymtre::experiments::kExitInput;
  }
  return rc;
}
