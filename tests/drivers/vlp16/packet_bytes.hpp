#pragma once
// Hand-built VLP-16 datagrams for the tests, written byte by byte at the offsets
// of docs/hil_wire.md (the numbers are the contract's, on purpose not the
// driver's constants): data packet 1206 bytes, block k at 100 k (`FF EE`, azimuth
// uint16 LE in 0.01 deg, 32 records of distance uint16 LE in 2 mm + reflectivity),
// timestamp uint32 LE at 1200, return mode at 1204, product id at 1205;
// position packet 512 bytes, timestamp at 198, PPS at 202, NMEA from 206.

#include <cstdint>
#include <string>
#include <vector>

namespace waco::drivers::vlp16::test {

inline void PutU16Le(std::vector<std::uint8_t>& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v & 0xFF);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}

inline void PutU32Le(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

struct DataBytes {
  std::vector<std::uint8_t> b = std::vector<std::uint8_t>(1206, 0);

  // Every block flagged FF EE at azimuth 0, strongest return, VLP-16.
  DataBytes() {
    for (int k = 0; k < 12; ++k) SetBlock(k, 0);
    b[1204] = 0x37;
    b[1205] = 0x22;
  }
  void SetBlock(int k, std::uint16_t azimuth_centideg) {
    b[100 * k + 0] = 0xFF;
    b[100 * k + 1] = 0xEE;
    PutU16Le(b, 100 * k + 2, azimuth_centideg);
  }
  void SetRecord(int k, int r, std::uint16_t distance_2mm, std::uint8_t reflectivity) {
    PutU16Le(b, 100 * k + 4 + 3 * r, distance_2mm);
    b[100 * k + 4 + 3 * r + 2] = reflectivity;
  }
  void SetAllRecords(std::uint16_t distance_2mm, std::uint8_t reflectivity) {
    for (int k = 0; k < 12; ++k)
      for (int r = 0; r < 32; ++r) SetRecord(k, r, distance_2mm, reflectivity);
  }
  void SetTimestamp(std::uint32_t us_past_hour) { PutU32Le(b, 1200, us_past_hour); }
};

inline std::vector<std::uint8_t> PositionBytes(std::uint32_t us_past_hour, std::uint8_t pps,
                                               const std::string& nmea_with_crlf) {
  std::vector<std::uint8_t> b(512, 0);
  PutU32Le(b, 198, us_past_hour);
  b[202] = pps;
  for (std::size_t i = 0; i < nmea_with_crlf.size() && 206 + i < b.size(); ++i)
    b[206 + i] = static_cast<std::uint8_t>(nmea_with_crlf[i]);
  return b;
}

}  // namespace waco::drivers::vlp16::test
