// Our codec against the reference implementation, Debian's libOpenIGTLink 1.11: what the library
// packs we decode, and what we pack the library unpacks with a valid CRC.
//
// Version 2 headers (an extended header, the content, then metadata: what PLUS and 3D Slicer send
// with OpenIGTLink 3) are not written by 1.11, which only knows header version 1. Those cases take
// the library's packed header and content and put the extended header and the metadata around the
// content as the protocol describes (Documents/Protocol/header.md of OpenIGTLink 3: a 12-byte
// extended header of uint16 extended-header size, uint16 metadata-header size, uint32 metadata
// size, uint32 message id; then the content; then INDEX_COUNT and one 8-byte entry per key; then
// the keys and values); the header is re-stamped and the CRC-64 computed by the library's own
// igtl_header_convert_byte_order and crc64.
#include "NetTestSupport.h"
#include "pamc/devices/net/FakeIgtlServer.h"
#include "pamc/devices/net/IgtlCodec.h"
#include "pamc/devices/net/IgtlTracker.h"

#include <igtlMessageHeader.h>
#include <igtlPositionMessage.h>
#include <igtlQuaternionTrackingDataMessage.h>
#include <igtlTrackingDataMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_header.h>
#include <igtl_util.h>

#include <gtest/gtest.h>

#include <cstring>
#include <mutex>
#include <utility>

namespace pamc::devices::igtl {
namespace {

using ::pamc::devices::FakeIgtlServer;
using ::pamc::devices::FakeIgtlServerOptions;
using ::pamc::devices::IgtlTracker;
using ::pamc::devices::IgtlTrackerOptions;
using ::pamc::devices::TrackerFrame;

core::Pose pose() {
  return core::makePose(core::expSO3(Eigen::Vector3d(0.2, 0.9, -0.4)), Eigen::Vector3d(15.5, -220.0, 1333.0));
}

void toIgtl(const core::Pose& X, ::igtl::Matrix4x4 m) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[r][c] = static_cast<float>(X.matrix()(r, c));
}

Bytes packed(::igtl::MessageBase* message) {
  message->Pack();
  const auto* p = static_cast<const std::uint8_t*>(message->GetPackPointer());
  return Bytes(p, p + message->GetPackSize());
}

// Unpacks our bytes with the library; returns the unpack flags.
template <typename MessagePtr>
int unpackWithLibrary(const Bytes& bytes, MessagePtr message) {
  ::igtl::MessageHeader::Pointer header = ::igtl::MessageHeader::New();
  header->InitPack();
  std::memcpy(header->GetPackPointer(), bytes.data(), kHeaderSize);
  header->Unpack();
  message->SetMessageHeader(header);
  message->AllocatePack();
  std::memcpy(message->GetPackBodyPointer(), bytes.data() + kHeaderSize, message->GetPackBodySize());
  return message->Unpack(1);
}

using Metadata = std::vector<std::pair<std::string, std::string>>;

void appendBig(Bytes& out, std::uint64_t value, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

// The library's packed version-1 message, re-framed as header version 2 with the given metadata
// (US-ASCII values, IANA MIBenum 3, as PLUS and Slicer write them).
Bytes asVersion2(::igtl::MessageBase* message, const Metadata& metadata, std::uint32_t message_id) {
  message->Pack();
  const auto* packed_bytes = static_cast<const std::uint8_t*>(message->GetPackPointer());
  const auto* content = static_cast<const std::uint8_t*>(message->GetPackBodyPointer());
  const std::size_t content_size = static_cast<std::size_t>(message->GetPackBodySize());

  Bytes meta_header, meta_body;
  appendBig(meta_header, metadata.size(), 2);
  for (const auto& [key, value] : metadata) {
    appendBig(meta_header, key.size(), 2);
    appendBig(meta_header, 3, 2);
    appendBig(meta_header, value.size(), 4);
    meta_body.insert(meta_body.end(), key.begin(), key.end());
    meta_body.insert(meta_body.end(), value.begin(), value.end());
  }
  Bytes body;
  appendBig(body, 12, 2);
  appendBig(body, meta_header.size(), 2);
  appendBig(body, meta_body.size(), 4);
  appendBig(body, message_id, 4);
  body.insert(body.end(), content, content + content_size);
  body.insert(body.end(), meta_header.begin(), meta_header.end());
  body.insert(body.end(), meta_body.begin(), meta_body.end());

  igtl_header h;
  std::memcpy(&h, packed_bytes, IGTL_HEADER_SIZE);
  igtl_header_convert_byte_order(&h);  // network to host order
  h.version = 2;
  h.body_size = body.size();
  h.crc = ::crc64(body.data(), body.size(), 0ULL);  // the library's CRC-64
  igtl_header_convert_byte_order(&h);  // back to network order
  Bytes out(IGTL_HEADER_SIZE + body.size());
  std::memcpy(out.data(), &h, IGTL_HEADER_SIZE);
  std::copy(body.begin(), body.end(), out.begin() + IGTL_HEADER_SIZE);
  return out;
}

core::Pose otherPose() {
  return core::makePose(core::expSO3(Eigen::Vector3d(-1.1, 0.3, 2.5)), Eigen::Vector3d(-80.25, 310.0, 1720.5));
}

::igtl::TransformMessage::Pointer libraryTransform(const std::string& device, const core::Pose& X, double t_s) {
  auto m = ::igtl::TransformMessage::New();
  m->SetDeviceName(device.c_str());
  ::igtl::Matrix4x4 mat;
  toIgtl(X, mat);
  m->SetMatrix(mat);
  auto ts = ::igtl::TimeStamp::New();
  ts->SetTime(t_s);
  m->SetTimeStamp(ts);
  return m;
}

::igtl::TrackingDataMessage::Pointer libraryTData(const std::vector<std::pair<std::string, core::Pose>>& tools,
                                                  double t_s) {
  auto m = ::igtl::TrackingDataMessage::New();
  m->SetDeviceName("Tracker");
  for (const auto& [name, X] : tools) {
    auto e = ::igtl::TrackingDataElement::New();
    e->SetName(name.c_str());
    e->SetType(::igtl::TrackingDataElement::TYPE_6D);
    ::igtl::Matrix4x4 mat;
    toIgtl(X, mat);
    e->SetMatrix(mat);
    m->AddTrackingDataElement(e);
  }
  auto ts = ::igtl::TimeStamp::New();
  ts->SetTime(t_s);
  m->SetTimeStamp(ts);
  return m;
}

void expectPose(const core::Pose& got, const core::Pose& want) {
  EXPECT_LT((got.translation() - want.translation()).norm(), 1e-3);  // float32 on the wire
  EXPECT_LT(core::rotationAngle(got.linear().transpose() * want.linear()), 1e-6);
}

TEST(IgtlInterop, LibraryVersion2TransformWithMetadataDecodes) {
  // As PLUS sends a tool: a status and the acquisition time as metadata.
  const Bytes first = asVersion2(libraryTransform("StylusToTracker", pose(), 1234.5),
                                 {{"TransformStatus", "OK"}, {"Timestamp", "1234.500000"}}, 7);
  // As Slicer sends a transform node: no metadata at all (index count 0).
  const Bytes second = asVersion2(libraryTransform("ReferenceToTracker", otherPose(), 1234.5), {}, 8);
  // A version-1 message after them on the same stream.
  const Bytes third = packed(libraryTransform("Needle", pose(), 1235.0));
  ASSERT_EQ(first[1], 2);
  ASSERT_EQ(first.size(), kHeaderSize + 12 + 48 + (2 + 2 * 8) + (15 + 2) + (9 + 11));

  Bytes stream = first;
  stream.insert(stream.end(), second.begin(), second.end());
  stream.insert(stream.end(), third.begin(), third.end());
  StreamParser parser;
  std::vector<Message> out;
  for (std::size_t at = 0; at < stream.size(); at += 5) {  // any split, inside the extended header too
    const std::size_t n = std::min<std::size_t>(5, stream.size() - at);
    ASSERT_TRUE(parser.feed(std::span<const std::uint8_t>(stream.data() + at, n), out)) << parser.fatalError();
  }
  ASSERT_EQ(out.size(), 3u) << parser.lastProblem();
  EXPECT_EQ(parser.crcMismatches() + parser.badBodies(), 0u);
  EXPECT_EQ(out[0].header.version, 2);
  EXPECT_EQ(out[0].kind, Kind::Transform);
  EXPECT_EQ(out[0].tools.at(0).name, "StylusToTracker");
  EXPECT_NEAR(out[0].header.timeSeconds(), 1234.5, 1e-6);
  expectPose(out[0].tools[0].X_KTool, pose());
  EXPECT_EQ(out[1].tools.at(0).name, "ReferenceToTracker");
  expectPose(out[1].tools[0].X_KTool, otherPose());
  EXPECT_EQ(out[2].header.version, 1);
  EXPECT_EQ(out[2].tools.at(0).name, "Needle");
}

TEST(IgtlInterop, LibraryVersion2TDataWithMetadataDecodes) {
  const Bytes bytes = asVersion2(libraryTData({{"CRBM", pose()}, {"W", otherPose()}}, 99.25),
                                 {{"CRBMStatus", "OK"}, {"WStatus", "OK"}}, 41);
  StreamParser parser;
  std::vector<Message> out;
  ASSERT_TRUE(parser.feed(bytes, out)) << parser.fatalError();
  ASSERT_EQ(out.size(), 1u) << parser.lastProblem();
  EXPECT_EQ(out[0].kind, Kind::TData);
  EXPECT_NEAR(out[0].header.timeSeconds(), 99.25, 1e-6);
  ASSERT_EQ(out[0].tools.size(), 2u);
  EXPECT_EQ(out[0].tools[0].name, "CRBM");
  expectPose(out[0].tools[0].X_KTool, pose());
  EXPECT_EQ(out[0].tools[1].name, "W");
  expectPose(out[0].tools[1].X_KTool, otherPose());

  // The same message with one byte of the metadata changed fails the library's CRC: dropped.
  Bytes bad = bytes;
  ASSERT_GT(bad.size(), kHeaderSize + 12);
  bad.at(bad.size() - 1) ^= 0x01;
  StreamParser strict;
  out.clear();
  ASSERT_TRUE(strict.feed(bad, out));
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(strict.crcMismatches(), 1u);
}

TEST(IgtlInterop, TrackerReadsLibraryVersion2MessagesOverTcp) {
  FakeIgtlServerOptions serving;
  serving.port = 0;
  serving.rate_hz = 0.0;
  FakeIgtlServer server(serving);
  server.start();
  IgtlTrackerOptions options;
  options.host = "127.0.0.1";
  options.port = server.port();
  options.reconnect_interval_s = 0.05;
  options.names = {{"CRBM", "crbm"}, {"W", "reference"}};
  IgtlTracker tracker(options);
  std::mutex mutex;
  std::vector<TrackerFrame> frames;
  tracker.start([&](const TrackerFrame& f) {
    std::lock_guard lock(mutex);
    frames.push_back(f);
  });
  ASSERT_TRUE(testing::waitFor([&] { return server.clientCount() == 1; }));
  server.sendRaw(asVersion2(libraryTData({{"CRBM", pose()}, {"W", otherPose()}}, 10.0), {{"CRBMStatus", "OK"}}, 1));
  server.sendRaw(asVersion2(libraryTData({{"CRBM", otherPose()}, {"W", otherPose()}}, 10.02), {{"CRBMStatus", "OK"}}, 2));
  ASSERT_TRUE(testing::waitFor([&] {
    std::lock_guard lock(mutex);
    return frames.size() >= 2;
  }));
  tracker.stop();
  std::lock_guard lock(mutex);
  EXPECT_NEAR(frames[0].t_s, 10.0, 1e-6);
  EXPECT_NEAR(frames[1].t_s, 10.02, 1e-6);
  ASSERT_TRUE(frames[0].bodies.contains("crbm") && frames[0].bodies.at("crbm"));
  ASSERT_TRUE(frames[0].bodies.contains("reference") && frames[0].bodies.at("reference"));
  expectPose(frames[0].bodies.at("crbm")->X_KBody, pose());
  expectPose(frames[0].bodies.at("reference")->X_KBody, otherPose());
  ASSERT_TRUE(frames[1].bodies.at("crbm"));
  expectPose(frames[1].bodies.at("crbm")->X_KBody, otherPose());
  EXPECT_EQ(tracker.stats().crc_mismatches + tracker.stats().bad_bodies, 0u) << tracker.status().last_error;
}

TEST(IgtlInterop, LibraryTransformDecodes) {
  auto m = ::igtl::TransformMessage::New();
  m->SetDeviceName("StylusToTracker");
  ::igtl::Matrix4x4 mat;
  toIgtl(pose(), mat);
  m->SetMatrix(mat);
  auto ts = ::igtl::TimeStamp::New();
  ts->SetTime(1234.5);
  m->SetTimeStamp(ts);
  StreamParser parser;
  std::vector<Message> out;
  ASSERT_TRUE(parser.feed(packed(m), out));
  ASSERT_EQ(out.size(), 1u) << parser.lastProblem();
  EXPECT_EQ(out[0].tools[0].name, "StylusToTracker");
  EXPECT_NEAR(out[0].header.timeSeconds(), 1234.5, 1e-6);
  EXPECT_LT((out[0].tools[0].X_KTool.translation() - pose().translation()).norm(), 1e-3);
  EXPECT_LT(core::rotationAngle(out[0].tools[0].X_KTool.linear().transpose() * pose().linear()), 1e-6);
}

TEST(IgtlInterop, LibraryTrackingDataDecodes) {
  auto m = ::igtl::TrackingDataMessage::New();
  m->SetDeviceName("Tracker");
  auto e = ::igtl::TrackingDataElement::New();
  e->SetName("CRBM");
  e->SetType(::igtl::TrackingDataElement::TYPE_6D);
  ::igtl::Matrix4x4 mat;
  toIgtl(pose(), mat);
  e->SetMatrix(mat);
  m->AddTrackingDataElement(e);
  auto q = ::igtl::QuaternionTrackingDataMessage::New();
  q->SetDeviceName("Tracker");
  auto qe = ::igtl::QuaternionTrackingDataElement::New();
  qe->SetName("W");
  const Eigen::Quaterniond quat = core::quaternionOf(pose().linear());
  qe->SetPosition(15.5f, -220.0f, 1333.0f);
  qe->SetQuaternion(static_cast<float>(quat.x()), static_cast<float>(quat.y()), static_cast<float>(quat.z()),
                    static_cast<float>(quat.w()));
  q->AddQuaternionTrackingDataElement(qe);
  auto p = ::igtl::PositionMessage::New();
  p->SetDeviceName("Tip");
  p->SetPosition(1.0f, 2.0f, 3.0f);
  p->SetQuaternion(static_cast<float>(quat.x()), static_cast<float>(quat.y()), static_cast<float>(quat.z()),
                   static_cast<float>(quat.w()));

  Bytes stream = packed(m);
  for (auto* other : {static_cast<::igtl::MessageBase*>(q.GetPointer()), static_cast<::igtl::MessageBase*>(p.GetPointer())}) {
    const Bytes b = packed(other);
    stream.insert(stream.end(), b.begin(), b.end());
  }
  StreamParser parser;
  std::vector<Message> out;
  ASSERT_TRUE(parser.feed(stream, out));
  ASSERT_EQ(out.size(), 3u) << parser.lastProblem();
  EXPECT_EQ(out[0].tools.at(0).name, "CRBM");
  EXPECT_LT(core::rotationAngle(out[0].tools[0].X_KTool.linear().transpose() * pose().linear()), 1e-6);
  EXPECT_EQ(out[1].tools.at(0).name, "W");
  EXPECT_LT(core::rotationAngle(out[1].tools[0].X_KTool.linear().transpose() * pose().linear()), 1e-6);
  EXPECT_LT((out[2].tools.at(0).X_KTool.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-6);
}

TEST(IgtlInterop, OurMessagesUnpackInTheLibraryWithValidCrc) {
  const Bytes t = encodeTransform("A", pose(), 10.25);
  auto tm = ::igtl::TransformMessage::New();
  EXPECT_TRUE(unpackWithLibrary(t, tm) & ::igtl::MessageHeader::UNPACK_BODY);
  ::igtl::Matrix4x4 mat;
  tm->GetMatrix(mat);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(mat[r][c], pose().matrix()(r, c), 1e-3);

  const Bytes td = encodeTData("Tracker", {{"CRBM", pose()}, {"W", core::Pose::Identity()}}, 3.0);
  auto tdm = ::igtl::TrackingDataMessage::New();
  EXPECT_TRUE(unpackWithLibrary(td, tdm) & ::igtl::MessageHeader::UNPACK_BODY);
  ASSERT_EQ(tdm->GetNumberOfTrackingDataElements(), 2);
  ::igtl::TrackingDataElement::Pointer e;
  tdm->GetTrackingDataElement(1, e);
  EXPECT_STREQ(e->GetName(), "W");

  const Bytes stt = encodeStartTData("PAMC", 20, "Tracker");
  auto sm = ::igtl::StartTrackingDataMessage::New();
  EXPECT_TRUE(unpackWithLibrary(stt, sm) & ::igtl::MessageHeader::UNPACK_BODY);
  EXPECT_EQ(sm->GetResolution(), 20);
  EXPECT_STREQ(sm->GetCoordinateName(), "Tracker");
}

}  // namespace
}  // namespace pamc::devices::igtl
