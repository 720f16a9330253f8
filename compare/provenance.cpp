#include "asymtre/compare/provenance.hpp"

#include <cstdio>

#ifndef ASYMTRE_GIT_COMMIT
#define ASYMTRE_GIT_COMMIT ""
#endif

namespace asymtre::compare {

std::string git_commit(const std::string& source_dir) {
  // The commit at run time first (a configure-time value goes stale as the tree moves on).
  const std::string cmd = "git " + (source_dir.empty() ? std::string() : "-C '" + source_dir + "' ") + "rev-parse HEAD 2>/dev/null";
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[64] = {};
    const bool got = std::fgets(buf, sizeof buf, p) != nullptr;
    pclose(p);
    std::string s = got ? buf : "";
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    if (s.size() == 40) return s;
  }
  const std::string configured = ASYMTRE_GIT_COMMIT;
  return configured.empty() ? "unknown" : configured;
}

}  // namespace asymtre::compare
