#include "ensemble/realisation/checkpoint.hpp"

#include "engine/core/error.hpp"
#include "engine/core/physics_version.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

namespace sdem {
namespace {

constexpr char kMagic[8] = {'S', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kFormat =
    4;  // 4: seconds per stage; 3: a stage cursor per kind of stage; 2: R*, m*, stiffness and damping per pair

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string header(const CheckpointSettings& s, const CheckpointKey& k) {
  ArchiveWriter a;
  a.value(kMagic);
  a.value(kFormat);
  a.value(kPhysicsVersion);
  a.text(SDEM_BUILD_ID);
  a.text(s.study);
  a.value(k.case_index);
  a.value(k.replicate);
  a.value(k.seed);
  return a.bytes();
}

}  // namespace

std::string checkpoint_directory(const std::string& database) { return database + ".checkpoints"; }

std::string checkpoint_path(const CheckpointSettings& s, const CheckpointKey& k) {
  return s.directory + "/case" + std::to_string(k.case_index) + "-replicate" + std::to_string(k.replicate) + ".ckpt";
}

void write_checkpoint(const CheckpointSettings& s, const CheckpointKey& k, const std::string& payload) {
  std::filesystem::create_directories(s.directory);
  ArchiveWriter tail;
  std::string bytes = header(s, k);
  tail.value<std::uint64_t>(payload.size());
  bytes += tail.bytes();
  bytes += payload;
  ArchiveWriter sum;
  sum.value(fnv1a(bytes));
  bytes += sum.bytes();
  const std::string path = checkpoint_path(s, k), temporary = path + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw RunFailure("checkpoint: cannot write " + temporary);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) {
      ::close(fd);
      ::unlink(temporary.c_str());
      throw RunFailure("checkpoint: write to " + temporary + " failed (disk full?)");
    }
    done += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced || std::rename(temporary.c_str(), path.c_str()) != 0) {
    ::unlink(temporary.c_str());
    throw RunFailure("checkpoint: cannot put " + path + " in place");
  }
}

std::optional<std::string> read_checkpoint(const CheckpointSettings& s, const CheckpointKey& k) {
  const std::string path = checkpoint_path(s, k);
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  auto reject = [&](const std::string& why) -> std::optional<std::string> {
    std::fprintf(stderr, "sdem run: warning: ignoring checkpoint %s (%s); case %d replicate %d starts again\n",
                 path.c_str(), why.c_str(), k.case_index, k.replicate);
    return std::nullopt;
  };
  if (bytes.size() < sizeof(kMagic) + 16 || bytes.compare(0, sizeof(kMagic), kMagic, sizeof(kMagic)) != 0)
    return reject("not a checkpoint");
  const std::string body = bytes.substr(0, bytes.size() - 8);
  std::uint64_t sum = 0;
  ArchiveReader(bytes.substr(bytes.size() - 8)).value(sum);
  if (sum != fnv1a(body)) return reject("checksum mismatch: damaged");
  try {
    ArchiveReader a(body);
    char magic[8];
    a.value(magic);
    if (a.get<std::uint32_t>() != kFormat) return reject("another checkpoint format");
    if (a.get<int>() != kPhysicsVersion) return reject("another physics identity");
    std::string build, study;
    a.text(build);
    if (build != SDEM_BUILD_ID) return reject("written by another build: " + build);
    a.text(study);
    if (study != s.study) return reject("another case: the study changed beyond its counts and notes");
    if (a.get<int>() != k.case_index || a.get<int>() != k.replicate || a.get<std::uint64_t>() != k.seed)
      return reject("another realisation");
    const auto n = a.get<std::uint64_t>();
    const std::string head = header(s, k);
    if (head.size() + 8 + n != body.size()) return reject("truncated");
    return body.substr(head.size() + 8);
  } catch (const std::exception& e) {
    return reject(e.what());
  }
}

void remove_checkpoint(const CheckpointSettings& s, const CheckpointKey& k) {
  std::error_code ec;
  std::filesystem::remove(checkpoint_path(s, k), ec);
}

int remove_checkpoints(const std::string& directory) {
  std::error_code ec;
  if (!std::filesystem::is_directory(directory, ec)) return 0;
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(directory, ec))
    if (f.path().extension() == ".ckpt" || f.path().extension() == ".tmp") n += std::filesystem::remove(f.path(), ec);
  std::filesystem::remove(directory, ec);
  return n;
}

}  // namespace sdem
