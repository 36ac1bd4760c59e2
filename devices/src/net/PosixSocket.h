#pragma once
// The few POSIX socket operations the network drivers and their simulators share: a TCP
// connect with a time limit, a listening socket on an ephemeral or given port, non-blocking
// sends, a pipe that wakes a poll() loop from another thread, and the worker thread that runs
// such a loop. Private to devices/src/net.
//
// Threading: a Socket belongs to one thread; Waker::wake() may be called from any thread.

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <span>
#include <string>
#include <thread>

namespace pamc::devices::net {

class Socket {
 public:
  Socket() = default;
  explicit Socket(int fd) : fd_(fd) {}
  ~Socket() { close(); }
  Socket(Socket&& other) noexcept : fd_(other.release()) {}
  Socket& operator=(Socket&& other) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  int fd() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release();
  void close();

 private:
  int fd_ = -1;
};

// Connected, non-blocking, TCP_NODELAY socket, or an invalid one with the reason in error.
Socket connectTcp(const std::string& host, std::uint16_t port, double timeout_s, std::string& error);

// Listening, non-blocking socket on host:port (port 0: an ephemeral one, see boundPort()).
Socket listenTcp(const std::string& host, std::uint16_t port, std::string& error);
std::uint16_t boundPort(const Socket& socket);

// Accepts one pending connection (non-blocking, TCP_NODELAY), or an invalid socket.
Socket acceptTcp(const Socket& listener);

// A non-blocking UDP socket connected to host:port (so that send() reaches it and a refusal by
// the destination comes back as an error), or an invalid one with the reason in error.
Socket connectUdp(const std::string& host, std::uint16_t port, std::string& error);
// Sends one datagram whole. False with the reason in error (the socket stays usable: a refused
// datagram, ECONNREFUSED from an earlier one, or a full buffer).
bool sendDatagram(const Socket& socket, std::span<const std::uint8_t> datagram, std::string& error);
// Writes as much as the kernel takes now. Returns the count written, or -1 when the peer is gone.
long sendSome(const Socket& socket, std::span<const std::uint8_t> data);
// Writes everything, waiting up to timeout_s for room. False when the peer is gone or too slow.
bool sendAll(const Socket& socket, std::span<const std::uint8_t> data, double timeout_s);
// Reads what is there: >0 bytes read, 0 nothing available now, -1 closed or failed.
long receiveSome(const Socket& socket, std::span<std::uint8_t> buffer);

class Waker {
 public:
  Waker();
  ~Waker();
  Waker(const Waker&) = delete;
  Waker& operator=(const Waker&) = delete;
  int fd() const { return read_fd_; }
  void wake();
  void drain();

 private:
  int read_fd_ = -1;
  int write_fd_ = -1;
};

// The thread a driver or fake server runs its poll() loop on. The loop polls waker().fd() with
// its sockets and returns once stopRequested(); stop() raises that flag, wakes the loop and joins.
// Threading: start() and stop() from the owner; stopRequested(), waker() and pause() from any.
class WorkerThread {
 public:
  WorkerThread() = default;
  ~WorkerThread() { stop(); }
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  bool running() const;
  // Runs loop on a new thread; false (and nothing done) when one is already running.
  bool start(std::function<void()> loop);
  void stop();
  bool stopRequested() const { return stopping_; }
  Waker& waker() { return waker_; }
  // Sleeps up to seconds, returning early when woken (by stop() among others).
  void pause(double seconds);

 private:
  mutable std::mutex mutex_;
  bool running_ = false;
  std::atomic<bool> stopping_{false};
  Waker waker_;
  std::thread thread_;
};

double monotonicSeconds();

}  // namespace pamc::devices::net
