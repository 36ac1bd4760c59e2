#pragma once
// A blocking UDP receiver on 127.0.0.1 for the camera-output tests and benchmark: binds an
// ephemeral (or given) port, and returns each datagram with its arrival time on the steady clock.
// Threading: one thread uses an instance.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pamc::testing {

struct Datagram {
  std::vector<std::uint8_t> bytes;
  double t_s = 0.0;  // steady clock, seconds
};

class UdpReceiver {
 public:
  explicit UdpReceiver(std::uint16_t port = 0, double timeout_s = 0.2) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("UdpReceiver: socket failed");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd_);
      throw std::runtime_error("UdpReceiver: cannot bind 127.0.0.1:" + std::to_string(port));
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(timeout_s);
    tv.tv_usec = static_cast<suseconds_t>((timeout_s - static_cast<double>(tv.tv_sec)) * 1e6);
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~UdpReceiver() { ::close(fd_); }
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  std::uint16_t port() const { return port_; }

  // The next datagram, or nullopt after the receive timeout.
  std::optional<Datagram> receive() {
    std::uint8_t buffer[2048];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) return std::nullopt;
    Datagram d;
    d.t_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    d.bytes.assign(buffer, buffer + n);
    return d;
  }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace pamc::testing
