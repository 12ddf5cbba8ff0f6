// WireTraffic: what the master counts of its own traffic and time, so that a job's share can
// be reported when it ends (bench/farm reads that line; docs/benchmarks.md, "The farm"): every
// frame of every message in and out (routing ids included), the layer rows and shader files
// results carried (what a job must move at least), and the time spent writing frames.
// Plain values and pure functions; the socket loop's thread owns its counters.
#pragma once

#include <cstdint>
#include <string>

#include "slabfarm/proto/wire_codec.h"

namespace slabfarm::master {

struct WireCounters {
  uint64_t wire = 0, payload = 0;
  uint64_t received = 0, sent = 0;  // `wire` split by direction (the HTTP side's /metrics)
  uint64_t resultWire = 0;     // the result messages alone (header + frames + routing id)
  double assemblySeconds = 0;  // writing frames: shader files, Proc, stitching, PSD
};

// The bytes of a message on the wire: its header and its payload frames (not the routing id).
uint64_t messageBytes(const proto::WireMessage& m);

// "job j1 traffic: wire N bytes, slab payload M bytes (xR), results alone xS; assembly A s of
// W s (P%)": what moved and was spent between `atSubmit` and `now`, over `wallSeconds`.
std::string trafficLine(const std::string& job, const WireCounters& now, const WireCounters& atSubmit,
                        double wallSeconds);

}  // namespace slabfarm::master
