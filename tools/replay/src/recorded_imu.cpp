#include <fastrack/replay/recorded_imu.hpp>
#include <fastrack/session/imu_log.hpp>

namespace fastrack::replay {

RecordedImu load_recorded_imu(const std::filesystem::path& imu_log) {
  RecordedImu out;
  session::ImuLogReader reader(imu_log);
  session::ImuLogChunk chunk;
  gx2::Gx2StreamParser parser;
  while (reader.next(chunk)) {
    if (chunk.tx) {
      continue;
    }
    parser.feed(chunk.bytes, [&](const gx2::Gx2Reply& reply) {
      if (reply.command != gx2::AccelRateMag && reply.command != gx2::AccelRate) {
        return;
      }
      if (const auto sample = gx2::decode_sample(reply.bytes)) {
        out.packets.push_back(RecordedPacket{
            chunk.t, std::vector<std::uint8_t>(reply.bytes.begin(), reply.bytes.end()), *sample});
      }
    });
  }
  out.parser = parser.counters();
  return out;
}

} // namespace fastrack::replay
