// The VLP-16 codec against hand-built bytes (docs/hil_wire.md, "Velodyne VLP-16").

#include "waco/drivers/vlp16/vlp16_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "packet_bytes.hpp"

namespace waco::drivers::vlp16 {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

DataPacket DecodeOk(const std::vector<std::uint8_t>& b) {
  DataPacket p;
  EXPECT_EQ(DecodeDataPacket(b.data(), b.size(), &p), DecodeStatus::kOk);
  return p;
}

// Azimuth of a point from its coordinates: clockwise from +x seen from above.
double AzimuthOf(const FiringPoint& p) {
  double a = std::atan2(-p.y_m, p.x_m);
  return a < 0 ? a + 2 * kPi : a;
}

TEST(Vlp16Protocol, DecodesFieldsAtTheContractsOffsets) {
  std::vector<std::uint8_t> b(1206, 0);
  for (int k = 0; k < 12; ++k) {
    b[100 * k] = 0xFF;
    b[100 * k + 1] = 0xEE;
  }
  // Block 0: azimuth 90.00 deg = 9000 = 0x2328; record 1 = 10.000 m = 5000 x 2 mm = 0x1388, reflectivity 100.
  b[2] = 0x28;
  b[3] = 0x23;
  b[7] = 0x88;
  b[8] = 0x13;
  b[9] = 100;
  // Block 11, record 31 (the last): 0x0102 x 2 mm, reflectivity 255.
  b[1100 + 4 + 93] = 0x02;
  b[1100 + 4 + 94] = 0x01;
  b[1100 + 4 + 95] = 255;
  // Timestamp 0x12345678 us, strongest return, VLP-16.
  b[1200] = 0x78;
  b[1201] = 0x56;
  b[1202] = 0x34;
  b[1203] = 0x12;
  b[1204] = 0x37;
  b[1205] = 0x22;
  const DataPacket p = DecodeOk(b);
  EXPECT_EQ(p.blocks[0].azimuth_centideg, 9000);
  EXPECT_EQ(p.blocks[0].records[1].distance_2mm, 5000);
  EXPECT_EQ(p.blocks[0].records[1].reflectivity, 100);
  EXPECT_EQ(p.blocks[0].records[0].distance_2mm, 0);
  EXPECT_EQ(p.blocks[11].records[31].distance_2mm, 0x0102);
  EXPECT_EQ(p.blocks[11].records[31].reflectivity, 255);
  EXPECT_EQ(p.timestamp_us, 0x12345678u);
  EXPECT_EQ(p.return_mode, 0x37);
  EXPECT_EQ(p.product_id, 0x22);
}

TEST(Vlp16Protocol, PointAtTenMetresAzimuth90Laser1) {
  test::DataBytes d;
  for (int k = 0; k < 12; ++k) d.SetBlock(k, 9000);   // gap 0: every firing at exactly 90 deg
  d.SetRecord(0, 1, 5000, 42);                         // laser 1 (+1 deg), 10.000 m
  std::vector<FiringPoint> pts;
  PacketToPoints(DecodeOk(d.b), pts);
  ASSERT_EQ(pts.size(), 1u);
  const FiringPoint& p = pts[0];
  EXPECT_EQ(p.laser, 1);
  EXPECT_EQ(p.ring, 8);
  EXPECT_EQ(p.block, 0);
  EXPECT_EQ(p.sequence, 0);
  EXPECT_EQ(p.reflectivity, 42);
  EXPECT_NEAR(p.distance_m, 10.0, 1e-12);
  EXPECT_NEAR(p.x_m, 0.0, 1e-9);
  EXPECT_NEAR(p.y_m, -10.0 * std::cos(1 * kDeg), 1e-9);   // -9.99848
  EXPECT_NEAR(p.y_m, -9.99848, 1e-5);
  EXPECT_NEAR(p.z_m, 10.0 * std::sin(1 * kDeg), 1e-9);    // 0.174524
  EXPECT_NEAR(p.z_m, 0.174524, 1e-6);
  EXPECT_NEAR(p.t_offset_s, 2.304e-6, 1e-12);
}

TEST(Vlp16Protocol, LaserIdsMapToElevationsAndRingsInElevationOrder) {
  const int elevation_deg[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  const int ring[16] = {0, 8, 1, 9, 2, 10, 3, 11, 4, 12, 5, 13, 6, 14, 7, 15};
  test::DataBytes d;
  for (int l = 0; l < 16; ++l) d.SetRecord(0, l, 2500, static_cast<std::uint8_t>(l));   // 5 m, azimuth 0
  std::vector<FiringPoint> pts;
  PacketToPoints(DecodeOk(d.b), pts);
  ASSERT_EQ(pts.size(), 16u);
  for (int l = 0; l < 16; ++l) {
    SCOPED_TRACE(l);
    EXPECT_EQ(pts[l].laser, l);
    EXPECT_EQ(pts[l].ring, ring[l]);
    EXPECT_EQ(LaserRing(l), ring[l]);
    EXPECT_NEAR(pts[l].elevation_rad, elevation_deg[l] * kDeg, 1e-12);
    EXPECT_NEAR(pts[l].z_m, 5.0 * std::sin(elevation_deg[l] * kDeg), 1e-9);
    EXPECT_NEAR(pts[l].x_m, 5.0 * std::cos(elevation_deg[l] * kDeg), 1e-9);
    EXPECT_NEAR(pts[l].y_m, 0.0, 1e-9);
  }
  // Ring order is elevation order.
  for (int a = 0; a < 16; ++a)
    for (int b = 0; b < 16; ++b)
      if (ring[a] < ring[b]) {
        EXPECT_LT(elevation_deg[a], elevation_deg[b]);
      }
}

TEST(Vlp16Protocol, FiringTimesWithinThePacket) {
  test::DataBytes d;
  d.SetAllRecords(1000, 1);
  std::vector<FiringPoint> pts;
  PacketToPoints(DecodeOk(d.b), pts);
  ASSERT_EQ(pts.size(), 384u);
  for (int k = 0; k < 12; ++k)
    for (int r = 0; r < 32; ++r) {
      const FiringPoint& p = pts[k * 32 + r];
      const int s = 2 * k + r / 16, l = r % 16;
      ASSERT_EQ(p.block, k);
      ASSERT_EQ(p.sequence, s);
      ASSERT_EQ(p.laser, l);
      ASSERT_NEAR(p.t_offset_s, 55.296e-6 * s + 2.304e-6 * l, 1e-12);
    }
  EXPECT_NEAR(pts.back().t_offset_s, 1306.368e-6, 1e-12);   // laser 15 of sequence 23
  EXPECT_NEAR(kLastFiringOffset_s, 1306.368e-6, 1e-12);
  EXPECT_NEAR(kPacketPeriod_s, 1327.104e-6, 1e-12);
}

TEST(Vlp16Protocol, AzimuthInterpolatedWithinABlock) {
  test::DataBytes d;
  for (int k = 0; k < 12; ++k) d.SetBlock(k, static_cast<std::uint16_t>(1000 + 40 * k));   // 0.40 deg per block
  d.SetRecord(0, 8, 2500, 1);    // sequence 0, laser 8: 1000 + 40 x 18.432 / 110.592 = 1006.667
  d.SetRecord(0, 16, 2500, 1);   // sequence 1, laser 0: 1000 + 40 x 55.296 / 110.592 = 1020
  d.SetRecord(0, 31, 2500, 1);   // sequence 1, laser 15: 1000 + 40 x 89.856 / 110.592 = 1032.5
  const DataPacket p = DecodeOk(d.b);
  EXPECT_EQ(BlockAzimuthGapCentideg(p, 0), 40);
  EXPECT_NEAR(FiringAzimuthCentideg(p, 0, 0, 0), 1000.0, 1e-9);
  EXPECT_NEAR(FiringAzimuthCentideg(p, 0, 0, 8), 1000.0 + 40.0 / 6.0, 1e-9);
  EXPECT_NEAR(FiringAzimuthCentideg(p, 0, 1, 0), 1020.0, 1e-9);
  EXPECT_NEAR(FiringAzimuthCentideg(p, 0, 1, 15), 1032.5, 1e-9);
  std::vector<FiringPoint> pts;
  PacketToPoints(p, pts);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_NEAR(pts[0].azimuth_rad, (10.0 + 0.4 / 6.0) * kDeg, 1e-12);
  EXPECT_NEAR(AzimuthOf(pts[0]), (10.0 + 0.4 / 6.0) * kDeg, 1e-9);
  EXPECT_NEAR(AzimuthOf(pts[1]), 10.2 * kDeg, 1e-9);
  EXPECT_NEAR(AzimuthOf(pts[2]), 10.325 * kDeg, 1e-9);
}

TEST(Vlp16Protocol, LastBlockReusesThePreviousGap) {
  test::DataBytes d;
  for (int k = 0; k < 11; ++k) d.SetBlock(k, static_cast<std::uint16_t>(100 * k));
  d.SetBlock(11, 1050);   // gap 10 -> 11 is 50
  const DataPacket p = DecodeOk(d.b);
  EXPECT_EQ(BlockAzimuthGapCentideg(p, 9), 100);
  EXPECT_EQ(BlockAzimuthGapCentideg(p, 10), 50);
  EXPECT_EQ(BlockAzimuthGapCentideg(p, 11), 50);
  EXPECT_NEAR(FiringAzimuthCentideg(p, 11, 1, 15), 1050 + 50 * 89.856 / 110.592, 1e-9);   // 1090.625
}

TEST(Vlp16Protocol, AzimuthWrapsFrom35999To0) {
  test::DataBytes d;
  const std::uint16_t az[12] = {35900, 35940, 35980, 20, 60, 100, 140, 180, 220, 260, 300, 340};
  for (int k = 0; k < 12; ++k) d.SetBlock(k, az[k]);
  d.SetRecord(2, 31, 5000, 7);   // block 2, sequence 1, laser 15: 35980 + 40 x 0.8125 = 36012.5 -> 12.5
  d.SetRecord(2, 0, 5000, 7);    // block 2, sequence 0, laser 0: 35980
  const DataPacket p = DecodeOk(d.b);
  EXPECT_EQ(BlockAzimuthGapCentideg(p, 2), 40);
  EXPECT_NEAR(FiringAzimuthCentideg(p, 2, 1, 15), 12.5, 1e-9);
  std::vector<FiringPoint> pts;
  PacketToPoints(p, pts);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_NEAR(pts[0].azimuth_rad, 359.80 * kDeg, 1e-12);
  EXPECT_NEAR(pts[1].azimuth_rad, 0.125 * kDeg, 1e-12);
  EXPECT_GE(pts[1].azimuth_rad, 0.0);
  // 0.125 deg clockwise of +x: y slightly negative.
  EXPECT_NEAR(pts[1].y_m, -10.0 * std::cos(15 * kDeg) * std::sin(0.125 * kDeg), 1e-9);
  EXPECT_LT(pts[1].y_m, 0.0);
}

TEST(Vlp16Protocol, DistanceZeroIsNoPoint) {
  test::DataBytes d;
  d.SetAllRecords(500, 9);
  d.SetRecord(3, 4, 0, 200);
  d.SetRecord(11, 31, 0, 200);
  std::vector<FiringPoint> pts;
  PacketToPoints(DecodeOk(d.b), pts);
  EXPECT_EQ(pts.size(), 382u);
  for (const auto& p : pts) {
    EXPECT_NEAR(p.distance_m, 1.0, 1e-12);
    EXPECT_EQ(p.reflectivity, 9);
  }
  // Firing order kept around the holes.
  for (std::size_t i = 1; i < pts.size(); ++i) EXPECT_GT(pts[i].t_offset_s, pts[i - 1].t_offset_s);
}

TEST(Vlp16Protocol, RejectsWrongSizes) {
  test::DataBytes d;
  DataPacket p;
  p.timestamp_us = 77;
  std::vector<std::uint8_t> longer = d.b;
  longer.push_back(0);
  EXPECT_EQ(DecodeDataPacket(d.b.data(), 1205, &p), DecodeStatus::kWrongSize);
  EXPECT_EQ(DecodeDataPacket(longer.data(), 1207, &p), DecodeStatus::kWrongSize);
  EXPECT_EQ(DecodeDataPacket(d.b.data(), 0, &p), DecodeStatus::kWrongSize);
  EXPECT_EQ(DecodeDataPacket(nullptr, 1206, &p), DecodeStatus::kWrongSize);
  EXPECT_EQ(p.timestamp_us, 77u);   // untouched
}

TEST(Vlp16Protocol, RejectsBadFlagsAzimuthsAndTimestamps) {
  DataPacket p;
  p.timestamp_us = 77;
  {
    test::DataBytes d;
    d.b[700 + 1] = 0xEF;   // block 7: FF EF
    EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kBadBlockFlag);
  }
  {
    test::DataBytes d;
    d.b[0] = 0xEE;   // block 0: EE EE
    EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kBadBlockFlag);
  }
  {
    test::DataBytes d;
    d.SetBlock(5, 36000);
    EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kBadAzimuth);
    d.SetBlock(5, 35999);
    EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kOk);
  }
  p.timestamp_us = 77;
  {
    test::DataBytes d;
    d.SetTimestamp(3'600'000'000u);
    EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kBadTimestamp);
    EXPECT_EQ(p.timestamp_us, 77u);
    d.SetTimestamp(3'599'999'999u);
    EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kOk);
    EXPECT_EQ(p.timestamp_us, 3'599'999'999u);
  }
  EXPECT_TRUE(IsMalformed(DecodeStatus::kWrongSize));
  EXPECT_TRUE(IsMalformed(DecodeStatus::kBadBlockFlag));
  EXPECT_TRUE(IsMalformed(DecodeStatus::kBadAzimuth));
  EXPECT_TRUE(IsMalformed(DecodeStatus::kBadTimestamp));
  EXPECT_FALSE(IsMalformed(DecodeStatus::kOk));
}

TEST(Vlp16Protocol, RejectsDualReturnAndOtherProducts) {
  DataPacket p;
  test::DataBytes d;
  d.b[1204] = 0x39;   // dual return
  EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kUnsupportedReturnMode);
  d.b[1204] = 0x00;
  EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kUnsupportedReturnMode);
  d.b[1204] = 0x38;   // last return: the single-return layout
  EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kOk);
  EXPECT_EQ(p.return_mode, 0x38);
  d.b[1204] = 0x37;
  d.b[1205] = 0x21;   // an HDL-32E
  EXPECT_EQ(DecodeDataPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kUnsupportedProduct);
  EXPECT_FALSE(IsMalformed(DecodeStatus::kUnsupportedReturnMode));
  EXPECT_FALSE(IsMalformed(DecodeStatus::kUnsupportedProduct));
  EXPECT_STRNE(ToString(DecodeStatus::kUnsupportedReturnMode), "");
}

TEST(Vlp16Protocol, DecodesThePositionPacket) {
  const std::string sentence = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A";
  std::vector<std::uint8_t> b(512, 0);
  // Timestamp 1,234,567,890 us = 0x499602D2 at 198; PPS 2 (locked) at 202; the sentence from 206.
  b[198] = 0xD2;
  b[199] = 0x02;
  b[200] = 0x96;
  b[201] = 0x49;
  b[202] = 2;
  const std::string with_crlf = sentence + "\r\n";
  for (std::size_t i = 0; i < with_crlf.size(); ++i) b[206 + i] = static_cast<std::uint8_t>(with_crlf[i]);
  PositionPacket p;
  ASSERT_EQ(DecodePositionPacket(b.data(), b.size(), &p), DecodeStatus::kOk);
  EXPECT_EQ(p.timestamp_us, 1234567890u);
  EXPECT_EQ(p.pps, PpsStatus::kLocked);
  EXPECT_EQ(p.nmea, sentence);

  const auto empty = test::PositionBytes(5, 0, "");
  ASSERT_EQ(DecodePositionPacket(empty.data(), empty.size(), &p), DecodeStatus::kOk);
  EXPECT_EQ(p.timestamp_us, 5u);
  EXPECT_EQ(p.pps, PpsStatus::kNone);
  EXPECT_EQ(p.nmea, "");
}

TEST(Vlp16Protocol, RejectsBadPositionPackets) {
  PositionPacket p;
  auto b = test::PositionBytes(5, 0, "$GPRMC,,V,,,,,,,,,,N*53\r\n");
  EXPECT_EQ(DecodePositionPacket(b.data(), 511, &p), DecodeStatus::kWrongSize);
  b.push_back(0);
  EXPECT_EQ(DecodePositionPacket(b.data(), 513, &p), DecodeStatus::kWrongSize);
  auto pps = test::PositionBytes(5, 4, "");
  EXPECT_EQ(DecodePositionPacket(pps.data(), pps.size(), &p), DecodeStatus::kBadPpsStatus);
  auto ts = test::PositionBytes(3'600'000'000u, 0, "");
  EXPECT_EQ(DecodePositionPacket(ts.data(), ts.size(), &p), DecodeStatus::kBadTimestamp);
  // A data packet's size is not a position packet.
  test::DataBytes d;
  EXPECT_EQ(DecodePositionPacket(d.b.data(), d.b.size(), &p), DecodeStatus::kWrongSize);
}

}  // namespace
}  // namespace waco::drivers::vlp16
