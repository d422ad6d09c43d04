#include "wncs/capture/frames.hpp"

namespace wncs::capture {

std::uint8_t crc8(std::span<const std::uint8_t> bytes) {
  std::uint8_t crc = 0;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) crc = static_cast<std::uint8_t>((crc & 0x80u) ? (crc << 1) ^ 0x07u : crc << 1);
  }
  return crc;
}

std::array<std::uint8_t, kFrameLen> encode(const Frame& f) {
  const auto v = static_cast<std::uint16_t>(f.value);
  std::array<std::uint8_t, kFrameLen> w{kSync,
                                        f.type,
                                        static_cast<std::uint8_t>(f.seq & 0xFFu),
                                        static_cast<std::uint8_t>(f.seq >> 8),
                                        static_cast<std::uint8_t>(f.ack & 0xFFu),
                                        static_cast<std::uint8_t>(f.ack >> 8),
                                        static_cast<std::uint8_t>(v & 0xFFu),
                                        static_cast<std::uint8_t>(v >> 8),
                                        0};
  w[8] = crc8(std::span(w).subspan(1, kFrameLen - 2));
  return w;
}

void Decoder::feed(std::span<const std::uint8_t> bytes, std::vector<Frame>& out) {
  for (std::uint8_t byte : bytes) {
    ++stats_.bytes;
    if (n_ == 0 && byte != kSync) {
      ++stats_.skipped;
      continue;
    }
    buf_[n_++] = byte;
    if (n_ < kFrameLen) continue;
    if (crc8(std::span(buf_).subspan(1, kFrameLen - 2)) == buf_[kFrameLen - 1]) {
      Frame f;
      f.type = buf_[1];
      f.seq = static_cast<std::uint16_t>(buf_[2] | (buf_[3] << 8));
      f.ack = static_cast<std::uint16_t>(buf_[4] | (buf_[5] << 8));
      f.value = static_cast<std::int16_t>(static_cast<std::uint16_t>(buf_[6] | (buf_[7] << 8)));
      n_ = 0;
      if (f.type == kDrive || f.type == kSpeed || f.type == kLogTick || f.type == kLogRecv || f.type == kLogSend ||
          f.type == kLogTm || f.type == kIdentHead || f.type == kIdent || f.type == kSafe) {
        ++stats_.frames;
        out.push_back(f);
      } else {
        ++stats_.unknown;
      }
      continue;
    }
    // Corrupt: count it and restart at the next sync byte inside the 9 bytes (as wncs_protocol.c does).
    ++stats_.bad_crc;
    std::size_t i = 1;
    while (i < kFrameLen && buf_[i] != kSync) ++i;
    stats_.skipped += i;  // the bytes given up (their frame was bad)
    std::size_t j = 0;
    for (; i + j < kFrameLen; ++j) buf_[j] = buf_[i + j];
    n_ = j;
  }
}

}  // namespace wncs::capture
