#include "core/project/demo_meshes.h"

#include <openssl/evp.h>

#include <array>
#include <fstream>
#include <memory>
#include <sstream>

#include "core/base/error.h"
#include "core/project/project.h"

namespace mm {

const std::vector<DemoMesh>& third_party_demo_meshes() {
  static const std::vector<DemoMesh> meshes = {
      {"cow.obj", "69afce548640bc2beb0c44894d1a24d5766cc9cd3fd74f3ec55b4e229104b23f",
       "Garland's cow, Viewpoint Animation Engineering / Sun Microsystems"},
      {"triceratops.obj", "dd951505a34ebe17f7da5f67198c8ab66dee3040416d71aa39a22d325413079b",
       "Viewpoint Animation Engineering 1992, distributed by Sun Microsystems"},
  };
  return meshes;
}

const DemoMesh* find_demo_mesh(const std::string& file_name) {
  for (const auto& m : third_party_demo_meshes())
    if (file_name == m.file) return &m;
  return nullptr;
}

std::string sha256_of_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat(path.string(), ": cannot read the file"));
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw Error("SHA-256 is not available from OpenSSL");
  std::array<char, 1 << 16> buffer;
  while (in) {
    in.read(buffer.data(), buffer.size());
    if (in.gcount() > 0) EVP_DigestUpdate(ctx.get(), buffer.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw Error(cat(path.string(), ": reading the file failed"));
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &length);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

std::vector<std::filesystem::path> copy_demo_meshes(const std::filesystem::path& from, const std::filesystem::path& to) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(from, ec))
    throw Error(cat(from.string(), ": no such folder; name the folder that holds ", third_party_demo_meshes()[0].file,
                    " and ", third_party_demo_meshes()[1].file, " (in a checkout: ../shared/assets)"));
  // Check everything before writing anything.
  std::vector<std::string> contents;
  for (const auto& m : third_party_demo_meshes()) {
    const fs::path path = from / m.file;
    if (!fs::is_regular_file(path, ec))
      throw Error(cat(path.string(), ": missing; the folder must hold ", m.file, " (", m.origin,
                      "; public source in assets/README.md)"));
    const std::string digest = sha256_of_file(path);
    if (digest != m.sha256)
      throw Error(cat(path.string(), ": differs from the demo's ", m.file, " (SHA-256 ", digest, ", expected ",
                      m.sha256, "); the cow-triceratops project's vertex indices only fit the original file"));
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    contents.push_back(s.str());
  }
  fs::create_directories(to, ec);
  if (ec) throw Error(cat(to.string(), ": cannot create the folder (", ec.message(), ")"));
  std::vector<fs::path> written;
  for (size_t i = 0; i < contents.size(); ++i) {
    const fs::path path = to / third_party_demo_meshes()[i].file;
    write_file_atomically(path, contents[i]);
    written.push_back(path);
  }
  return written;
}

std::optional<std::string> missing_demo_meshes_message(const std::vector<std::filesystem::path>& paths) {
  namespace fs = std::filesystem;
  std::vector<fs::path> missing;
  std::error_code ec;
  for (const auto& p : paths)
    if (find_demo_mesh(p.filename().string()) && !fs::exists(p, ec)) missing.push_back(p);
  if (missing.empty()) return std::nullopt;
  std::string list;
  for (size_t i = 0; i < missing.size(); ++i) list += cat(i ? (i + 1 == missing.size() ? " and " : ", ") : "", missing[i].string());
  const fs::path folder = missing.front().parent_path();
  return cat(missing.size() == 1 ? "the demo mesh " : "the demo meshes ", list, missing.size() == 1 ? " is" : " are",
             " missing: they are public meshes made by others (Viewpoint / Sun Microsystems), not part of the repository. "
             "Their public sources are listed in assets/README.md. Put them in place with `metamorph-cli demo-assets --from "
             "DIR --out ",
             folder.string(), "`, DIR being a folder that holds cow.obj and triceratops.obj (in a checkout: ../shared/assets; "
             "./run.sh and ./test.sh do this for you)");
}

}  // namespace mm
