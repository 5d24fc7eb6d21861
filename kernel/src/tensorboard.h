// SPDX-License-Identifier: MIT
// TensorBoard scalar event files, written (and read back) without TensorFlow: TFRecord
// framing with masked CRC32C, and the few protobuf fields of Event and Summary by hand.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace xplore::kernel {

// CRC-32C (Castagnoli), and TFRecord's masked form of it.
std::uint32_t crc32c(const std::uint8_t* data, std::size_t n);
std::uint32_t masked_crc32c(const std::uint8_t* data, std::size_t n);

// One scalar as TensorBoard stores it.
struct ScalarEvent {
  double wall_time = 0;
  std::int64_t step = 0;
  std::string tag;
  float value = 0;
};

// Writes events.out.tfevents.* into a run folder: the file_version record first, then one
// record per scalar. Flushed after every batch of scalars.
class EventWriter {
 public:
  // Opens a new event file in `dir`. With `keep_until_step` >= 0, the scalars of earlier
  // event files in `dir` up to that step are carried into the new file and the old files
  // removed (a resumed run continues the step axis without duplicates).
  explicit EventWriter(const std::filesystem::path& dir, std::int64_t keep_until_step = -1);
  ~EventWriter();
  EventWriter(const EventWriter&) = delete;
  EventWriter& operator=(const EventWriter&) = delete;

  void add_scalar(const std::string& tag, std::int64_t step, float value, double wall_time);
  void flush();
  const std::filesystem::path& path() const { return path_; }

 private:
  void write_record(const std::vector<std::uint8_t>& data);
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
};

// Reads every scalar of an event file; throws std::runtime_error on a bad length or CRC,
// naming the file and the record's offset.
std::vector<ScalarEvent> read_scalar_events(const std::filesystem::path& file);

}  // namespace xplore::kernel
