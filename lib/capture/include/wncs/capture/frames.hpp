#pragma once
/// @file frames.hpp
/// The 9-byte frames of docs/protocol.md (sync 0xA5, type, seq, ack, value little-endian, CRC-8/SMBUS
/// over bytes 1..7), decoded from a byte stream as the firmware's parser does (wncs_protocol.c): a frame
/// whose CRC does not match is counted and dropped, and decoding restarts at the next sync byte inside it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace wncs::capture {

inline constexpr std::uint8_t kSync = 0xA5;
inline constexpr std::size_t kFrameLen = 9;
inline constexpr std::uint8_t kDrive = 0x44;   ///< 'D' controller -> plant, value = drive (PWM counts)
inline constexpr std::uint8_t kSpeed = 0x59;   ///< 'Y' plant -> controller, value = speed * speed_scale
inline constexpr std::uint16_t kNoAck = 0xFFFF;

struct Frame {
  std::uint8_t type = 0;
  std::uint16_t seq = 0;
  std::uint16_t ack = kNoAck;
  std::int16_t value = 0;
  bool operator==(const Frame&) const = default;
};

/// CRC-8/SMBUS: polynomial 0x07, initial 0, no reflection, no final xor.
std::uint8_t crc8(std::span<const std::uint8_t> bytes);
/// The wire bytes of `f`.
std::array<std::uint8_t, kFrameLen> encode(const Frame& f);

struct DecoderStats {
  std::uint64_t bytes = 0;      ///< bytes fed
  std::uint64_t frames = 0;     ///< frames with a matching CRC and a known type (returned)
  std::uint64_t bad_crc = 0;    ///< 9-byte candidates whose CRC did not match (dropped)
  std::uint64_t unknown = 0;    ///< frames with a matching CRC but an unknown type (dropped)
  std::uint64_t skipped = 0;    ///< bytes outside any frame (hunting for the sync byte)
};

/// Streaming decoder; feed any chunks, frames come out in stream order.
class Decoder {
 public:
  /// Decode `bytes`, appending every good frame to `out`.
  void feed(std::span<const std::uint8_t> bytes, std::vector<Frame>& out);
  const DecoderStats& stats() const { return stats_; }
  /// Bytes of an incomplete frame held at the end of the stream so far.
  std::size_t pending() const { return n_; }

 private:
  std::array<std::uint8_t, kFrameLen> buf_{};
  std::size_t n_ = 0;
  DecoderStats stats_;
};

}  // namespace wncs::capture
