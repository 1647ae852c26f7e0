// A process's foos/diagnostics, published about once a second of wall time: what it received
// and dropped (its DropCounter and its bus guards, per topic and kind).
#pragma once

#include <chrono>
#include <string>

#include "foos/bus/bus.h"
#include "foos/service/convert.h"
#include "foos/service/service.h"

namespace foos::service {

class DiagnosticsHeartbeat {
 public:
  DiagnosticsHeartbeat(bus::Participant& p, std::string table_id, std::string process)
      : table_id_(std::move(table_id)),
        process_(std::move(process)),
        writer_(p, bus::kDiagnosticsTopic) {}
  // Publishes when a second has passed since the last time (or always when `now` is set).
  void beat(double time_s, const DropCounter& drops, double rate_hz = 0, bool now = false) {
    const auto t = std::chrono::steady_clock::now();
    if (!now && t - last_ < std::chrono::seconds(1)) return;
    last_ = t;
    writer_.write(diagnostics(table_id_, process_, time_s, drops, rate_hz));
  }

 private:
  std::string table_id_, process_;
  bus::Writer<msg::Diagnostics, msg::DiagnosticsPubSubType> writer_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace foos::service
