// The third-party demo meshes (issue 22). cow.obj and triceratops.obj are public meshes made by
// others: the repository does not carry them. `metamorph-cli demo-assets --from DIR` copies them
// into assets/ after checking each file's SHA-256 against the value recorded here (and in
// assets/README.md); ./run.sh and ./test.sh do that from ../shared/assets. A project that names one
// of them while it is missing is refused with a message that says which files are missing, where
// their public sources are and the command that puts them in place.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace mm {

struct DemoMesh {
  const char* file;    // file name, as the demo project references it (beside the project)
  const char* sha256;  // lower-case hex digest of the file's bytes
  const char* origin;  // who made it, for the messages
};

// cow.obj and triceratops.obj, the meshes of assets/cow-triceratops.mmproj.
const std::vector<DemoMesh>& third_party_demo_meshes();

// The demo mesh of that file name, if it is one.
const DemoMesh* find_demo_mesh(const std::string& file_name);

// Lower-case hex SHA-256 of a file's bytes (OpenSSL). Throws Error naming the file if it cannot be read.
std::string sha256_of_file(const std::filesystem::path& path);

// Copies every third-party demo mesh from `from` into `to` (created if missing), each written
// atomically and only after all of them were found and checked: a missing file or one whose
// digest differs is refused with an Error naming it (nothing is written then). Returns the
// written paths.
std::vector<std::filesystem::path> copy_demo_meshes(const std::filesystem::path& from, const std::filesystem::path& to);

// If any of `paths` is a missing third-party demo mesh, the message that explains it: which files
// are missing, their public sources (assets/README.md) and the command that copies them. `paths`
// are the meshes a project references; the message lists every missing one, not only the first.
std::optional<std::string> missing_demo_meshes_message(const std::vector<std::filesystem::path>& paths);

}  // namespace mm
