// Where a result comes from: the commit of the code that produced it.
#pragma once

#include <string>

namespace asymtre::compare {

// The git commit: `git rev-parse HEAD` in `source_dir` at run time, else ASYMTRE_GIT_COMMIT
// recorded at configure time, else "unknown".
std::string git_commit(const std::string& source_dir = "");

}  // namespace asymtre::compare
