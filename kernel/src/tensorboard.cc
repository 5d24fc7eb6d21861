// SPDX-License-Identifier: MIT
// TFRecord framing, CRC32C and hand-encoded Event protobufs.
#include "tensorboard.h"

#include <unistd.h>

#include <boost/crc.hpp>

#include <array>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

// protobuf wire format: varints, tags, length-delimited fields
void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}
void put_tag(std::vector<std::uint8_t>& out, int field, int wire) { put_varint(out, (field << 3) | wire); }
void put_bytes(std::vector<std::uint8_t>& out, int field, const void* p, std::size_t n) {
  put_tag(out, field, 2);
  put_varint(out, n);
  const auto* b = static_cast<const std::uint8_t*>(p);
  out.insert(out.end(), b, b + n);
}
template <typename T>
void put_fixed(std::vector<std::uint8_t>& out, int field, int wire, T v) {
  put_tag(out, field, wire);
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

// Event { wall_time = 1 (double); step = 2 (int64); file_version = 3; summary = 5 }
std::vector<std::uint8_t> event_header(double wall_time, std::int64_t step) {
  std::vector<std::uint8_t> e;
  put_fixed(e, 1, 1, wall_time);
  put_tag(e, 2, 0);
  put_varint(e, static_cast<std::uint64_t>(step));
  return e;
}

std::vector<std::uint8_t> scalar_event(const ScalarEvent& s) {
  // Summary.Value { tag = 1; simple_value = 2 (float) }, Summary { repeated value = 1 }
  std::vector<std::uint8_t> value, summary;
  put_bytes(value, 1, s.tag.data(), s.tag.size());
  put_fixed(value, 2, 5, s.value);
  put_bytes(summary, 1, value.data(), value.size());
  auto e = event_header(s.wall_time, s.step);
  put_bytes(e, 5, summary.data(), summary.size());
  return e;
}

// a minimal reader over one message's bytes
struct Reader {
  const std::uint8_t* p;
  const std::uint8_t* end;
  bool done() const { return p >= end; }
  std::uint64_t varint() {
    std::uint64_t v = 0;
    for (int shift = 0; p < end && shift < 64; shift += 7) {
      const std::uint8_t b = *p++;
      v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    throw std::runtime_error("truncated varint");
  }
  template <typename T>
  T fixed() {
    if (end - p < static_cast<std::ptrdiff_t>(sizeof(T))) throw std::runtime_error("truncated field");
    T v;
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    return v;
  }
  Reader sub() {
    const auto n = varint();
    if (static_cast<std::uint64_t>(end - p) < n) throw std::runtime_error("truncated message");
    Reader r{p, p + n};
    p += n;
    return r;
  }
  void skip(int wire) {
    if (wire == 0) varint();
    else if (wire == 1) p += 8;
    else if (wire == 2) sub();
    else if (wire == 5) p += 4;
    else throw std::runtime_error("unsupported wire type");
  }
};

// Appends the event's scalars to `out`; returns its file_version ("" when it has none).
std::string parse_event(Reader r, std::vector<ScalarEvent>& out) {
  std::string file_version;
  double wall = 0;
  std::int64_t step = 0;
  std::vector<ScalarEvent> values;
  while (!r.done()) {
    const auto key = r.varint();
    const int field = static_cast<int>(key >> 3), wire = static_cast<int>(key & 7);
    if (field == 1 && wire == 1) wall = r.fixed<double>();
    else if (field == 2 && wire == 0) step = static_cast<std::int64_t>(r.varint());
    else if (field == 3 && wire == 2) {
      Reader v = r.sub();
      file_version.assign(reinterpret_cast<const char*>(v.p), static_cast<std::size_t>(v.end - v.p));
    } else if (field == 5 && wire == 2) {
      Reader summary = r.sub();
      while (!summary.done()) {
        const auto skey = summary.varint();
        if ((skey >> 3) != 1 || (skey & 7) != 2) {
          summary.skip(static_cast<int>(skey & 7));
          continue;
        }
        Reader value = summary.sub();
        ScalarEvent s;
        while (!value.done()) {
          const auto vkey = value.varint();
          if (vkey == ((1 << 3) | 2)) {
            Reader t = value.sub();
            s.tag.assign(reinterpret_cast<const char*>(t.p), static_cast<std::size_t>(t.end - t.p));
          } else if (vkey == ((2 << 3) | 5)) {
            s.value = value.fixed<float>();
          } else {
            value.skip(static_cast<int>(vkey & 7));
          }
        }
        values.push_back(std::move(s));
      }
    } else {
      r.skip(wire);
    }
  }
  for (auto& v : values) {
    v.wall_time = wall;
    v.step = step;
    out.push_back(std::move(v));
  }
  return file_version;
}

}  // namespace

std::uint32_t crc32c(const std::uint8_t* data, std::size_t n) {
  // Castagnoli's polynomial, reflected, all ones in and out (Boost.CRC)
  boost::crc_optimal<32, 0x1EDC6F41, 0xFFFFFFFF, 0xFFFFFFFF, true, true> crc;
  crc.process_bytes(data, n);
  return crc.checksum();
}

std::uint32_t masked_crc32c(const std::uint8_t* data, std::size_t n) {
  const std::uint32_t c = crc32c(data, n);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

EventWriter::EventWriter(const fs::path& dir, std::int64_t keep_until_step) {
  std::vector<ScalarEvent> carried;
  std::vector<fs::path> old;
  if (keep_until_step >= 0) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().filename().string().rfind("events.out.tfevents.", 0) != 0) continue;
      old.push_back(e.path());
      try {
        for (auto& s : read_scalar_events(e.path()))
          if (s.step <= keep_until_step) carried.push_back(std::move(s));
      } catch (const std::runtime_error&) {
        // a file cut short by a kill: keep what read back before the damage
      }
    }
  }
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  path_ = dir / ("events.out.tfevents." + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(now).count()) +
                 "." + host + "." + std::to_string(::getpid()));
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot write " + path_.string());
  auto version = event_header(std::chrono::duration<double>(now).count(), 0);
  const std::string v = "brain.Event:2";
  put_bytes(version, 3, v.data(), v.size());
  write_record(version);
  for (const auto& s : carried) write_record(scalar_event(s));
  flush();
  for (const auto& p : old)
    if (p != path_) fs::remove(p);
}

EventWriter::~EventWriter() {
  if (file_) std::fclose(file_);
}

void EventWriter::write_record(const std::vector<std::uint8_t>& data) {
  const std::uint64_t len = data.size();
  std::uint8_t len_bytes[8];
  std::memcpy(len_bytes, &len, 8);
  const std::uint32_t len_crc = masked_crc32c(len_bytes, 8), data_crc = masked_crc32c(data.data(), data.size());
  std::fwrite(len_bytes, 1, 8, file_);
  std::fwrite(&len_crc, 4, 1, file_);
  std::fwrite(data.data(), 1, data.size(), file_);
  std::fwrite(&data_crc, 4, 1, file_);
}

void EventWriter::add_scalar(const std::string& tag, std::int64_t step, float value, double wall_time) {
  write_record(scalar_event({wall_time, step, tag, value}));
}

void EventWriter::flush() { std::fflush(file_); }

std::vector<ScalarEvent> read_scalar_events(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<ScalarEvent> out;
  std::size_t pos = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(file.string() + ": record at byte " + std::to_string(pos) + ": " + what);
  };
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 12) fail("truncated header");
    std::uint64_t len;
    std::uint32_t len_crc, data_crc;
    std::memcpy(&len, bytes.data() + pos, 8);
    std::memcpy(&len_crc, bytes.data() + pos + 8, 4);
    if (len_crc != masked_crc32c(bytes.data() + pos, 8)) fail("length CRC mismatch");
    if (bytes.size() - pos - 12 < len + 4) fail("truncated data");
    const std::uint8_t* data = bytes.data() + pos + 12;
    std::memcpy(&data_crc, data + len, 4);
    if (data_crc != masked_crc32c(data, len)) fail("data CRC mismatch");
    std::string version;
    try {
      version = parse_event(Reader{data, data + len}, out);
    } catch (const std::runtime_error& e) {
      fail(e.what());
    }
    if (pos == 0 && version != "brain.Event:2") fail("the first record is not file_version \"brain.Event:2\"");
    pos += 12 + len + 4;
  }
  return out;
}

}  // namespace xplore::kernel
