// The peer benchmark's landmark pairs (../shared/peer/PAIRS.tsv, issue 15), read from beside the
// repository; never copied into it. A pair becomes a project: one component per mesh, one
// feature-vertex pair per landmark pair.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/project/project.h"

namespace mm::test_peer {

inline std::filesystem::path peer_folder() { return std::filesystem::path(MM_SOURCE_DIR).parent_path() / "shared" / "peer"; }

struct PeerPair {
  std::string name;
  Project project;
};

// The pairs of PAIRS.tsv; empty when the file does not exist.
inline std::vector<PeerPair> peer_pairs() {
  std::vector<PeerPair> out;
  const auto folder = peer_folder();
  std::ifstream in(folder / "PAIRS.tsv");
  std::string line;
  if (!std::getline(in, line)) return out;  // header
  auto split = [](const std::string& s, char sep) {
    std::vector<std::string> parts;
    std::stringstream ss(s);
    std::string part;
    while (std::getline(ss, part, sep)) parts.push_back(part);
    return parts;
  };
  while (std::getline(in, line)) {
    const auto cols = split(line, '\t');
    if (cols.size() < 5) continue;
    PeerPair p;
    p.name = cols[0];
    p.project.source.mesh = (folder / cols[1]).string();
    p.project.target.mesh = (folder / cols[2]).string();
    const auto s = split(cols[3], ','), t = split(cols[4], ',');
    for (size_t i = 0; i < s.size() && i < t.size(); ++i) {
      FeaturePairSpec f;
      f.source.type = f.target.type = FeatureType::kVertex;
      f.source.vertices = {std::stoi(s[i])};
      f.target.vertices = {std::stoi(t[i])};
      p.project.features.push_back(f);
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace mm::test_peer
