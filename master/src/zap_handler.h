// ZapHandler: the master's ZAP (ZeroMQ Authentication Protocol, RFC 27) handler for CURVE
// (docs/keys.md): a REP socket on inproc://zeromq.zap.01 in the master's context, answered by
// a thread of its own, so a handshake is answered at once whatever the loop is doing. libzmq
// asks it once per connection; a key listed in the KeyRing gets "200" with the key (Z85) as
// its User-Id, any other "400" and so no session at all (logged, at most once a minute per key).
// The loop reads the User-Id of every message and looks the key up in the ring again, so a
// key removed or given another role by a re-read applies to live connections too.
// Re-read: when `reload` is set (the CLI's SIGHUP handler sets it), the thread reads the
// --authorized file again; a file that does not parse keeps the list in force and logs why.
//
// Ownership: owns its socket and thread; shares the KeyRing with the loop. Thread contract:
// start() on the loop's thread before the master's ROUTER binds (libzmq refuses CURVE
// handshakes while no handler is bound); the destructor stops and joins the thread, and must
// run before the context is closed. `log` is called from the handler's thread.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "authorized_keys.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

class ZapHandler {
 public:
  static Result<std::unique_ptr<ZapHandler>> start(zmq::context_t& context, std::filesystem::path authorizedFile,
                                                   std::shared_ptr<KeyRing> ring, std::atomic<bool>* reload,
                                                   std::function<void(const std::string&)> log);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  uint64_t refused() const { return refused_.load(); }  // handshakes answered "400"

 private:
  ZapHandler(zmq::socket_t socket, std::filesystem::path file, std::shared_ptr<KeyRing> ring,
             std::atomic<bool>* reload, std::function<void(const std::string&)> log);
  void run();
  void answer(std::vector<zmq::message_t>& request);
  void reread();

  zmq::socket_t socket_;
  std::filesystem::path file_;
  std::shared_ptr<KeyRing> ring_;
  std::atomic<bool>* reload_;
  std::function<void(const std::string&)> log_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> refused_{0};
  // Refused keys and when each was last logged (one line a minute each); the thread's own.
  std::map<std::string, std::chrono::steady_clock::time_point> lastLogged_;
  std::thread thread_;
};

}  // namespace slabfarm::master
