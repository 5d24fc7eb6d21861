// SPDX-License-Identifier: MIT
// Checkpoint archives: named, typed entries with a checksum, written and read whole.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace xplore {

class Rng;

class ArchiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~ArchiveError() override;  // out of line: the type's identity lives in libxplore_sdk
};

// Collects entries under "scope/name" keys. Components write into the scope the kernel
// gives them and never see other components' entries.
class ArchiveWriter {
 public:
  ArchiveWriter();

  void put_floats(std::string_view name, std::span<const float> values);
  void put_doubles(std::string_view name, std::span<const double> values);
  void put_u64s(std::string_view name, std::span<const std::uint64_t> values);
  void put_u64(std::string_view name, std::uint64_t value) { put_u64s(name, {&value, 1}); }
  void put_f64(std::string_view name, double value) { put_doubles(name, {&value, 1}); }
  void put_string(std::string_view name, std::string_view value);
  void put_rng(std::string_view name, const Rng& rng);

  // A writer whose keys are prefixed with "prefix/"; shares this writer's storage.
  ArchiveWriter scope(std::string_view prefix);

  // The whole archive: magic, entry table, data, CRC-32 of everything before it.
  std::vector<std::uint8_t> serialize() const;

 private:
  struct Store;
  ArchiveWriter(std::shared_ptr<Store> store, std::string prefix);
  void put_raw(std::string_view name, std::uint8_t type, const void* data, std::size_t bytes);
  std::shared_ptr<Store> store_;
  std::string prefix_;
  friend class ArchiveReader;
};

// Reads an archive; every read checks the entry exists with the expected type and size and
// throws ArchiveError naming the key otherwise.
class ArchiveReader {
 public:
  // Parses and verifies the checksum; throws ArchiveError on a corrupt or truncated input.
  static ArchiveReader parse(std::span<const std::uint8_t> bytes);
  // Reads what a writer holds, without a byte round trip (tests, in-memory copies).
  static ArchiveReader from(const ArchiveWriter& writer);

  bool has(std::string_view name) const;
  // Fills `out` exactly; the stored entry must have out.size() values.
  void get_floats(std::string_view name, std::span<float> out) const;
  void get_doubles(std::string_view name, std::span<double> out) const;
  void get_u64s(std::string_view name, std::span<std::uint64_t> out) const;
  std::vector<float> get_float_vector(std::string_view name) const;
  std::vector<double> get_double_vector(std::string_view name) const;
  std::uint64_t get_u64(std::string_view name) const;
  double get_f64(std::string_view name) const;
  std::string get_string(std::string_view name) const;
  void get_rng(std::string_view name, Rng& rng) const;

  ArchiveReader scope(std::string_view prefix) const;

 private:
  struct Entry {
    std::uint8_t type;
    std::vector<std::uint8_t> bytes;
  };
  using Map = std::map<std::string, Entry, std::less<>>;
  const Entry& entry(std::string_view name, std::uint8_t type, std::size_t elem_size) const;
  std::shared_ptr<const Map> entries_;
  std::string prefix_;
};

// CRC-32 (IEEE, zlib's) of a byte range; `seed` is the CRC of the bytes before it.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t seed = 0);

}  // namespace xplore
