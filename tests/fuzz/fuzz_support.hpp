#pragma once
// What the fuzz targets share: a reader that turns the fuzzer's bytes into typed fields, and
// require(), which aborts (a crash libFuzzer reports and keeps) when an invariant fails.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

namespace rstar::fuzz {

/// Aborts with the failed invariant: a bug for libFuzzer, not a rejected input.
[[noreturn]] inline void invariant_failed(const char* file, int line, const std::string& what) {
  std::fprintf(stderr, "%s:%d: invariant violated: %s\n", file, line, what.c_str());
  std::abort();
}
#define RSTAR_FUZZ_REQUIRE(cond, what)                                        \
  do {                                                                        \
    if (!(cond)) ::rstar::fuzz::invariant_failed(__FILE__, __LINE__, (what)); \
  } while (false)

/// Reads fields front to back; past the end every read yields zero bytes, so any input is a
/// complete (if dull) structure.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  bool flag() { return (byte() & 1) != 0; }
  /// The raw bytes of a trivially copyable value, little-endian as in memory; bytes past the end
  /// read as zero.
  template <class T>
  T raw() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value{};
    const std::size_t n = std::min(sizeof(T), size_ - pos_);
    if (n > 0) std::memcpy(&value, data_ + pos_, n);
    pos_ += n;
    return value;
  }
  /// Mostly small values, any value sometimes: a first byte below 0x80 is the value itself;
  /// otherwise the next sizeof(T) bytes are. Lets the fuzzer reach both the ordinary and the
  /// extreme without having to guess four bytes at a time.
  template <class T>
  T number() {
    const std::uint8_t b = byte();
    if (b < 0x80) return static_cast<T>(b);
    return raw<T>();
  }
  std::string_view rest() {
    const std::string_view s(reinterpret_cast<const char*>(data_ + pos_), size_ - pos_);
    pos_ = size_;
    return s;
  }
  std::size_t left() const { return size_ - pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace rstar::fuzz
