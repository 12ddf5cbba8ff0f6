// messageBytes and trafficLine (wire_traffic.h).
#include "wire_traffic.h"

#include <cstdio>

namespace slabfarm::master {

uint64_t messageBytes(const proto::WireMessage& m) {
  uint64_t n = m.envelope.ByteSizeLong();
  for (const zmq::message_t& f : m.payload) n += f.size();
  return n;
}

std::string trafficLine(const std::string& job, const WireCounters& now, const WireCounters& atSubmit,
                        double wallSeconds) {
  const uint64_t wire = now.wire - atSubmit.wire, payload = now.payload - atSubmit.payload;
  const uint64_t results = now.resultWire - atSubmit.resultWire;
  const double assembly = now.assemblySeconds - atSubmit.assemblySeconds;
  char line[256];
  std::snprintf(line, sizeof line,
                "job %s traffic: wire %llu bytes, slab payload %llu bytes (x%.4f), results alone x%.4f; "
                "assembly %.3f s of %.3f s (%.2f%%)",
                job.c_str(), (unsigned long long)wire, (unsigned long long)payload,
                payload > 0 ? double(wire) / double(payload) : 0.0, payload > 0 ? double(results) / double(payload) : 0.0,
                assembly, wallSeconds, wallSeconds > 0 ? 100.0 * assembly / wallSeconds : 0.0);
  return line;
}

}  // namespace slabfarm::master
