#include "pamc/devices/net/IgtlCodec.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace pamc::devices::igtl {
namespace {

core::Pose samplePose(double angle, const Eigen::Vector3d& t) {
  return core::makePose(core::expSO3(Eigen::Vector3d(0.3, -0.5, 0.8).normalized() * angle), t);
}

void expectNear(const core::Pose& a, const core::Pose& b, double mm = 1e-3, double rad = 1e-6) {
  EXPECT_LT((a.translation() - b.translation()).norm(), mm);
  EXPECT_LT(core::rotationAngle(a.linear().transpose() * b.linear()), rad);
}

std::vector<Message> parseAll(const Bytes& bytes, StreamParser& parser) {
  std::vector<Message> out;
  parser.feed(bytes, out);
  return out;
}

Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

TEST(IgtlCodec, Crc64IsEcma182) {
  const std::string check = "123456789";
  EXPECT_EQ(crc64(std::span(reinterpret_cast<const std::uint8_t*>(check.data()), check.size())),
            0x6C40DF5F0B497347ULL);
  EXPECT_EQ(crc64({}), 0u);
}

TEST(IgtlCodec, HeaderLayoutIsBigEndian) {
  const Bytes m = encodeTransform("Stylus", core::Pose::Identity(), 2.5);
  ASSERT_EQ(m.size(), kHeaderSize + 48);
  EXPECT_EQ(m[0], 0);
  EXPECT_EQ(m[1], 1);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&m[2])), "TRANSFORM");
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&m[14])), "Stylus");
  Header h;
  ASSERT_TRUE(parseHeader(m, h, nullptr));
  EXPECT_EQ(h.body_size, 48u);
  EXPECT_DOUBLE_EQ(h.timeSeconds(), 2.5);
  EXPECT_EQ(h.timestamp, (2ULL << 32) | 0x80000000ULL);
  EXPECT_TRUE(bodyCrcMatches(h, std::span(m).subspan(kHeaderSize)));
}

TEST(IgtlCodec, TrackingMessagesRoundTrip) {
  const core::Pose X = samplePose(1.1, {12.5, -300.25, 1500.0});
  const core::Pose Y = samplePose(-2.9, {-80.0, 40.0, 900.0});
  StreamParser parser;
  const auto messages = parseAll(concat({encodeTransform("A", X, 1.0), encodePosition("B", Y, 1.0),
                                         encodeTData("T", {{"A", X}, {"B", Y}}, 2.0),
                                         encodeQtData("Q", {{"B", Y}}, 3.0)}),
                                 parser);
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[0].kind, Kind::Transform);
  EXPECT_EQ(messages[0].tools.at(0).name, "A");
  expectNear(messages[0].tools[0].X_KTool, X, 1e-3, 1e-6);
  EXPECT_EQ(messages[1].kind, Kind::Position);
  expectNear(messages[1].tools.at(0).X_KTool, Y, 1e-3, 1e-6);
  EXPECT_EQ(messages[2].kind, Kind::TData);
  ASSERT_EQ(messages[2].tools.size(), 2u);
  EXPECT_EQ(messages[2].tools[1].name, "B");
  expectNear(messages[2].tools[1].X_KTool, Y, 1e-3, 1e-6);
  EXPECT_EQ(messages[3].kind, Kind::QtData);
  expectNear(messages[3].tools.at(0).X_KTool, Y, 1e-3, 1e-6);
  EXPECT_EQ(parser.crcMismatches() + parser.unknownSkipped() + parser.badBodies(), 0u);
}

TEST(IgtlCodec, StreamSplitAtEveryByteGivesTheSameMessages) {
  const Bytes stream = concat({encodeTransform("A", samplePose(0.4, {1, 2, 3}), 1.0),
                               encodeMessage("IMAGE", "cam", 1.0, Bytes(100, 7)),
                               encodeTData("T", {{"C", samplePose(0.2, {4, 5, 6})}}, 1.5),
                               encodeStopTData("x")});
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    StreamParser parser;
    std::vector<Message> out;
    ASSERT_TRUE(parser.feed(std::span(stream).first(cut), out));
    ASSERT_TRUE(parser.feed(std::span(stream).subspan(cut), out));
    ASSERT_EQ(out.size(), 3u) << "cut at " << cut;
    EXPECT_EQ(out[1].tools.at(0).name, "C");
    EXPECT_EQ(out[2].kind, Kind::StopTData);
    EXPECT_EQ(parser.unknownSkipped(), 1u);
  }
  // One byte at a time.
  StreamParser parser;
  std::vector<Message> out;
  for (const std::uint8_t b : stream) ASSERT_TRUE(parser.feed(std::span(&b, 1), out));
  EXPECT_EQ(out.size(), 3u);
}

TEST(IgtlCodec, CrcMismatchDropsOnlyThatMessage) {
  Bytes bad = encodeTransform("A", samplePose(0.4, {1, 2, 3}), 1.0);
  bad.back() ^= 0x01;
  StreamParser parser;
  const auto out = parseAll(concat({bad, encodeTransform("B", samplePose(0.1, {0, 0, 0}), 1.0)}), parser);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].tools.at(0).name, "B");
  EXPECT_EQ(parser.crcMismatches(), 1u);
  EXPECT_NE(parser.lastProblem().find("CRC mismatch"), std::string::npos);
  EXPECT_FALSE(parser.failed());
}

TEST(IgtlCodec, OversizedBodyMakesTheStreamUnusable) {
  Bytes big = encodeMessage("TRANSFORM", "A", 1.0, Bytes(48, 0));
  for (int i = 0; i < 8; ++i) big[42 + i] = i == 4 ? 0x10 : 0;  // body size 2^28
  StreamParser parser(1u << 20);
  std::vector<Message> out;
  EXPECT_FALSE(parser.feed(big, out));
  EXPECT_TRUE(parser.failed());
  EXPECT_NE(parser.fatalError().find("268435456"), std::string::npos) << parser.fatalError();
  // Even an unknown type is refused beyond the limit rather than skipped.
  StreamParser other(1000);
  EXPECT_FALSE(other.feed(encodeMessage("IMAGE", "cam", 0, Bytes(1001, 0)), out));
}

TEST(IgtlCodec, GarbageIsNotAStream) {
  std::mt19937 rng(7);
  Bytes garbage(200);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  garbage[0] = 0x47;  // version 0x47xx
  StreamParser parser;
  std::vector<Message> out;
  EXPECT_FALSE(parser.feed(garbage, out));
  EXPECT_NE(parser.fatalError().find("version"), std::string::npos);
  EXPECT_TRUE(out.empty());
}

TEST(IgtlCodec, MalformedBodiesAreDroppedWithAReason) {
  // Scaled rotation block, valid CRC.
  Bytes body;
  const Bytes good = encodeTransform("A", core::Pose::Identity(), 0);
  body.assign(good.begin() + kHeaderSize, good.end());
  body[0] = 0x40;  // R(0,0) = 2.0
  StreamParser parser;
  auto out = parseAll(concat({encodeMessage("TRANSFORM", "A", 0, body), encodeMessage("TDATA", "T", 0, Bytes(69, 0)),
                              encodeMessage("POSITION", "P", 0, Bytes(20, 0))}),
                      parser);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(parser.badBodies(), 3u);
  EXPECT_NE(parser.lastProblem().find("POSITION \"P\""), std::string::npos) << parser.lastProblem();
}

TEST(IgtlCodec, Version2BodiesDropTheirExtendedHeaderAndMetadata) {
  const Bytes v1 = encodeTransform("A", samplePose(0.7, {10, 20, 30}), 1.0);
  Bytes body = {0, 12, 0, 2, 0, 0, 0, 5, 0, 0, 0, 9};  // ext 12, meta header 2, meta 5, id 9
  body.insert(body.end(), v1.begin() + kHeaderSize, v1.end());
  const std::uint8_t metadata[] = {0, 0, 'a', 'b', 'c', 'd', 'e'};
  body.insert(body.end(), std::begin(metadata), std::end(metadata));
  Bytes m = encodeMessage("TRANSFORM", "A", 1.0, body);
  m[1] = 2;
  StreamParser parser;
  const auto out = parseAll(m, parser);
  ASSERT_EQ(out.size(), 1u);
  expectNear(out[0].tools.at(0).X_KTool, samplePose(0.7, {10, 20, 30}));
}

TEST(IgtlCodec, StatusAndStartTData) {
  StreamParser parser;
  const auto out = parseAll(concat({encodeStatus("S", 7, "time-out"), encodeStartTData("C", 33, "Tracker")}), parser);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].status_code, 7);
  EXPECT_EQ(out[0].status_text, "time-out");
  EXPECT_EQ(out[1].kind, Kind::StartTData);
  EXPECT_EQ(out[1].resolution_ms, 33u);
  EXPECT_EQ(out[1].header.body_size, kSttTDataSize);
}

}  // namespace
}  // namespace pamc::devices::igtl
