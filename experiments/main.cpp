#include <iostream>
#include <string>

#include "asymtre/experiments/cli.hpp"
#include "asymtre/experiments/durable_write.hpp"

int main(int argc, char** argv) {
  asymtre::experiments::CheckedStdout stdout_checked;
  const int rc = asymtre::experiments::run_cli(argc, argv, std::cout, std::cerr);
  // What a command printed must have reached stdout (a full disk): a lost write is exit 2
  // naming stdout, never a silent 0. A reader gone from a pipe is SIGPIPE as usual.
  if (const std::string error = stdout_checked.finish(); !error.empty()) {
    std::cerr << "asymtre: stdout: write failed: " << error << "\n";
    return asymtre::experiments::kExitInput;
  }
  return rc;
}
