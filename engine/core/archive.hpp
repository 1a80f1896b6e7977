#pragma once
/// A flat binary archive of plain data in memory, for checkpoints: values are written as their
/// bytes (same build, same machine: a checkpoint is stamped with both and never travels), vectors
/// with their length first. No I/O here; the ensemble puts the bytes in a file
/// (ensemble/realisation/checkpoint.hpp).
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sdem {

class ArchiveWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_standard_layout_v<T> && std::is_trivially_destructible_v<T>,
                  "plain data only (no owned memory)");
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof(T));
  }
  template <class T, class A>
  void vector(const std::vector<T, A>& v) {
    static_assert(std::is_standard_layout_v<T> && std::is_trivially_destructible_v<T>,
                  "plain data only (no owned memory)");
    value<std::uint64_t>(v.size());
    if (!v.empty()) bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    value<std::uint64_t>(s.size());
    bytes_.append(s);
  }
  const std::string& bytes() const noexcept { return bytes_; }

 private:
  std::string bytes_;
};

class ArchiveReader {
 public:
  explicit ArchiveReader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  void value(T& v) {
    static_assert(std::is_standard_layout_v<T> && std::is_trivially_destructible_v<T>,
                  "plain data only (no owned memory)");
    need(sizeof(T));
    std::memcpy(reinterpret_cast<char*>(&v), bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
  }
  template <class T>
  T get() {
    T v{};
    value(v);
    return v;
  }
  template <class T, class A>
  void vector(std::vector<T, A>& v) {
    const auto n = get<std::uint64_t>();
    if (n > (bytes_.size() - pos_) / (sizeof(T) > 0 ? sizeof(T) : 1)) throw std::runtime_error("archive: truncated");
    v.resize(n);
    need(n * sizeof(T));
    if (n > 0) std::memcpy(reinterpret_cast<char*>(v.data()), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  void text(std::string& s) {
    const auto n = get<std::uint64_t>();
    need(n);
    s.assign(bytes_.data() + pos_, n);
    pos_ += n;
  }
  bool done() const noexcept { return pos_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (n > bytes_.size() - pos_) throw std::runtime_error("archive: truncated");
  }
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

}  // namespace sdem
