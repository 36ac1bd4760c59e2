// Our codec against the reference implementation, Debian's libOpenIGTLink 1.11: what the library
// packs we decode, and what we pack the library unpacks with a valid CRC.
#include "pamc/devices/net/IgtlCodec.h"

#include <igtlMessageHeader.h>
#include <igtlPositionMessage.h>
#include <igtlQuaternionTrackingDataMessage.h>
#include <igtlTrackingDataMessage.h>
#include <igtlTransformMessage.h>

#include <gtest/gtest.h>

#include <cstring>

namespace pamc::devices::igtl {
namespace {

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
