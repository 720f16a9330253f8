#include <iostream>

#include "asymtre/experiments/cli.hpp"

int main(int argc, char** argv) {
  return asymtre::experiments::run_cli(argc, argv, std::cout, std::cerr);
}
