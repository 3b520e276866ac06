// The encoder error and TPDO2 dropouts written into can.log, one SYNC cycle at a time.
#include <fastrack/perturb/can_log_perturber.hpp>
#include <fastrack/perturb/random_source.hpp>
#include <fastrack/session/can_log.hpp>
#include <fastrack/session/session_error.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace fastrack::perturb {

namespace {

struct HeldRecord {
  session::CanLogRecord record;
  std::size_t line = 0;
  bool dropped = false;
};

std::uint32_t tpdo_value(const protocol::CanFrame& f) {
  // Object 0x6004, u32 little-endian (wire.md §2).
  return static_cast<std::uint32_t>(f.data[0]) | (static_cast<std::uint32_t>(f.data[1]) << 8U) |
         (static_cast<std::uint32_t>(f.data[2]) << 16U) |
         (static_cast<std::uint32_t>(f.data[3]) << 24U);
}

void set_tpdo_value(protocol::CanFrame& f, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) {
    f.data[i] = static_cast<std::uint8_t>((v >> (8U * i)) & 0xFFU);
  }
}

bool is_sync(const protocol::CanFrame& f) {
  return !f.extended && !f.rtr && !f.error && f.id == protocol::kSyncId;
}

/// One SYNC and what followed it, held until its three TPDO2 are in (or the next SYNC).
class CycleEditor {
public:
  CycleEditor(const std::filesystem::path& in, const std::filesystem::path& out,
              const protocol::BalancerGeometry& geometry, const CanPerturbSettings& settings,
              RandomSource& rng)
      : in_(in)
      , writer_(out)
      , geometry_(geometry)
      , settings_(settings)
      , rng_(rng)
      , nodes_{geometry.node_length, geometry.node_alpha, geometry.node_beta} {}

  void add(const session::CanLogRecord& record, std::size_t line) {
    ++result_.lines;
    const protocol::CanFrame& f = record.frame;
    if (is_sync(f)) {
      flush();
      ++result_.syncs;
      if (!result_.time_origin) {
        result_.time_origin = record.t;
      }
      in_cycle_ = true;
      slot_.fill(-1);
      // One draw per SYNC, complete or not, so the choices do not depend on the traffic.
      drop_ = settings_.dropout_probability > 0.0 && rng_.uniform() < settings_.dropout_probability;
      held_.push_back({record, line, false});
      return;
    }
    if (!in_cycle_) {
      writer_.write(record);
      return;
    }
    held_.push_back({record, line, false});
    const int node = node_of(f);
    if (node < 0 || slot_[static_cast<std::size_t>(node)] >= 0) {
      return; // not ours, or a repeat: passed on as it came
    }
    slot_[static_cast<std::size_t>(node)] = static_cast<int>(held_.size() - 1);
    if (slot_[0] >= 0 && slot_[1] >= 0 && slot_[2] >= 0) {
      complete();
      flush();
    }
  }

  CanPerturbResult finish() {
    flush();
    writer_.flush();
    return result_;
  }

private:
  /// 0 length, 1 α, 2 β for a TPDO2 of the balancer's nodes with a value; else −1.
  int node_of(const protocol::CanFrame& f) const {
    if (f.extended || f.rtr || f.error || f.dlc < 4) {
      return -1;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      if (f.id == protocol::kTpdo2Base + nodes_[i]) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }

  HeldRecord& slot(std::size_t i) { return held_[static_cast<std::size_t>(slot_[i])]; }

  void complete() {
    ++result_.complete_cycles;
    const HeldRecord& sync = held_.front();
    if (drop_) {
      for (std::size_t i = 0; i < 3; ++i) {
        slot(i).dropped = true;
      }
      result_.dropped_syncs.push_back(sync.record.t);
      return;
    }
    if (settings_.error == nullptr) {
      return;
    }
    const protocol::BalancerRaw raw{tpdo_value(slot(0).record.frame),
                                    tpdo_value(slot(1).record.frame),
                                    tpdo_value(slot(2).record.frame)};
    // The encoders latch at the SYNC (transmission type 1): the error at its time.
    const double t_s = static_cast<double>(sync.record.t - *result_.time_origin) * 1e-9;
    const Eigen::Vector3d e = settings_.error->at(t_s);
    const Eigen::Vector3d p = to_eigen(protocol::cardan_position(geometry_, raw)) + e;
    protocol::BalancerRaw moved;
    try {
      moved = protocol::cardan_inverse(geometry_, to_vec3(p));
    } catch (const std::domain_error& ex) {
      throw session::SessionError(in_, slot(0).line,
                                  std::string("the position with the encoder error added cannot "
                                              "be encoded by the balancer: ") +
                                      ex.what());
    }
    set_tpdo_value(slot(0).record.frame, moved.length_um);
    set_tpdo_value(slot(1).record.frame, moved.alpha_counts);
    set_tpdo_value(slot(2).record.frame, moved.beta_counts);
    result_.max_error_m = std::max(result_.max_error_m, e.norm());
    ++result_.changed_cycles;
  }

  void flush() {
    for (const HeldRecord& h : held_) {
      if (!h.dropped) {
        writer_.write(h.record);
      }
    }
    held_.clear();
    in_cycle_ = false;
  }

  std::filesystem::path in_;
  session::CanLogWriter writer_;
  protocol::BalancerGeometry geometry_;
  CanPerturbSettings settings_;
  RandomSource& rng_;
  std::array<std::uint8_t, 3> nodes_;
  std::vector<HeldRecord> held_;
  std::array<int, 3> slot_{-1, -1, -1};
  bool in_cycle_ = false;
  bool drop_ = false;
  CanPerturbResult result_;
};

} // namespace

CanPerturbResult perturb_can_log(const std::filesystem::path& in, const std::filesystem::path& out,
                                 const protocol::BalancerGeometry& geometry,
                                 const CanPerturbSettings& settings, RandomSource& dropout_rng) {
  session::CanLogReader reader(in);
  CycleEditor editor(in, out, geometry, settings, dropout_rng);
  session::CanLogRecord record;
  while (reader.next(record)) {
    editor.add(record, reader.line());
  }
  return editor.finish();
}

} // namespace fastrack::perturb
