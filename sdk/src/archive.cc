// SPDX-License-Identifier: MIT
// Checkpoint archives: a typed key-value table with a CRC-32 over the whole file.
#include "xplore/archive.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "xplore/rng.h"

namespace xplore {
namespace {

enum EntryType : std::uint8_t { kFloats = 1, kDoubles = 2, kU64s = 3, kString = 4 };
constexpr char kMagic[8] = {'X', 'P', 'L', 'O', 'R', 'E', 'A', '1'};

const char* type_name(std::uint8_t t) {
  switch (t) {
    case kFloats: return "float32 array";
    case kDoubles: return "float64 array";
    case kU64s: return "uint64 array";
    case kString: return "string";
  }
  return "unknown";
}

void append(std::vector<std::uint8_t>& out, const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  out.insert(out.end(), b, b + n);
}

template <typename T>
void append_pod(std::vector<std::uint8_t>& out, T v) {
  append(out, &v, sizeof v);
}

}  // namespace

ArchiveError::~ArchiveError() = default;

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t seed) {
  // zlib's, in pieces its uInt length can hold
  uLong c = seed;
  for (std::size_t at = 0; at < bytes.size();) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1u << 30);
    c = ::crc32(c, bytes.data() + at, static_cast<uInt>(n));
    at += n;
  }
  return static_cast<std::uint32_t>(c);
}

struct ArchiveWriter::Store {
  std::map<std::string, std::pair<std::uint8_t, std::vector<std::uint8_t>>, std::less<>> entries;
};

ArchiveWriter::ArchiveWriter() : store_(std::make_shared<Store>()) {}

ArchiveWriter::ArchiveWriter(std::shared_ptr<Store> store, std::string prefix)
    : store_(std::move(store)), prefix_(std::move(prefix)) {}

ArchiveWriter ArchiveWriter::scope(std::string_view prefix) {
  return ArchiveWriter(store_, prefix_ + std::string(prefix) + "/");
}

void ArchiveWriter::put_raw(std::string_view name, std::uint8_t type, const void* data, std::size_t bytes) {
  std::string key = prefix_ + std::string(name);
  auto& e = store_->entries[key];
  e.first = type;
  const auto* b = static_cast<const std::uint8_t*>(data);
  e.second.assign(b, b + bytes);
}

void ArchiveWriter::put_floats(std::string_view name, std::span<const float> v) {
  put_raw(name, kFloats, v.data(), v.size_bytes());
}
void ArchiveWriter::put_doubles(std::string_view name, std::span<const double> v) {
  put_raw(name, kDoubles, v.data(), v.size_bytes());
}
void ArchiveWriter::put_u64s(std::string_view name, std::span<const std::uint64_t> v) {
  put_raw(name, kU64s, v.data(), v.size_bytes());
}
void ArchiveWriter::put_string(std::string_view name, std::string_view v) {
  put_raw(name, kString, v.data(), v.size());
}
void ArchiveWriter::put_rng(std::string_view name, const Rng& rng) {
  const std::uint64_t s[2] = {rng.state().key, rng.state().counter};
  put_u64s(name, s);
}

// Layout: magic[8], u64 entry count, then per entry: u32 key length, key, u8 type,
// u64 byte length, bytes; then u32 CRC-32 of everything before it. Little-endian.
std::vector<std::uint8_t> ArchiveWriter::serialize() const {
  std::vector<std::uint8_t> out;
  append(out, kMagic, sizeof kMagic);
  append_pod<std::uint64_t>(out, store_->entries.size());
  for (const auto& [key, e] : store_->entries) {
    append_pod<std::uint32_t>(out, static_cast<std::uint32_t>(key.size()));
    append(out, key.data(), key.size());
    append_pod<std::uint8_t>(out, e.first);
    append_pod<std::uint64_t>(out, e.second.size());
    append(out, e.second.data(), e.second.size());
  }
  append_pod<std::uint32_t>(out, crc32(out));
  return out;
}

ArchiveReader ArchiveReader::from(const ArchiveWriter& writer) {
  auto map = std::make_shared<Map>();
  for (const auto& [key, e] : writer.store_->entries) (*map)[key] = Entry{e.first, e.second};
  ArchiveReader r;
  r.entries_ = std::move(map);
  return r;
}

namespace {

// Whether the entry table, read without trusting the checksum, runs past the end of the
// `n` bytes: what a file cut short looks like (as against one with changed bytes).
bool entries_run_past_end(std::span<const std::uint8_t> bytes) {
  const std::size_t n = bytes.size();
  std::size_t pos = sizeof kMagic;
  auto skip = [&](std::uint64_t k) {
    if (k > n - pos) return false;
    pos += static_cast<std::size_t>(k);
    return true;
  };
  auto read = [&](void* dst, std::size_t k) {
    if (k > n - pos) return false;
    std::memcpy(dst, bytes.data() + pos, k);
    pos += k;
    return true;
  };
  std::uint64_t count = 0;
  if (!read(&count, 8)) return true;
  for (std::uint64_t i = 0; i < count; ++i) {
    std::uint32_t klen = 0;
    std::uint8_t type = 0;
    std::uint64_t blen = 0;
    if (!read(&klen, 4) || !skip(klen) || !read(&type, 1) || !read(&blen, 8) || !skip(blen)) return true;
  }
  return n - pos < 4;  // no room left for the checksum
}

}  // namespace

ArchiveReader ArchiveReader::parse(std::span<const std::uint8_t> bytes) {
  const std::size_t n = bytes.size();
  if (n < sizeof kMagic + 8 + 4) throw ArchiveError("archive truncated: " + std::to_string(n) + " bytes is shorter than a header");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) throw ArchiveError("not an Xplore archive (bad magic)");
  std::uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + n - 4, 4);
  const std::uint32_t actual_crc = crc32(bytes.first(n - 4));
  if (stored_crc != actual_crc) {
    if (entries_run_past_end(bytes))
      throw ArchiveError("archive truncated: its entries run past the end of its " + std::to_string(n) + " bytes");
    throw ArchiveError("archive corrupt: checksum mismatch (its bytes were changed after it was written)");
  }

  std::size_t pos = sizeof kMagic;
  // pos <= n - 4 holds throughout, so n - 4 - pos cannot wrap; pos + k could, for a
  // length near 2^64 in a damaged (or hand-made) file whose checksum still matches
  auto need = [&](std::uint64_t k) {
    if (k > n - 4 - pos) throw ArchiveError("archive corrupt: entry runs past the end at byte " + std::to_string(pos));
  };
  auto read = [&](void* dst, std::size_t k) {
    need(k);
    std::memcpy(dst, bytes.data() + pos, k);
    pos += k;
  };
  std::uint64_t count;
  read(&count, 8);
  auto map = std::make_shared<Map>();
  for (std::uint64_t i = 0; i < count; ++i) {
    std::uint32_t klen;
    read(&klen, 4);
    need(klen);
    std::string key(reinterpret_cast<const char*>(bytes.data() + pos), klen);
    pos += klen;
    Entry e;
    read(&e.type, 1);
    std::uint64_t blen;
    read(&blen, 8);
    need(blen);
    e.bytes.assign(bytes.data() + pos, bytes.data() + pos + blen);
    pos += blen;
    (*map)[std::move(key)] = std::move(e);
  }
  if (pos != n - 4) throw ArchiveError("archive corrupt: trailing bytes after the last entry");
  ArchiveReader r;
  r.entries_ = std::move(map);
  return r;
}

ArchiveReader ArchiveReader::scope(std::string_view prefix) const {
  ArchiveReader r = *this;
  r.prefix_ = prefix_ + std::string(prefix) + "/";
  return r;
}

bool ArchiveReader::has(std::string_view name) const {
  return entries_ && entries_->count(prefix_ + std::string(name)) != 0;
}

const ArchiveReader::Entry& ArchiveReader::entry(std::string_view name, std::uint8_t type, std::size_t elem) const {
  const std::string key = prefix_ + std::string(name);
  if (!entries_) throw ArchiveError("archive is empty; no entry '" + key + "'");
  auto it = entries_->find(key);
  if (it == entries_->end()) throw ArchiveError("archive has no entry '" + key + "'");
  if (it->second.type != type)
    throw ArchiveError("archive entry '" + key + "' is a " + type_name(it->second.type) + ", expected a " + type_name(type));
  if (it->second.bytes.size() % elem != 0) throw ArchiveError("archive entry '" + key + "' has a size that is not a whole number of values");
  return it->second;
}

namespace {
template <typename T>
void copy_exact(const std::vector<std::uint8_t>& bytes, std::span<T> out, const std::string& key) {
  if (bytes.size() != out.size_bytes())
    throw ArchiveError("archive entry '" + key + "' holds " + std::to_string(bytes.size() / sizeof(T)) +
                       " values, expected " + std::to_string(out.size()));
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
}
}  // namespace

void ArchiveReader::get_floats(std::string_view name, std::span<float> out) const {
  copy_exact(entry(name, kFloats, 4).bytes, out, prefix_ + std::string(name));
}
void ArchiveReader::get_doubles(std::string_view name, std::span<double> out) const {
  copy_exact(entry(name, kDoubles, 8).bytes, out, prefix_ + std::string(name));
}
void ArchiveReader::get_u64s(std::string_view name, std::span<std::uint64_t> out) const {
  copy_exact(entry(name, kU64s, 8).bytes, out, prefix_ + std::string(name));
}
std::vector<float> ArchiveReader::get_float_vector(std::string_view name) const {
  const auto& b = entry(name, kFloats, 4).bytes;
  std::vector<float> v(b.size() / 4);
  if (!v.empty()) std::memcpy(v.data(), b.data(), b.size());
  return v;
}
std::vector<double> ArchiveReader::get_double_vector(std::string_view name) const {
  const auto& b = entry(name, kDoubles, 8).bytes;
  std::vector<double> v(b.size() / 8);
  if (!v.empty()) std::memcpy(v.data(), b.data(), b.size());
  return v;
}
std::uint64_t ArchiveReader::get_u64(std::string_view name) const {
  std::uint64_t v;
  get_u64s(name, {&v, 1});
  return v;
}
double ArchiveReader::get_f64(std::string_view name) const {
  double v;
  get_doubles(name, {&v, 1});
  return v;
}
std::string ArchiveReader::get_string(std::string_view name) const {
  const auto& b = entry(name, kString, 1).bytes;
  return std::string(b.begin(), b.end());
}
void ArchiveReader::get_rng(std::string_view name, Rng& rng) const {
  std::uint64_t s[2];
  get_u64s(name, s);
  rng.set_state({s[0], s[1]});
}

}  // namespace xplore
