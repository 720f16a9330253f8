#include <iostream>

#include "asymtre/experiments/robot_command.hpp"

int main(int argc, char** argv) { return asymtre::experiments::robot_main(argc, argv, std::cout, std::cerr); }
