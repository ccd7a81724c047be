// A byte stream decoded into a sequence of document operations (every command kind, undo and redo),
// run against a Document while a model of the history checks the properties of the command layer:
//   - a refused command (mm::Error) leaves Document::text() and the history unchanged;
//   - undo returns the text before the command, redo the text after it, in any interleaving;
//   - every accepted state is a project file that parses again (what save writes can be reopened);
//   - undoing everything returns the starting text and decompositions, redoing everything the final
//     text, and the final text reopened from scratch gives the same text.
// The libFuzzer target `commands` feeds it fuzzer bytes; the property tests of tests/reliability
// feed it seeded pseudo-random bytes. A broken property throws Finding.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/project/document.h"

namespace mm::fuzz {

// A broken property or invariant: a bug in Metamorph (or in the test).
class Finding : public std::logic_error {
 public:
  explicit Finding(const std::string& message) : std::logic_error(message) {}
};

// Reads the input byte by byte; past the end every read is 0.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool done() const { return pos_ >= size_; }
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  // A number in [lo, hi] from one byte.
  double in_range(double lo, double hi) { return lo + (hi - lo) * byte() / 255.0; }

 private:
  const std::uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

// What a script did, for coverage assertions ("every command kind was accepted at least once").
struct ScriptStats {
  std::map<std::string, int> accepted, refused;  // by operation kind
  int steps = 0;
  void add(const ScriptStats& other);
};

struct ScriptOptions {
  int max_steps = 64;
  // Reopen the final text from scratch (loads both meshes and replays every edit) and compare.
  bool check_reopen = true;
  // Check after every accepted command that the text parses as a project (cheap).
  bool check_parse_each_step = true;
};

// An identity of everything derived that a revert must restore: per side the components (id, name),
// the face labels and the connections.
struct DecompositionPrint {
  std::vector<std::pair<int, std::string>> components;
  std::vector<int> labels;
  std::vector<std::array<int, 3>> connections;  // a, b, first halfedge
  bool operator==(const DecompositionPrint&) const = default;
};
DecompositionPrint print_of(const Decomposition& d);

// Runs the operations decoded from `bytes` on `doc`, then undoes everything, so that `doc` ends as
// it started (which is checked). Throws Finding when a property breaks; mm::Error never escapes.
ScriptStats run_script(Document& doc, ByteReader& bytes, const ScriptOptions& options = {});

// The documents scripts run on: the two demo projects and a T whose arms form one group of two
// pieces (so that a split can succeed). `scratch` is a folder for the generated meshes.
enum class ScriptDocument { kTU, kCowTriceratops, kSplittableT };
Document open_script_document(ScriptDocument which, const std::filesystem::path& assets,
                              const std::filesystem::path& scratch);

}  // namespace mm::fuzz
