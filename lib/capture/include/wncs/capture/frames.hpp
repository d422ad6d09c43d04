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
inline constexpr std::uint8_t kDrive = 0x44;  ///< 'D' controller -> plant, value = drive (PWM counts)
inline constexpr std::uint8_t kSpeed = 0x59;  ///< 'Y' plant -> controller, value = speed * speed_scale
inline constexpr std::uint16_t kNoAck = 0xFFFF;
// The controller's event log ([codegen] log = true; docs/protocol.md): seq = the event's seq (kNoAck: none),
// a 32-bit quantity x in ack (low 16 bits) and value (high 16 bits): the controller's clock [ms], or t_m [us].
inline constexpr std::uint8_t kLogTick = 0x54;  ///< 'T' a sampling instant
inline constexpr std::uint8_t kLogRecv = 0x52;  ///< 'R' a speed frame accepted, seq = the drive it acknowledges
inline constexpr std::uint8_t kLogSend = 0x53;  ///< 'S' a drive sent, seq = its seq
inline constexpr std::uint8_t kLogTm = 0x4D;    ///< 'M' t_m [us] after the preceding tick
// The plant node's identification run ([codegen] ident; docs/protocol.md): 'H' once (seq = T [ms], ack = samples,
// value = 1 step / 2 prbs), then 'I' per period (seq = sample k, ack = drive [PWM counts] as int16, value = speed
// * speed_scale).
inline constexpr std::uint8_t kIdentHead = 0x48;  ///< 'H' an identification run starts
inline constexpr std::uint8_t kIdent = 0x49;      ///< 'I' one sample (k, drive, speed)
// The plant node's fail-safe (docs/protocol.md, "Link loss"): seq = the plant's next speed seq, ack = the last drive
// applied before it (kNoAck: none), value = the drive it applies now.
inline constexpr std::uint8_t kSafe = 0x46;  ///< 'F' the plant lost the link and applies its safe drive

struct Frame {
  std::uint8_t type = 0;
  std::uint16_t seq = 0;
  std::uint16_t ack = kNoAck;
  std::int16_t value = 0;
  bool operator==(const Frame&) const = default;
};
/// The 32-bit quantity of a log frame (ack low, value high).
inline std::uint32_t log_value(const Frame& f) {
  return static_cast<std::uint32_t>(f.ack) | (static_cast<std::uint32_t>(static_cast<std::uint16_t>(f.value)) << 16);
}

/// CRC-8/SMBUS: polynomial 0x07, initial 0, no reflection, no final xor.
std::uint8_t crc8(std::span<const std::uint8_t> bytes);
/// The wire bytes of `f`.
std::array<std::uint8_t, kFrameLen> encode(const Frame& f);

struct DecoderStats {
  std::uint64_t bytes = 0;    ///< bytes fed
  std::uint64_t frames = 0;   ///< frames with a matching CRC and a known type (returned)
  std::uint64_t bad_crc = 0;  ///< 9-byte candidates whose CRC did not match (dropped)
  std::uint64_t unknown = 0;  ///< frames with a matching CRC but an unknown type (dropped)
  std::uint64_t skipped = 0;  ///< bytes outside any frame (hunting for the sync byte)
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
